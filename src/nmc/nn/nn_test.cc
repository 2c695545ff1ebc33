// Tests of the perception CNN and the VQA model (the checkpoint format:
// checkpoint_test.cc).
//
// The scenes are hand-made (sim/test_houses.h) and rendered in the test, so
// nothing here needs a dataset. Everything runs on the CPU with two LibTorch
// threads and fixed seeds.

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

using nn::testing::ExpectInputError;
using nn::testing::SmallVqa;

namespace F = torch::nn::functional;
using sim::testing::MakeObject;
using sim::testing::OneRoom;


using NnTest = nn::testing::TorchTest;

// --- Rendering helpers ------------------------------------------------------

// OneRoom (4 x 3 m) with a refrigerator of `color` against the north wall,
// its front facing south, and optionally a sofa and a table.
sim::House RoomWithFridge(int color, bool furnished) {
  sim::House h = OneRoom();
  h.objects.push_back(MakeObject("refrigerator", 0, 2.0, 0.45, 0, 0.8, 1.8, 0.7, color));
  if (furnished) {
    h.objects.push_back(MakeObject("sofa", 0, 0.9, 2.4, 2, 1.4, 0.85, 0.8, sim::ParseColor("blue")));
    h.objects.push_back(MakeObject("table", 0, 3.2, 1.6, 0, 1.0, 0.75, 0.7, sim::ParseColor("brown")));
  }
  return h;
}

struct RenderedFrames {
  torch::Tensor rgb;       // [N, 3, S, S] in [0, 1]
  torch::Tensor depth;     // [N, 1, S, S] depth / 10 m, clipped to 1
  torch::Tensor semantic;  // [N, S, S] int64
};

// Renders `poses` of `world` at its image size.
RenderedFrames RenderPoses(const env::HouseWorld& world, const std::vector<sim::Pose>& poses) {
  const int n = static_cast<int>(poses.size());
  const int s = world.config().image_size;
  const size_t plane = static_cast<size_t>(s) * s;
  RenderedFrames out;
  out.rgb = torch::empty({n, 3, s, s});
  out.depth = torch::empty({n, 1, s, s});
  out.semantic = torch::empty({n, s, s}, torch::kLong);
  render::Frame frame;
  for (int i = 0; i < n; ++i) {
    render::Render(world.scene(), world.CameraAt(poses[i]),
                   render::kRgb | render::kDepth | render::kSemantic, &frame);
    float* r = out.rgb[i].data_ptr<float>();
    float* d = out.depth[i].data_ptr<float>();
    int64_t* c = out.semantic[i].data_ptr<int64_t>();
    for (size_t p = 0; p < plane; ++p) {
      for (int k = 0; k < 3; ++k) r[k * plane + p] = frame.rgb[3 * p + k] / 255.f;
      d[p] = std::min(1.f, frame.depth[p] / 10.f);
      c[p] = frame.semantic[p];
    }
  }
  return out;
}

// Poses in the south half of the room looking north, towards the fridge.
std::vector<sim::Pose> FridgePoses(const std::vector<double>& xs, const std::vector<double>& zs,
                                   const std::vector<int>& headings) {
  std::vector<sim::Pose> poses;
  for (double x : xs)
    for (double z : zs)
      for (int h : headings) poses.push_back({x, z, h});
  return poses;
}

// --- MultitaskCnn -----------------------------------------------------------

TEST_F(NnTest, CnnOutputShapesAt64And224) {
  torch::NoGradGuard no_grad;
  {
    CnnConfig c;  // 64, padded
    EXPECT_EQ(EncoderSide(c), 4);
    // 5x5 convolutions 3->8 at 64x64, 8->16 at 32, 16->32 at 16, 32->32 at 8.
    EXPECT_EQ(EncoderFlopsPerFrame(c),
              2 * 25 * (3 * 8 * 64 * 64 + 8 * 16 * 32 * 32 + 16 * 32 * 16 * 16 + 32 * 32 * 8 * 8));
    MultitaskCnn cnn(c);
    EXPECT_EQ(cnn->feature_dim(), 32 * 4 * 4);
    const torch::Tensor x = torch::rand({2, 3, 64, 64});
    EXPECT_EQ(cnn->Encode(x).sizes(), (std::vector<int64_t>{2, 512}));
    EXPECT_EQ(cnn->EncodeMap(x).sizes(), (std::vector<int64_t>{2, 32, 4, 4}));
    const CnnOutputs out = cnn->Forward(x);
    EXPECT_EQ(out.seg_logits.sizes(), (std::vector<int64_t>{2, 54, 64, 64}));
    EXPECT_EQ(out.depth.sizes(), (std::vector<int64_t>{2, 1, 64, 64}));
    EXPECT_EQ(out.rgb.sizes(), (std::vector<int64_t>{2, 3, 64, 64}));
    // Sigmoid heads stay inside (0, 1).
    EXPECT_GT(out.depth.min().item<float>(), 0.f);
    EXPECT_LT(out.depth.max().item<float>(), 1.f);
    EXPECT_GT(out.rgb.min().item<float>(), 0.f);
    EXPECT_LT(out.rgb.max().item<float>(), 1.f);
  }
  {
    CnnConfig c;
    c.image_size = 224;
    EXPECT_EQ(EncoderSide(c), 14);
    MultitaskCnn cnn(c);
    cnn->eval();
    EXPECT_EQ(cnn->feature_dim(), 32 * 14 * 14);
    const torch::Tensor x = torch::rand({1, 3, 224, 224});
    EXPECT_EQ(cnn->Encode(x).sizes(), (std::vector<int64_t>{1, 32 * 14 * 14}));
    const CnnOutputs out = cnn->Forward(x);
    EXPECT_EQ(out.seg_logits.sizes(), (std::vector<int64_t>{1, 54, 224, 224}));
    EXPECT_EQ(out.depth.sizes(), (std::vector<int64_t>{1, 1, 224, 224}));
    EXPECT_EQ(out.rgb.sizes(), (std::vector<int64_t>{1, 3, 224, 224}));
  }
  {
    CnnConfig c;  // EQA: unpadded at 224 -> 10x10
    c.image_size = 224;
    c.padded = false;
    EXPECT_EQ(EncoderSide(c), 10);
    // Convolution outputs of 220, 106, 49 and 20 pixels a side.
    EXPECT_EQ(EncoderFlopsPerFrame(c), 2 * 25 * (3 * 8 * 220 * 220 + 8 * 16 * 106 * 106 +
                                                 16 * 32 * 49 * 49 + 32 * 32 * 20 * 20));
    MultitaskCnn cnn(c);
    cnn->eval();
    EXPECT_EQ(cnn->feature_dim(), 3200);
    EXPECT_EQ(cnn->Encode(torch::rand({1, 3, 224, 224})).sizes(),
              (std::vector<int64_t>{1, 3200}));
  }
  {
    CnnConfig c;  // unpadded at 64: nothing left after four blocks
    c.padded = false;
    ExpectInputError([&] { EncoderSide(c); }, {"image_size", "64", "too small", "padded"});
    ExpectInputError([&] { MultitaskCnn cnn(c); }, {"image_size", "too small"});
  }
}

// EQA's decoder: the 512-channel classifier block and the skip scores from
// blocks 2 and 3 reach every head (a loss on each head's output gives the
// skip convolutions a gradient), the feature is the encoder's as before,
// and Dropout2d makes training-mode outputs random but eval-mode ones not.
TEST_F(NnTest, EqaDecoderShapesSkipsAndDropout) {
  for (const bool padded : {true, false}) {
    CnnConfig c;
    c.decoder = "eqa";
    c.decoder_channels = 24;  // EQA: 512; small for the test
    c.padded = padded;
    c.image_size = padded ? 64 : 224;
    MultitaskCnn cnn(c);
    const int s = c.image_size;
    const torch::Tensor x = torch::rand({2, 3, s, s});
    cnn->train();
    const CnnOutputs out = cnn->Forward(x);
    EXPECT_EQ(out.seg_logits.sizes(), (std::vector<int64_t>{2, 54, s, s}));
    EXPECT_EQ(out.depth.sizes(), (std::vector<int64_t>{2, 1, s, s}));
    EXPECT_EQ(out.rgb.sizes(), (std::vector<int64_t>{2, 3, s, s}));
    (out.seg_logits.mean() + out.depth.mean() + out.rgb.mean()).backward();
    int skips = 0;
    for (const auto& p : cnn->named_parameters()) {
      if (p.key().rfind("skip", 0) != 0) continue;
      ++skips;
      ASSERT_TRUE(p.value().grad().defined()) << p.key();
      EXPECT_GT(p.value().grad().abs().sum().item<float>(), 0.f) << p.key();
    }
    EXPECT_EQ(skips, 12);  // 2 blocks x 3 heads x (weight, bias)
    const CnnOutputs again = cnn->Forward(x);
    EXPECT_FALSE(torch::allclose(again.depth, out.depth));  // Dropout2d
    torch::NoGradGuard no_grad;
    cnn->eval();
    EXPECT_TRUE(torch::equal(cnn->Forward(x).depth, cnn->Forward(x).depth));
    EXPECT_EQ(cnn->Encode(x).size(1), cnn->feature_dim());
  }
}

TEST_F(NnTest, CnnConfigJsonRoundTrip) {
  CnnConfig c;
  c.image_size = 224;
  c.padded = false;
  c.channels = {4, 8, 12, 16};
  const Json j = CnnConfigToJson(c);
  const CnnConfig back = CnnConfigFromJson(JsonReader(j, "cnn"));
  EXPECT_EQ(back.image_size, 224);
  EXPECT_FALSE(back.padded);
  EXPECT_EQ(back.channels, c.channels);
  EXPECT_EQ(CnnConfigToJson(back), j);
  Json three = j;
  three["channels"] = {8, 16, 32};
  ExpectInputError([&] { CnnConfigFromJson(JsonReader(three, "cnn")); }, {"channels", "four"});
  Json small = j;
  small["image_size"] = 64;
  ExpectInputError([&] { CnnConfigFromJson(JsonReader(small, "cnn")); }, {"image_size"});
  c.decoder = "eqa";
  c.decoder_channels = 64;
  const CnnConfig eqa = CnnConfigFromJson(JsonReader(CnnConfigToJson(c), "cnn"));
  EXPECT_EQ(eqa.decoder, "eqa");
  EXPECT_EQ(eqa.decoder_channels, 64);
  // A checkpoint from before the field has the small decoder.
  Json old = j;
  old.erase("decoder");
  old.erase("decoder_channels");
  EXPECT_EQ(CnnConfigFromJson(JsonReader(old, "cnn")).decoder, "small");
  Json bad = j;
  bad["decoder"] = "unet";
  ExpectInputError([&] { CnnConfigFromJson(JsonReader(bad, "cnn.json")); }, {"cnn.json", "decoder", "unet"});
}

// Largest absolute difference of two tensors.
float MaxDiff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<float>();
}

// The folded eval-mode encoder (BatchNorm in the convolution, max-pool
// before ReLU) equals the modules as built, in NCHW and channels-last, at
// 64 padded and at an unpadded size with an odd map (5 -> 2 in block 4).
TEST_F(NnTest, FoldedEncoderEqualsTheUnfusedOne) {
  for (const bool padded : {true, false}) {
    CnnConfig c;
    c.padded = padded;
    c.image_size = padded ? 64 : 100;
    MultitaskCnn cnn(c);
    // Move the running stats and the affine terms off their defaults, so
    // the fold has something to fold.
    cnn->train();
    for (int k = 0; k < 3; ++k) cnn->Forward(torch::rand({4, 3, c.image_size, c.image_size}) * 2);
    {
      torch::NoGradGuard no_grad;
      for (const auto& p : cnn->named_parameters())
        if (p.key().find("encoder.") == 0 && p.key().find(".weight") != std::string::npos &&
            p.value().dim() == 1)
          p.value().uniform_(0.5, 2.0);  // BatchNorm gammas
    }
    cnn->eval();
    const torch::Tensor x = torch::rand({5, 3, c.image_size, c.image_size});
    torch::Tensor want;
    {
      torch::NoGradGuard no_grad;
      want = cnn->EncodeMapUnfused(x);
      ASSERT_GT(want.abs().max().item<float>(), 0.1f);  // else the test proves nothing
      EXPECT_LT(MaxDiff(cnn->EncodeMap(x), want), 1e-4f) << "padded " << padded;
      EXPECT_LT(MaxDiff(cnn->EncodeMap(x.contiguous(at::MemoryFormat::ChannelsLast)), want), 1e-4f);
      EXPECT_LT(MaxDiff(cnn->Encode(x), want.flatten(1)), 1e-4f);
    }
    {
      c10::InferenceMode inference;
      EXPECT_LT(MaxDiff(cnn->Encode(x), want.flatten(1)), 1e-4f);
    }
    // With gradients on, Encode runs the modules and gradients reach them.
    const torch::Tensor with_grad = cnn->Encode(x);
    EXPECT_TRUE(torch::equal(with_grad, want.flatten(1)));
    with_grad.sum().backward();
    EXPECT_TRUE(cnn->named_parameters()["encoder.0.weight"].grad().defined());
    // A weight changed in place (an optimizer step, a checkpoint load)
    // rebuilds the folded copy.
    torch::NoGradGuard no_grad;
    cnn->named_parameters()["encoder.0.weight"].mul_(-1.5);
    cnn->named_buffers()["encoder.5.running_mean"].add_(0.25);
    const torch::Tensor moved = cnn->EncodeMapUnfused(x);
    ASSERT_GT(MaxDiff(moved, want), 1e-2f);
    EXPECT_LT(MaxDiff(cnn->EncodeMap(x), moved), 1e-4f);
  }
}

// A hundred steps of Adam on 8 fixed frames of a furnished room lower
// cnn_train.cc's loss (CE + 10 smooth-L1 rgb + 10 smooth-L1 depth) well.
TEST_F(NnTest, CnnTrainingLowersTheLossOnFixedFrames) {
  sim::AgentConfig agent;
  agent.image_size = 64;
  const env::HouseWorld world(RoomWithFridge(sim::ParseColor("red"), true), agent);
  std::vector<sim::Pose> poses;
  for (int i = 0; i < 8; ++i)  // around the room, every heading quadrant
    poses.push_back({0.8 + 0.8 * (i % 4), 1.0 + 1.0 * (i / 4), (i * 11 + 3) % 40});
  const RenderedFrames f = RenderPoses(world, poses);
  // The frames show more than one class (walls, floor, objects).
  EXPECT_GE((torch::bincount(f.semantic.flatten()) > 0).sum().item<int64_t>(), 4);

  MultitaskCnn cnn(CnnConfig{});
  cnn->train();
  torch::optim::Adam opt(cnn->parameters(), torch::optim::AdamOptions(1e-3));
  auto loss_fn = [&](const CnnOutputs& out) {
    return F::cross_entropy(out.seg_logits, f.semantic) +
           10 * F::smooth_l1_loss(out.rgb, f.rgb) + 10 * F::smooth_l1_loss(out.depth, f.depth);
  };
  const auto t0 = std::chrono::steady_clock::now();
  double first = 0, last = 0;
  const int steps = 100;
  for (int step = 0; step < steps; ++step) {
    opt.zero_grad();
    const torch::Tensor loss = loss_fn(cnn->Forward(f.rgb));
    loss.backward();
    opt.step();
    const double v = loss.item<double>();
    ASSERT_TRUE(std::isfinite(v)) << "step " << step;
    if (step == 0) first = v;
    last = v;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ cnn: loss %.3f -> %.3f in %d steps, %.1f s ]\n", first, last, steps, secs);
  EXPECT_LT(last, 0.6 * first);
  // Segmentation has learnt something beyond the majority class.
  torch::NoGradGuard no_grad;
  cnn->eval();
  const CnnOutputs out = cnn->Forward(f.rgb);
  const double acc = (out.seg_logits.argmax(1) == f.semantic).to(torch::kDouble).mean().item<double>();
  const torch::Tensor counts = torch::bincount(f.semantic.flatten());
  const double majority = counts.max().item<double>() / f.semantic.numel();
  std::printf("[ cnn: pixel accuracy %.3f (majority class %.3f) ]\n", acc, majority);
  EXPECT_GT(acc, majority + 0.1);
}

// --- VqaModel ---------------------------------------------------------------

// Trains `model` full-batch for `steps` steps of Adam; returns the final
// train-mode loss.
double TrainVqaSteps(VqaModel model, const torch::Tensor& feats, const torch::Tensor& tokens,
                     const torch::Tensor& lengths, const torch::Tensor& answers, int steps,
                     double lr) {
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(lr));
  model->train();
  double last = 0;
  for (int s = 0; s < steps; ++s) {
    opt.zero_grad();
    const torch::Tensor loss = F::cross_entropy(model->Forward(feats, tokens, lengths).logits, answers);
    loss.backward();
    opt.step();
    last = loss.item<double>();
  }
  return last;
}

double Accuracy(VqaModel model, const torch::Tensor& feats, const torch::Tensor& tokens,
                const torch::Tensor& lengths, const torch::Tensor& answers) {
  torch::NoGradGuard no_grad;
  model->eval();
  const torch::Tensor pred = model->Forward(feats, tokens, lengths).logits.argmax(1);
  return (pred == answers).to(torch::kDouble).mean().item<double>();
}

// "What color is the refrigerator?" over rendered views of a fridge in six
// colours, encoded by an untrained, frozen CNN: the answer is only in the
// image, so a model that reads the features learns it and one that sees
// the question alone cannot beat the 1/6 prior.
TEST_F(NnTest, VqaLearnsTheColourOfARenderedFridge) {
  const std::vector<std::string> colours = {"red", "blue", "green", "yellow", "white", "black"};
  const int k = static_cast<int>(colours.size());
  sim::AgentConfig agent;
  agent.image_size = 64;
  MultitaskCnn cnn(CnnConfig{});
  cnn->eval();
  // Views: train poses and held-out poses between them.
  const auto train_poses = FridgePoses({1.4, 2.0, 2.6}, {2.0, 2.6}, {29, 30, 31});
  const auto test_poses = FridgePoses({1.7, 2.3}, {2.3}, {29, 30, 31});
  std::vector<torch::Tensor> train_feats, test_feats;  // per colour [P, F]
  {
    torch::NoGradGuard no_grad;
    for (const std::string& name : colours) {
      const int colour = sim::ParseColor(name);
      ASSERT_GE(colour, 0) << name;
      const env::HouseWorld world(RoomWithFridge(colour, false), agent);
      train_feats.push_back(cnn->Encode(RenderPoses(world, train_poses).rgb));
      test_feats.push_back(cnn->Encode(RenderPoses(world, test_poses).rgb));
    }
  }
  const int64_t fdim = cnn->feature_dim();
  // An untrained CNN's features are small (about 0.02, colours differing
  // by about 0.002): standardise each dimension with the train views'
  // statistics, as one would a frozen encoder's output.
  {
    const torch::Tensor all = torch::cat(train_feats);
    const torch::Tensor mean = all.mean(0), sd = all.std(0) + 1e-6;
    for (auto* v : {&train_feats, &test_feats})
      for (torch::Tensor& t : *v) t = (t - mean) / sd;
  }
  // Examples: five random views of one colour each, balanced over colours.
  auto make = [&](const std::vector<torch::Tensor>& per_colour, int per_class, uint64_t seed,
                  torch::Tensor* feats, torch::Tensor* answers) {
    Rng rng(seed);
    std::vector<torch::Tensor> rows;
    std::vector<int64_t> ans;
    for (int c = 0; c < k; ++c)
      for (int e = 0; e < per_class; ++e) {
        std::vector<torch::Tensor> frames;
        for (int t = 0; t < 5; ++t)
          frames.push_back(per_colour[c][rng.UniformInt(0, per_colour[c].size(0) - 1)]);
        rows.push_back(torch::stack(frames));
        ans.push_back(c);
      }
    *feats = torch::stack(rows);
    *answers = torch::tensor(ans, torch::kLong);
  };
  torch::Tensor xtr, ytr, xte, yte;
  make(train_feats, 10, 1, &xtr, &ytr);
  make(test_feats, 5, 2, &xte, &yte);
  ASSERT_EQ(xtr.sizes(), (std::vector<int64_t>{6 * 10, 5, fdim}));
  // The same question for every example.
  const eqa::Vocabulary vocab = eqa::Vocabulary::Build({"what color is the refrigerator"});
  const std::vector<int> ids = vocab.Encode("what color is the refrigerator");
  torch::Tensor row = torch::zeros({1, static_cast<int64_t>(ids.size()) + 2}, torch::kLong);
  for (size_t i = 0; i < ids.size(); ++i) row[0][i] = ids[i];
  auto tokens = [&](int64_t n) { return row.expand({n, row.size(1)}).contiguous(); };
  auto lengths = [&](int64_t n) { return torch::full({n}, static_cast<int64_t>(ids.size()), torch::kLong); };

  VqaModel model(SmallVqa(vocab.size(), fdim, k, 0.1));
  const double loss = TrainVqaSteps(model, xtr, tokens(xtr.size(0)), lengths(xtr.size(0)), ytr, 300, 1e-3);
  const double train_acc = Accuracy(model, xtr, tokens(xtr.size(0)), lengths(xtr.size(0)), ytr);
  const double test_acc = Accuracy(model, xte, tokens(xte.size(0)), lengths(xte.size(0)), yte);
  std::printf("[ vqa colour: final loss %.3f, train acc %.3f, held-out views acc %.3f ]\n", loss,
              train_acc, test_acc);
  EXPECT_GT(train_acc, 0.9);
  EXPECT_GT(test_acc, 0.6);

  // Question only: the same model on blank features answers one colour.
  torch::manual_seed(7);
  VqaModel blind(SmallVqa(vocab.size(), fdim, k, 0.1));
  const torch::Tensor blank = torch::zeros_like(xtr);
  TrainVqaSteps(blind, blank, tokens(xtr.size(0)), lengths(xtr.size(0)), ytr, 100, 1e-3);
  const double blind_acc = Accuracy(blind, blank, tokens(xtr.size(0)), lengths(xtr.size(0)), ytr);
  std::printf("[ vqa colour: question-only acc %.3f ]\n", blind_acc);
  EXPECT_LE(blind_acc, 1.0 / k + 1e-9);
}

TEST_F(NnTest, AttentionIsADistributionOverFrames) {
  VqaModel model(SmallVqa(12, 40, 7, 0.5));
  const int b = 6;
  const torch::Tensor feats = torch::randn({b, 5, 40}) * 3;
  const torch::Tensor tokens = torch::randint(1, 12, {b, 9}, torch::kLong);
  const torch::Tensor lengths = torch::tensor(std::vector<int64_t>{1, 3, 9, 5, 2, 7}, torch::kLong);
  for (bool train : {true, false}) {
    model->train(train);
    const VqaOutputs out = model->Forward(feats, tokens, lengths);
    EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{b, 7}));
    ASSERT_EQ(out.attention.sizes(), (std::vector<int64_t>{b, 5}));
    EXPECT_GE(out.attention.min().item<float>(), 0.f);
    const torch::Tensor sums = out.attention.sum(1);
    EXPECT_LT((sums - 1).abs().max().item<float>(), 1e-5) << sums;
  }
}

TEST_F(NnTest, QuestionEncoderReadsTheLastRealToken) {
  QuestionEncoderConfig qc;
  qc.vocab_size = 20;
  qc.embed_dim = 16;
  qc.hidden = 24;
  qc.layers = 2;
  QuestionEncoder enc(qc);
  enc->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor lengths = torch::tensor(std::vector<int64_t>{3, 6, 1, 8}, torch::kLong);
  torch::Tensor tokens = torch::randint(1, 20, {4, 8}, torch::kLong);
  for (int i = 0; i < 4; ++i)
    for (int t = lengths[i].item<int64_t>(); t < 8; ++t) tokens[i][t] = 0;  // <NULL>
  const torch::Tensor base = enc->Forward(tokens, lengths);
  EXPECT_EQ(base.sizes(), (std::vector<int64_t>{4, 24}));
  // Junk in the padding region changes nothing.
  torch::Tensor junk = tokens.clone();
  for (int i = 0; i < 4; ++i)
    for (int t = lengths[i].item<int64_t>(); t < 8; ++t) junk[i][t] = 1 + (i + t) % 19;
  EXPECT_TRUE(torch::equal(enc->Forward(junk, lengths), base));
  // A shorter padding (the batch's max length smaller) changes nothing either.
  const torch::Tensor wider = torch::cat({tokens, torch::zeros({4, 3}, torch::kLong)}, 1);
  EXPECT_TRUE(torch::allclose(enc->Forward(wider, lengths), base, 0, 1e-6));
  // The output is the state at length - 1: row 0 alone equals row 0 cut to
  // its length.
  const torch::Tensor cut = enc->Forward(tokens.slice(0, 0, 1).slice(1, 0, 3),
                                         torch::tensor(std::vector<int64_t>{3}, torch::kLong));
  EXPECT_TRUE(torch::allclose(cut[0], base[0], 0, 1e-6));
  // But a real token does matter.
  torch::Tensor changed = tokens.clone();
  changed[1][5] = changed[1][5].item<int64_t>() % 19 + 1;
  const torch::Tensor out = enc->Forward(changed, lengths);
  EXPECT_FALSE(torch::allclose(out[1], base[1]));
  EXPECT_TRUE(torch::equal(out[0], base[0]));
}

TEST_F(NnTest, VqaConfigJsonRoundTrip) {
  const VqaConfig c = SmallVqa(57, 3200, 41, 0.25);
  const Json j = VqaConfigToJson(c);
  const VqaConfig back = VqaConfigFromJson(JsonReader(j, "vqa"));
  EXPECT_EQ(VqaConfigToJson(back), j);
  EXPECT_EQ(back.question.vocab_size, 57);
  EXPECT_EQ(back.image_dim, 3200);
  EXPECT_EQ(back.num_answers, 41);
  EXPECT_DOUBLE_EQ(back.dropout, 0.25);
  Json bad = j;
  bad["hidden"] = 16;
  ExpectInputError([&] { VqaConfigFromJson(JsonReader(bad, "vqa")); }, {"hidden", "question_hidden"});
  // A checkpoint from before EQA's transforms loads without them.
  Json old = j;
  old.erase("question_transforms");
  EXPECT_FALSE(VqaConfigFromJson(JsonReader(old, "vqa")).question_transforms);
}

// EQA's question and image transforms: two more layers, dropout only in
// training mode, attention still a distribution over the frames.
TEST_F(NnTest, VqaQuestionTransforms) {
  VqaConfig c = SmallVqa(20, 48, 7, 0.5);
  VqaModel plain(c);
  c.question_transforms = true;
  VqaModel tr(c);
  EXPECT_EQ(tr->parameters().size(), plain->parameters().size() + 4);
  EXPECT_TRUE(VqaConfigFromJson(JsonReader(VqaConfigToJson(c), "vqa")).question_transforms);
  const torch::Tensor feats = torch::rand({3, 5, 48});
  const torch::Tensor tokens = torch::randint(1, 20, {3, 6}, torch::kLong);
  const torch::Tensor lengths = torch::full({3}, 6, torch::kLong);
  torch::NoGradGuard no_grad;
  tr->eval();
  const VqaOutputs a = tr->Forward(feats, tokens, lengths);
  EXPECT_TRUE(torch::equal(a.logits, tr->Forward(feats, tokens, lengths).logits));
  EXPECT_EQ(a.logits.sizes(), (std::vector<int64_t>{3, 7}));
  EXPECT_TRUE(torch::allclose(a.attention.sum(1), torch::ones({3})));
  tr->train();
  EXPECT_FALSE(torch::allclose(tr->Forward(feats, tokens, lengths).logits, a.logits));
}

// The learned question-only baseline: the same model, its answers the same
// whatever the frames; an older checkpoint's config loads without it.
TEST_F(NnTest, VqaQuestionOnlyIgnoresTheFrames) {
  VqaConfig c = SmallVqa(20, 48, 7, 0.5);
  c.question_only = true;
  VqaModel blind(c);
  EXPECT_EQ(blind->parameters().size(), VqaModel(SmallVqa(20, 48, 7, 0.5))->parameters().size());
  Json old = VqaConfigToJson(c);
  EXPECT_TRUE(VqaConfigFromJson(JsonReader(old, "vqa")).question_only);
  old.erase("question_only");
  EXPECT_FALSE(VqaConfigFromJson(JsonReader(old, "vqa")).question_only);
  const torch::Tensor tokens = torch::randint(1, 20, {3, 6}, torch::kLong);
  const torch::Tensor lengths = torch::full({3}, 6, torch::kLong);
  torch::NoGradGuard no_grad;
  blind->eval();
  const torch::Tensor a = blind->Forward(torch::rand({3, 5, 48}), tokens, lengths).logits;
  EXPECT_TRUE(torch::equal(a, blind->Forward(torch::rand({3, 5, 48}), tokens, lengths).logits));
  c.question_only = false;
  VqaModel sighted(c);
  sighted->eval();
  EXPECT_FALSE(torch::equal(sighted->Forward(torch::rand({3, 5, 48}), tokens, lengths).logits,
                            sighted->Forward(torch::rand({3, 5, 48}), tokens, lengths).logits));
}

}  // namespace
}  // namespace nmc::nn
