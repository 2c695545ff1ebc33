// The checkpoint format (nn/checkpoint.h): CNN and VQA models and optimizer
// state round-trip exactly; other architectures, kinds, damage and forged
// files are refused naming the file; Adamax takes the hand-computed steps.

#include <gtest/gtest.h>
#include <cstring>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nmc/core/test_files.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/rng.h"
#include "nmc/env/env.h"
#include "nmc/eqa/vocab.h"
#include "nmc/nn/adamax.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/policy.h"
#include "nmc/core/binary_io.h"
#include "nmc/nn/test_util.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/vqa.h"
#include "nmc/render/renderer.h"
#include "nmc/sim/test_houses.h"
#include "nmc/sim/types.h"

namespace nmc::nn {
namespace {

using namespace nn::testing;

namespace fs = std::filesystem;
namespace F = torch::nn::functional;

using namespace nmc::testing;

std::string FreshDir(const std::string& name) { return nmc::testing::FreshDir("nmc_nn_test", name); }

using NnTest = nn::testing::TorchTest;

// --- Checkpoints ------------------------------------------------------------

CnnConfig SmallCnn() {
  CnnConfig c;
  c.channels = {4, 8, 8, 8};
  return c;
}

TEST_F(NnTest, CnnCheckpointRoundTripsExactly) {
  const std::string dir = FreshDir("cnn_round_trip");
  const std::string path = dir + "/cnn.ckpt";
  MultitaskCnn a(SmallCnn());
  a->train();
  a->Forward(torch::rand({3, 3, 64, 64}));  // moves the BatchNorm running stats
  a->Forward(torch::rand({3, 3, 64, 64}));
  Checkpoint meta;
  meta.kind = "cnn";
  meta.config = CnnConfigToJson(a->config());
  meta.state = {{"step", 1234}, {"loss", 0.123456789012345}, {"history", {{{"a", 1.5}}, {{"a", -2}}}}};
  meta.optimizer = std::string("opt\0bytes", 9);
  SaveCheckpoint(path, *a, meta);
  // No temporary file is left next to it.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  EXPECT_TRUE(fs::exists(path));

  const Checkpoint header = ReadCheckpointHeader(path);
  EXPECT_EQ(header.kind, "cnn");
  EXPECT_EQ(header.config, meta.config);
  EXPECT_EQ(header.state, meta.state);
  EXPECT_EQ(header.optimizer, meta.optimizer);

  torch::manual_seed(99);
  MultitaskCnn b(CnnConfigFromJson(JsonReader(header.config, path)));
  ASSERT_TRUE(AnyTensorDiffers(*a, *b));  // else the test proves nothing
  const Checkpoint loaded = LoadCheckpoint(path, "cnn", b.ptr().get());
  EXPECT_EQ(loaded.state, meta.state);
  ExpectSameTensors(*a, *b);
  // The running stats were really moved away from their defaults and saved.
  const auto tb = Tensors(*b);
  EXPECT_EQ(tb.at("encoder.1.num_batches_tracked").item<int64_t>(), 2);
  EXPECT_FALSE(torch::equal(tb.at("encoder.1.running_mean"), torch::zeros({4})));
  // And the loaded model computes the same thing.
  a->eval();
  b->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({2, 3, 64, 64});
  EXPECT_TRUE(torch::equal(a->Encode(x), b->Encode(x)));

  // Without its optimizer state (shipped models) it is smaller and loads
  // the same weights and header.
  const std::string bytes = ReadFile(path);
  const std::string stripped = StripOptimizer(bytes, path);
  EXPECT_EQ(stripped.size(), bytes.size() - meta.optimizer.size());
  MultitaskCnn c(CnnConfigFromJson(JsonReader(header.config, path)));
  const Checkpoint lc = LoadCheckpointFromBytes(stripped, "stripped", "cnn", c.ptr().get());
  EXPECT_EQ(lc.state, meta.state);
  EXPECT_EQ(lc.optimizer, "");
  ExpectSameTensors(*a, *c);
  EXPECT_THROW(StripOptimizer(bytes.substr(0, bytes.size() - 3), path), InputError);
}

TEST_F(NnTest, VqaCheckpointRoundTripsExactly) {
  const std::string dir = FreshDir("vqa_round_trip");
  const std::string path = dir + "/vqa.ckpt";
  const VqaConfig c = SmallVqa(15, 64, 9, 0.5);
  VqaModel a(c);
  Checkpoint meta;
  meta.kind = "vqa";
  meta.config = VqaConfigToJson(c);
  meta.state = {{"epoch", 3}};
  SaveCheckpoint(path, *a, meta);
  torch::manual_seed(99);
  VqaModel b(VqaConfigFromJson(JsonReader(ReadCheckpointHeader(path).config, path)));
  ASSERT_TRUE(AnyTensorDiffers(*a, *b));
  const Checkpoint loaded = LoadCheckpoint(path, "vqa", b.ptr().get());
  EXPECT_EQ(loaded.kind, "vqa");
  EXPECT_EQ(loaded.config, meta.config);
  EXPECT_EQ(loaded.state, meta.state);
  EXPECT_EQ(loaded.optimizer, "");
  ExpectSameTensors(*a, *b);
  a->eval();
  b->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor f = torch::randn({2, 5, 64});
  const torch::Tensor t = torch::randint(1, 15, {2, 6}, torch::kLong);
  const torch::Tensor l = torch::tensor(std::vector<int64_t>{6, 4}, torch::kLong);
  EXPECT_TRUE(torch::equal(a->Forward(f, t, l).logits, b->Forward(f, t, l).logits));
}

// Adam's state survives SerializeOptimizer / DeserializeOptimizer: a step
// after restoring equals the step the original would have taken.
TEST_F(NnTest, AdamaxTakesTheHandComputedSteps) {
  auto p = torch::tensor({1.0, -2.0}, torch::kDouble).requires_grad_(true);
  auto frozen = torch::tensor({7.0}, torch::kDouble).requires_grad_(true);  // never gets a gradient
  Adamax opt({p, frozen}, AdamaxOptions(0.1));
  // A state saved before any step loads (a checkpoint at epoch 0).
  {
    Adamax fresh({p, frozen}, AdamaxOptions(0.1));
    DeserializeOptimizer(SerializeOptimizer(fresh), &fresh);
  }
  // Step 1, g = (0.5, -0.1): m = 0.1 g, u = |g| + eps, lr / (1 - 0.9) = 1.
  p.mutable_grad() = torch::tensor({0.5, -0.1}, torch::kDouble);
  opt.step();
  EXPECT_NEAR(p[0].item<double>(), 1 - 0.05 / (0.5 + 1e-8), 1e-12);
  EXPECT_NEAR(p[1].item<double>(), -2 + 0.01 / (0.1 + 1e-8), 1e-12);
  // Step 2, g = (-0.5, 0.3): m = (-0.005, 0.021), u = (max(0.4995, 0.5 + eps),
  // max(0.0999, 0.3 + eps)), lr / (1 - 0.81).
  p.mutable_grad() = torch::tensor({-0.5, 0.3}, torch::kDouble);
  const double p0 = p[0].item<double>(), p1 = p[1].item<double>();
  opt.step();
  const double clr = 0.1 / (1 - 0.81);
  EXPECT_NEAR(p[0].item<double>(), p0 - clr * -0.005 / (0.5 + 1e-8), 1e-12);
  EXPECT_NEAR(p[1].item<double>(), p1 - clr * 0.021 / (0.3 + 1e-8), 1e-12);
  EXPECT_EQ(frozen.item<double>(), 7.0);
  // The state saves and loads: a copy continues exactly as the original.
  const std::string state = SerializeOptimizer(opt);
  auto q = p.detach().clone().requires_grad_(true);
  auto q_frozen = frozen.detach().clone().requires_grad_(true);
  Adamax copy({q, q_frozen}, AdamaxOptions(0.1));
  DeserializeOptimizer(state, &copy);
  for (auto* t : {&p, &q}) t->mutable_grad() = torch::tensor({0.2, 0.2}, torch::kDouble);
  opt.step();
  copy.step();
  EXPECT_TRUE(torch::equal(p, q));
  // A state for another number of parameters is refused.
  auto r = torch::zeros({2}, torch::kDouble).requires_grad_(true);
  Adamax other({r}, AdamaxOptions(0.1));
  EXPECT_THROW(DeserializeOptimizer(state, &other), InputError);
}

TEST_F(NnTest, OptimizerStateRoundTrips) {
  const std::string path = FreshDir("optimizer") + "/cnn.ckpt";
  const torch::Tensor x = torch::rand({2, 3, 64, 64});
  const torch::Tensor target = torch::rand({2, 3, 64, 64});
  auto step = [&](MultitaskCnn m, torch::optim::Adam* opt) {
    opt->zero_grad();
    const torch::Tensor loss = F::mse_loss(m->Forward(x).rgb, target);
    loss.backward();
    opt->step();
  };
  MultitaskCnn a(SmallCnn());
  a->train();
  torch::optim::Adam opt_a(a->parameters(), torch::optim::AdamOptions(1e-2));
  step(a, &opt_a);
  step(a, &opt_a);
  Checkpoint meta;
  meta.kind = "cnn";
  meta.config = CnnConfigToJson(a->config());
  meta.optimizer = SerializeOptimizer(opt_a);
  EXPECT_FALSE(meta.optimizer.empty());
  SaveCheckpoint(path, *a, meta);

  torch::manual_seed(99);
  MultitaskCnn b(SmallCnn());
  b->train();
  torch::optim::Adam opt_b(b->parameters(), torch::optim::AdamOptions(1e-2));
  const Checkpoint loaded = LoadCheckpoint(path, "cnn", b.ptr().get());
  DeserializeOptimizer(loaded.optimizer, &opt_b);
  // A third copy with the weights but a fresh optimizer.
  MultitaskCnn fresh(SmallCnn());
  fresh->train();
  LoadCheckpoint(path, "cnn", fresh.ptr().get());
  torch::optim::Adam opt_fresh(fresh->parameters(), torch::optim::AdamOptions(1e-2));

  step(a, &opt_a);
  step(b, &opt_b);
  step(fresh, &opt_fresh);
  ExpectSameTensors(*a, *b);
  // Adam's moments and step count matter: without them the step differs.
  EXPECT_TRUE(AnyTensorDiffers(*a, *fresh));
  // An empty string leaves the optimizer alone.
  EXPECT_NO_THROW(DeserializeOptimizer("", &opt_fresh));
}

TEST_F(NnTest, CheckpointRejectsOtherArchitecturesKindsAndDamage) {
  const std::string dir = FreshDir("rejects");
  const std::string cnn_path = dir + "/cnn.ckpt", vqa_path = dir + "/vqa.ckpt";
  MultitaskCnn cnn(SmallCnn());
  Checkpoint cm;
  cm.kind = "cnn";
  cm.config = CnnConfigToJson(cnn->config());
  SaveCheckpoint(cnn_path, *cnn, cm);
  const VqaConfig vc = SmallVqa(15, 64, 9, 0.5);
  VqaModel vqa(vc);
  Checkpoint vm;
  vm.kind = "vqa";
  vm.config = VqaConfigToJson(vc);
  SaveCheckpoint(vqa_path, *vqa, vm);

  // A CNN with a wider last block: the decoder's first conv reads it.
  {
    CnnConfig other = SmallCnn();
    other.channels = {4, 8, 8, 16};
    MultitaskCnn m(other);
    ExpectInputError([&] { LoadCheckpoint(cnn_path, "cnn", m.ptr().get()); },
                     {cnn_path, "decoder.0.weight", "shape", "different architecture"});
  }
  // A CNN with more classes: the segmentation head.
  {
    CnnConfig other = SmallCnn();
    other.num_classes = 60;
    MultitaskCnn m(other);
    ExpectInputError([&] { LoadCheckpoint(cnn_path, "cnn", m.ptr().get()); },
                     {cnn_path, "seg_head.", "shape"});
  }
  // A VQA with another answer count: the output layer.
  {
    VqaConfig other = vc;
    other.num_answers = 10;
    VqaModel m(other);
    ExpectInputError([&] { LoadCheckpoint(vqa_path, "vqa", m.ptr().get()); },
                     {vqa_path, "out_fc.", "[9", "[10"});
  }
  // A VQA with one LSTM layer: the checkpoint has tensors the model lacks.
  {
    VqaConfig other = vc;
    other.question.layers = 1;
    VqaModel m(other);
    ExpectInputError([&] { LoadCheckpoint(vqa_path, "vqa", m.ptr().get()); },
                     {vqa_path, "question.lstm.", "_l1", "not in this model"});
  }
  // A VQA with three LSTM layers: the model has tensors the file lacks.
  {
    VqaConfig other = vc;
    other.question.layers = 3;
    VqaModel m(other);
    ExpectInputError([&] { LoadCheckpoint(vqa_path, "vqa", m.ptr().get()); },
                     {vqa_path, "question.lstm.", "_l2", "missing"});
  }
  // The wrong kind, both ways.
  {
    VqaModel m(vc);
    ExpectInputError([&] { LoadCheckpoint(cnn_path, "vqa", m.ptr().get()); },
                     {cnn_path, "holds a 'cnn' model, expected 'vqa'"});
    MultitaskCnn c(SmallCnn());
    ExpectInputError([&] { LoadCheckpoint(vqa_path, "cnn", c.ptr().get()); },
                     {vqa_path, "holds a 'vqa' model, expected 'cnn'"});
  }
  // Damaged files.
  const std::string bytes = ReadFile(cnn_path);
  ASSERT_GT(bytes.size(), 100u);
  const std::string truncated = dir + "/truncated.ckpt";
  WriteBytes(truncated, bytes.substr(0, bytes.size() / 2));
  const std::string flipped = dir + "/flipped.ckpt";
  std::string f = bytes;
  f[f.size() / 2] ^= 0x10;  // inside some tensor's data
  WriteBytes(flipped, f);
  const std::string header_flip = dir + "/header_flip.ckpt";
  std::string h = bytes;
  h[30] ^= 0x01;  // inside the JSON header
  WriteBytes(header_flip, h);
  const std::string foreign = dir + "/foreign.ckpt";
  WriteBytes(foreign, "this is not a checkpoint at all");
  const std::string tiny = dir + "/tiny.ckpt";
  WriteBytes(tiny, bytes.substr(0, 5));
  for (const std::string& p : {truncated, flipped, header_flip, foreign, tiny}) {
    SCOPED_TRACE(p);
    MultitaskCnn m(SmallCnn());
    const auto before = Tensors(*m);
    std::map<std::string, torch::Tensor> copy;
    for (const auto& [n, t] : before) copy[n] = t.clone();
    ExpectInputError([&] { LoadCheckpoint(p, "cnn", m.ptr().get()); }, {p});
    ExpectInputError([&] { ReadCheckpointHeader(p); }, {p});
    // A rejected file leaves the model as it was.
    for (const auto& [n, t] : Tensors(*m)) EXPECT_TRUE(torch::equal(t, copy.at(n))) << n;
  }
  ExpectInputError([&] { ReadCheckpointHeader(truncated); }, {"damaged or truncated"});
  ExpectInputError([&] { ReadCheckpointHeader(foreign); }, {"not an nmc checkpoint"});
  // A missing file.
  ExpectInputError([&] { ReadCheckpointHeader(dir + "/missing.ckpt"); }, {"missing.ckpt"});
  // Saving over an existing checkpoint replaces it and leaves no temporaries.
  SaveCheckpoint(cnn_path, *cnn, cm);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

// Rewrites a checkpoint: the first tensor's stored byte count made smaller
// by `cut` (and its data shortened to match), or `header` in place of the
// JSON header; the trailing checksum recomputed, so only the loader's own
// checks can catch it.
std::string Forge(const std::string& bytes, size_t cut, const std::string* header) {
  size_t pos = 8 + 4;  // magic, version
  uint64_t header_len;
  std::memcpy(&header_len, bytes.data() + pos, 8);
  std::string out = bytes.substr(0, pos);
  const std::string h = header ? *header : bytes.substr(pos + 8, header_len);
  const uint64_t new_len = h.size();
  out.append(reinterpret_cast<const char*>(&new_len), 8);
  out += h;
  pos += 8 + header_len;
  out += bytes.substr(pos, 4);  // tensor count
  pos += 4;
  uint32_t name_len;
  std::memcpy(&name_len, bytes.data() + pos, 4);
  uint32_t rank;
  std::memcpy(&rank, bytes.data() + pos + 4 + name_len + 1, 4);
  const size_t bytes_at = pos + 4 + name_len + 1 + 4 + 8 * rank;
  out += bytes.substr(pos, bytes_at - pos);
  uint64_t n;
  std::memcpy(&n, bytes.data() + bytes_at, 8);
  const uint64_t shorter = n - cut;
  out.append(reinterpret_cast<const char*>(&shorter), 8);
  out += bytes.substr(bytes_at + 8, shorter);
  out += bytes.substr(bytes_at + 8 + n, bytes.size() - 8 - (bytes_at + 8 + n));
  const uint64_t sum = Fnv1a64(out.data(), out.size());
  out.append(reinterpret_cast<const char*>(&sum), 8);
  return out;
}

// A valid checksum over a tensor whose byte count is smaller than its
// shape is refused before any read past the end; a header without config,
// or with a huge hidden size, is an InputError naming the file.
TEST_F(NnTest, ForgedCheckpointsAreRejectedNamingTheFile) {
  const std::string dir = FreshDir("forged");
  MultitaskCnn cnn(SmallCnn());
  Checkpoint cm;
  cm.kind = "cnn";
  cm.config = CnnConfigToJson(cnn->config());
  const std::string good = dir + "/good.ckpt";
  SaveCheckpoint(good, *cnn, cm);
  const std::string bytes = ReadFile(good);
  ASSERT_EQ(Forge(bytes, 0, nullptr), bytes);  // the forger itself is faithful
  const std::string short_tensor = dir + "/short_tensor.ckpt";
  WriteBytes(short_tensor, Forge(bytes, 4, nullptr));
  for (int i = 0; i < 4; ++i) {
    MultitaskCnn m(SmallCnn());
    ExpectInputError([&] { LoadCheckpoint(short_tensor, "cnn", m.ptr().get()); },
                     {short_tensor, "bytes", "needs"});
  }
  const std::string no_config = dir + "/no_config.ckpt";
  const std::string header = Json{{"kind", "cnn"}, {"state", Json::object()}}.dump();
  WriteBytes(no_config, Forge(bytes, 0, &header));
  ExpectInputError([&] { ReadCheckpointHeader(no_config); }, {no_config, "config"});
  // A policy checkpoint whose config asks for a hidden size of 1e6.
  PolicyConfig pc;
  pc.image_dim = 8;
  pc.hidden = 16;
  pc.controller_hidden = 8;
  MasterPolicy master(pc);
  Checkpoint mm;
  mm.kind = "master";
  Json cfg = PolicyConfigToJson(pc);
  cfg["hidden"] = 1000000;
  mm.config = {{"policy", cfg}, {"vocab", eqa::Vocabulary::Build({"what color is it"}).ToJson()}};
  const std::string huge = dir + "/huge.ckpt";
  SaveCheckpoint(huge, *master, mm);
  // What agent::LoadPolicy reads first (agent_test.cc loads policies).
  ExpectInputError(
      [&] {
        const Checkpoint h = ReadCheckpointHeader(huge);
        PolicyConfigFromJson(JsonReader(h.config, huge).Field("policy"));
      },
      {huge, "hidden", "16384"});
}

}  // namespace
}  // namespace nmc::nn
