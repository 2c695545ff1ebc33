// Tests of the training pipeline: the feature cache, the frame sampler and
// the CNN and VQA training loops with their checkpoints.
//
// The TrainTest cases share one tiny dataset (3 / 1 / 1 houses) built once
// in SetUpTestSuite; ctest runs each case in a process of its own, so every
// directory is private to the process.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "nmc/core/test_files.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/thread_pool.h"
#include "nmc/env/env.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/test_datasets.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/test_util.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/vqa.h"
#include "nmc/render/renderer.h"
#include "nmc/sim/test_houses.h"
#include "nmc/sim/types.h"
#include "nmc/train/bc.h"
#include "nmc/train/cnn_train.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/env/worlds.h"
#include "nmc/train/frames.h"
#include "nmc/train/vqa_train.h"
#include "nmc/task/trace.h"

namespace nmc::train {
namespace {

using agent::EncodeQuestion;
using agent::FeatureExtractor;
using agent::LoadCnn;
using agent::LoadVqa;
using agent::VqaBundle;

using namespace nn::testing;

namespace fs = std::filesystem;
using namespace sim::testing;

fs::path ScratchRoot() { return nmc::testing::ScratchRoot("nmc_train_test"); }
std::string FreshDir(const std::string& name) {
  return nmc::testing::FreshDir("nmc_train_test", name);
}

// Largest absolute difference over every tensor (names must agree);
// 0 means bitwise equal floats.
double MaxTensorDiff(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto ta = Tensors(a), tb = Tensors(b);
  EXPECT_EQ(ta.size(), tb.size());
  double worst = 0;
  for (const auto& [name, t] : ta) {
    auto it = tb.find(name);
    if (it == tb.end()) {
      ADD_FAILURE() << name << " missing";
      return INFINITY;
    }
    worst = std::max(worst, (t.to(torch::kDouble) - it->second.to(torch::kDouble)).abs().max().item<double>());
  }
  return worst;
}

// --- The tiny dataset -------------------------------------------------------

class TrainTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto t0 = std::chrono::steady_clock::now();
    const eqa::DatasetConfig c = eqa::testing::SmallestConfig();
    data_ = new eqa::Dataset(eqa::BuildDataset(c, /*progress=*/false));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[ tiny dataset: %zu questions over %zu houses, built in %.2f s ]\n",
                data_->questions.size(), data_->houses.size(), s);
  }
  static void TearDownTestSuite() {
    delete data_;
    data_ = nullptr;
    std::error_code ec;
    fs::remove_all(ScratchRoot(), ec);
  }
  void SetUp() override {
    torch::set_num_threads(TorchThreads());
    torch::manual_seed(5);
  }
  const eqa::Dataset& d() const { return *data_; }

  static CnnTrainConfig QuickCnnConfig(int steps) {
    CnnTrainConfig c;
    c.batch = 4;
    c.steps = steps;
    c.checkpoint_every = 10;
    c.eval_every = 1000;
    c.eval_batches = 1;
    c.threads = TorchThreads();
    c.seed = 11;
    return c;
  }

  static eqa::Dataset* data_;
};
eqa::Dataset* TrainTest::data_ = nullptr;

// StatesAt gives the values of advanced indexing, and its gradient adds
// repeated rows in index order: the same bits at 1 and 2 threads, where
// advanced indexing's backward adds them with atomic adds across threads.
TEST(StatesAtTest, GathersLikeIndexingWithAGradientThatNeverDependsOnThreads) {
  torch::manual_seed(3);
  const torch::Tensor states0 = torch::randn({6, 40, 16});
  // Many picks of few states, as controller decisions share planner states.
  const torch::Tensor b = torch::randint(0, 6, {5000}, torch::kLong);
  const torch::Tensor t = torch::randint(0, 3, {5000}, torch::kLong);
  const torch::Tensor w = torch::randn({5000, 16});
  auto grad_at = [&](int threads) {
    torch::set_num_threads(threads);
    const torch::Tensor states = states0.clone().requires_grad_(true);
    const torch::Tensor picked = train::StatesAt(states, b, t);
    EXPECT_TRUE(torch::equal(picked, states0.index({b, t})));
    (picked * w).sum().backward();
    return states.grad().clone();
  };
  const torch::Tensor one = grad_at(1);
  for (int run = 0; run < 3; ++run) EXPECT_TRUE(torch::equal(grad_at(2), one)) << "run " << run;
  // The gradient is the sum of each state's picks.
  torch::Tensor want = torch::zeros_like(states0);
  const auto bb = b.accessor<int64_t, 1>(), tt = t.accessor<int64_t, 1>();
  for (int64_t i = 0; i < b.size(0); ++i) want[bb[i]][tt[i]] += w[i];
  EXPECT_TRUE(torch::allclose(one, want, 1e-4, 1e-4));
  torch::set_num_threads(TorchThreads());
}

TEST_F(TrainTest, FrameSamplerBatchesAreDeterministic) {
  ThreadPool pool(2);
  const FrameSampler s(d(), eqa::Split::kTrain, 64, 0.5, 10.f, &pool);
  EXPECT_EQ(s.num_worlds(), 3);
  const FrameBatch a = s.Batch(7, 3, 5);
  ASSERT_EQ(a.rgb.sizes(), (std::vector<int64_t>{5, 3, 64, 64}));
  ASSERT_EQ(a.depth.sizes(), (std::vector<int64_t>{5, 1, 64, 64}));
  ASSERT_EQ(a.semantic.sizes(), (std::vector<int64_t>{5, 64, 64}));
  EXPECT_EQ(a.semantic.scalar_type(), torch::kLong);
  EXPECT_GE(a.rgb.min().item<float>(), 0.f);
  EXPECT_LE(a.rgb.max().item<float>(), 1.f);
  EXPECT_GE(a.depth.min().item<float>(), 0.f);
  EXPECT_LE(a.depth.max().item<float>(), 1.f);
  EXPECT_GE(a.semantic.min().item<int64_t>(), 0);
  EXPECT_LT(a.semantic.max().item<int64_t>(), 54);
  // Same (seed, index): the same frames, whatever the pool.
  const FrameBatch b = s.Batch(7, 3, 5);
  EXPECT_TRUE(torch::equal(a.rgb, b.rgb));
  EXPECT_TRUE(torch::equal(a.depth, b.depth));
  EXPECT_TRUE(torch::equal(a.semantic, b.semantic));
  ThreadPool one(1);
  const FrameSampler s1(d(), eqa::Split::kTrain, 64, 0.5, 10.f, &one);
  EXPECT_TRUE(torch::equal(a.rgb, s1.Batch(7, 3, 5).rgb));
  // Another index or seed: other frames.
  EXPECT_FALSE(torch::equal(a.rgb, s.Batch(7, 4, 5).rgb));
  EXPECT_FALSE(torch::equal(a.rgb, s.Batch(8, 3, 5).rgb));
  // The other splits have their own houses; a split without houses is an
  // input error.
  EXPECT_EQ(FrameSampler(d(), eqa::Split::kVal, 64, 0.5, 10.f, &pool).num_worlds(), 1);
  eqa::Dataset no_val = d();
  for (auto& [name, split] : no_val.split_of)
    if (split == eqa::Split::kVal) split = eqa::Split::kTrain;
  ExpectInputError([&] { FrameSampler(no_val, eqa::Split::kVal, 64, 0.5, 10.f, &pool); },
                   {"val", "no houses"});
}

TEST_F(TrainTest, VqaExamplesUseTheLastFramesOfEachPath) {
  nn::MultitaskCnn cnn = SmallEvalCnn();
  const env::Worlds worlds(d().houses, d().config.agent, 64);
  ASSERT_EQ(worlds.size(), static_cast<int>(d().houses.size()));
  agent::FeatureExtractor fx(cnn, 2);
  const VqaExamples ex = MakeVqaExamples(d(), eqa::Split::kTrain, 5, &fx, worlds);
  std::vector<const eqa::QuestionRecord*> recs;
  for (const auto& r : d().questions)
    if (d().SplitOf(r.question) == eqa::Split::kTrain) recs.push_back(&r);
  ASSERT_EQ(ex.size(), static_cast<int>(recs.size()));
  ASSERT_GT(ex.size(), 0);
  EXPECT_EQ(ex.features.sizes(), (std::vector<int64_t>{ex.size(), 5, fx.feature_dim()}));
  EXPECT_EQ(ex.tokens.size(0), ex.size());
  for (int i = 0; i < ex.size(); ++i) {
    const eqa::QuestionRecord& r = *recs[i];
    const std::vector<int> ids = d().vocab.Encode(r.question.text);
    ASSERT_EQ(ex.lengths[i].item<int64_t>(), static_cast<int64_t>(ids.size()));
    for (size_t t = 0; t < ids.size(); ++t) EXPECT_EQ(ex.tokens[i][t].item<int64_t>(), ids[t]);
    for (int64_t t = ids.size(); t < ex.tokens.size(1); ++t)
      EXPECT_EQ(ex.tokens[i][t].item<int64_t>(), eqa::Vocabulary::kNull);
    EXPECT_EQ(ex.answers[i].item<int64_t>(), d().answers.Id(r.question.answer));
    EXPECT_EQ(ex.types[i], r.question.type);
    // Frame k is path pose len - 5 + k (the last one is where it stops).
    const int len = static_cast<int>(r.path.poses.size());
    for (int k = 0; k < 5; ++k) {
      const sim::Pose pose = r.path.poses[std::max(0, len - 5 + k)];
      const torch::Tensor want = fx.Features({{&worlds.Of(r.question.house), pose}});
      EXPECT_TRUE(torch::equal(ex.features[i][k], want[0])) << "question " << i << " frame " << k;
    }
  }
  // EncodeQuestion: <START> words <END>, unknown words reported.
  torch::Tensor tokens, lengths;
  std::vector<std::string> unknown;
  EncodeQuestion(d().vocab, "what color is the zyzzyva?", &tokens, &lengths, &unknown);
  EXPECT_EQ(tokens.sizes(), (std::vector<int64_t>{1, 7}));
  EXPECT_EQ(lengths[0].item<int64_t>(), 7);
  EXPECT_EQ(tokens[0][0].item<int64_t>(), eqa::Vocabulary::kStart);
  EXPECT_EQ(tokens[0][6].item<int64_t>(), eqa::Vocabulary::kEnd);
  EXPECT_EQ(tokens[0][5].item<int64_t>(), eqa::Vocabulary::kUnk);
  EXPECT_EQ(unknown, std::vector<std::string>{"zyzzyva"});
}

// TrainCnn writes a checkpoint that LoadCnn reads back; a run interrupted
// at step 20 and resumed to 30 ends with the parameters of an uninterrupted
// 30-step run.
TEST_F(TrainTest, TrainCnnCheckpointsAndResumesExactly) {
  const std::string dir = FreshDir("cnn");
  const std::string full = dir + "/full.ckpt", parts = dir + "/parts.ckpt";

  const CnnMetrics m = TrainCnn(d(), QuickCnnConfig(30), full, /*resume=*/false, /*progress=*/false);
  EXPECT_TRUE(std::isfinite(m.loss));
  EXPECT_GE(m.pixel_accuracy, 0);
  EXPECT_LE(m.pixel_accuracy, 1);
  EXPECT_GE(m.mean_iou, 0);
  EXPECT_LE(m.mean_iou, 1);
  EXPECT_GE(m.depth_error_m, 0);
  const nn::Checkpoint header = nn::ReadCheckpointHeader(full);
  EXPECT_EQ(header.kind, "cnn");
  EXPECT_EQ(header.state.value("step", -1), 30);
  ASSERT_EQ(header.state.at("history").size(), 1u);
  EXPECT_EQ(header.state.at("history")[0].value("step", -1), 30);
  // The last history row is the metrics TrainCnn returned.
  EXPECT_DOUBLE_EQ(header.state.at("history")[0].value("loss", -1.0), m.loss);
  EXPECT_FALSE(header.optimizer.empty());
  nn::MultitaskCnn loaded = LoadCnn(full);
  EXPECT_FALSE(loaded->is_training());
  EXPECT_EQ(nn::CnnConfigToJson(loaded->config()), header.config);
  EXPECT_EQ(loaded->config().image_size, d().config.agent.image_size);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();

  // 20 steps, then resume to 30.
  TrainCnn(d(), QuickCnnConfig(20), parts, false, false);
  EXPECT_EQ(nn::ReadCheckpointHeader(parts).state.value("step", -1), 20);
  ::testing::internal::CaptureStderr();
  TrainCnn(d(), QuickCnnConfig(30), parts, /*resume=*/true, /*progress=*/true);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("resuming " + parts + " at step 20"), std::string::npos) << log;
  const nn::Checkpoint resumed = nn::ReadCheckpointHeader(parts);
  EXPECT_EQ(resumed.state.value("step", -1), 30);
  // The history of the first part was carried over: rows at 20 and 30.
  ASSERT_EQ(resumed.state.at("history").size(), 2u);
  EXPECT_EQ(resumed.state.at("history")[0].value("step", -1), 20);
  EXPECT_EQ(resumed.state.at("history")[1].value("step", -1), 30);
  const double diff = MaxTensorDiff(*LoadCnn(parts), *loaded);
  std::printf("[ resumed vs uninterrupted: max parameter difference %g ]\n", diff);
  EXPECT_LE(diff, 1e-6);
  EXPECT_DOUBLE_EQ(resumed.state.at("history")[1].value("loss", -1.0), m.loss);

  // Resuming a finished run trains no further and leaves the file alone.
  const std::string before = ReadFile(parts);
  TrainCnn(d(), QuickCnnConfig(30), parts, true, false);
  EXPECT_EQ(ReadFile(parts), before);
  // LoadCnn refuses other kinds.
  nn::VqaModel vqa(nn::VqaConfig{});
  nn::Checkpoint vm;
  vm.kind = "vqa";
  vm.config = nn::VqaConfigToJson(nn::VqaConfig{});
  nn::SaveCheckpoint(dir + "/vqa.ckpt", *vqa, vm);
  ExpectInputError([&] { LoadCnn(dir + "/vqa.ckpt"); }, {"vqa.ckpt", "holds a 'vqa' model, expected 'cnn'"});
}

// Regression: the logged train_loss (a moving average) once restarted at
// 0 after a resume; it is kept in the checkpoint state now.
TEST_F(TrainTest, TrainCnnResumeKeepsTheLoggedTrainLoss) {
  const std::string dir = FreshDir("cnn_loss");
  const std::string full = dir + "/full.ckpt", parts = dir + "/parts.ckpt";
  TrainCnn(d(), QuickCnnConfig(15), full, false, false);
  TrainCnn(d(), QuickCnnConfig(10), parts, false, false);
  TrainCnn(d(), QuickCnnConfig(15), parts, /*resume=*/true, false);
  const Json hf = nn::ReadCheckpointHeader(full).state.at("history");
  const Json hp = nn::ReadCheckpointHeader(parts).state.at("history");
  ASSERT_EQ(hp.back().value("step", -1), 15);
  ASSERT_EQ(hf.back().value("step", -1), 15);
  const double want = hf.back().value("train_loss", -1.0);
  const double got = hp.back().value("train_loss", -1.0);
  EXPECT_NEAR(got, want, 1e-6 * std::abs(want))
      << "a resumed run logs another train loss than an uninterrupted one";
}

TEST_F(TrainTest, TrainVqaKeepsTheBestEpochWithVocabulary) {
  const std::string dir = FreshDir("vqa");
  const std::string ckpt = dir + "/vqa.ckpt";
  nn::MultitaskCnn cnn = SmallEvalCnn();
  VqaTrainConfig c;
  c.epochs = 4;
  c.batch = 4;
  c.lr = 1e-3;
  c.threads = TorchThreads();
  c.checkpoint_every = 2;
  c.seed = 4;
  const VqaReport report = TrainVqa(d(), cnn, c, ckpt, /*resume=*/false, /*progress=*/false);
  int val_questions = 0;
  for (const auto& r : d().questions) val_questions += d().SplitOf(r.question) == eqa::Split::kVal;
  ASSERT_GT(val_questions, 0) << "the fixture must have validation questions";
  EXPECT_EQ(report.overall.count, val_questions);
  EXPECT_GE(report.overall.accuracy, 0);
  EXPECT_LE(report.overall.accuracy, 1);
  EXPECT_GT(report.overall.mrr, 0);
  EXPECT_LE(report.overall.mrr, 1);
  EXPECT_GE(report.overall.mrr, report.overall.accuracy);
  ASSERT_TRUE(fs::exists(ckpt));
  ASSERT_TRUE(fs::exists(ckpt + ".last"));
  EXPECT_EQ(nn::ReadCheckpointHeader(ckpt + ".last").state.value("epoch", -1), 4);
  EXPECT_EQ(nn::ReadCheckpointHeader(ckpt + ".last").state.at("history").size(), 4u);

  VqaBundle b = LoadVqa(ckpt);
  EXPECT_FALSE(b.model->is_training());
  EXPECT_EQ(b.vocab.ToJson(), d().vocab.ToJson());
  EXPECT_EQ(b.answers.ToJson(), d().answers.ToJson());
  EXPECT_EQ(b.model->config().question.vocab_size, d().vocab.size());
  EXPECT_EQ(b.model->config().num_answers, d().answers.size());
  EXPECT_EQ(b.model->config().image_dim, cnn->feature_dim());
  // The best checkpoint holds the epoch whose val accuracy TrainVqa reports.
  const nn::Checkpoint h = nn::ReadCheckpointHeader(ckpt);
  EXPECT_DOUBLE_EQ(h.state.value("best_val_accuracy", -1.0), report.overall.accuracy);
  const int best_epoch = h.state.value("epoch", -1);
  EXPECT_GE(best_epoch, 1);
  EXPECT_LE(best_epoch, 4);
  // The loaded model answers a typed question.
  torch::Tensor tokens, lengths;
  EncodeQuestion(b.vocab, d().questions[0].question.text, &tokens, &lengths);
  torch::NoGradGuard no_grad;
  const nn::VqaOutputs out =
      b.model->Forward(torch::zeros({1, 5, cnn->feature_dim()}), tokens, lengths);
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{1, d().answers.size()}));
  // LoadVqa refuses a CNN checkpoint.
  nn::Checkpoint cm;
  cm.kind = "cnn";
  cm.config = nn::CnnConfigToJson(cnn->config());
  nn::SaveCheckpoint(dir + "/cnn.ckpt", *cnn, cm);
  ExpectInputError([&] { LoadVqa(dir + "/cnn.ckpt"); }, {"cnn.ckpt", "holds a 'cnn' model, expected 'vqa'"});
}

// Agent-view VQA examples come from the traces of train (or val) questions
// only, with the frames the agent answered from and the true answer; a
// trace file with a test question is refused before any training.
TEST_F(TrainTest, AgentViewVqaExamplesUseOnlyTheirSplitAndRefuseTestTraces) {
  const std::string dir = FreshDir("vqa_agent_view");
  nn::MultitaskCnn cnn = SmallEvalCnn();
  const env::Worlds worlds(d().houses, d().config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, 1);
  std::vector<task::Trace> traces;
  std::map<eqa::Split, int> per_split;
  for (const eqa::QuestionRecord& r : d().questions) {
    task::Trace t;
    t.question_id = r.question.id;
    t.house = r.question.house;
    // Two frames only (fewer than five: the first is repeated), from the
    // start of the expert path, not its end: not the expert's view.
    t.poses = {r.path.poses[0]};
    t.answer_poses = {r.path.poses[0], r.path.poses[std::min<int>(1, r.path.size() - 1)]};
    traces.push_back(t);
    ++per_split[d().SplitOf(r.question)];
  }
  ASSERT_GT(per_split[eqa::Split::kTrain], 0);
  ASSERT_GT(per_split[eqa::Split::kTest], 0);
  const VqaExamples ex = AgentViewExamples(d(), traces, eqa::Split::kTrain, 5, &fx, worlds, "t.json");
  ASSERT_EQ(ex.size(), per_split[eqa::Split::kTrain]);
  int k = 0;
  for (const eqa::QuestionRecord& r : d().questions) {
    if (d().SplitOf(r.question) != eqa::Split::kTrain) continue;
    EXPECT_EQ(ex.answers[k].item<int64_t>(), d().answers.Id(r.question.answer));
    const sim::Pose& first = r.path.poses[0];
    const torch::Tensor f0 = fx.Features({{&worlds.Of(r.question.house), first}});
    for (int j = 0; j < 4; ++j) EXPECT_TRUE(torch::allclose(ex.features[k][j], f0[0])) << k << " " << j;
    ++k;
  }
  // Concatenated with the expert examples: every row kept, tokens padded.
  const VqaExamples expert = MakeVqaExamples(d(), eqa::Split::kTrain, 5, &fx, worlds);
  const VqaExamples both = ConcatExamples(expert, ex);
  EXPECT_EQ(both.size(), expert.size() + ex.size());
  EXPECT_TRUE(both.answers.slice(0, expert.size()).equal(ex.answers));
  // A question the dataset lacks is named.
  std::vector<task::Trace> bad = {traces[0]};
  bad[0].question_id = 99999;
  ExpectInputError([&] { AgentViewExamples(d(), bad, eqa::Split::kTrain, 5, &fx, worlds, "t.json"); },
                   {"t.json", "question_id"});
  // TrainVqa refuses traces of test questions, naming the file.
  task::SaveTraces(dir + "/all.json", traces, d().checksum);
  VqaTrainConfig c;
  c.epochs = 1;
  c.threads = TorchThreads();
  ExpectInputError([&] { TrainVqa(d(), cnn, c, dir + "/vqa.ckpt", false, false, "", nullptr, {dir + "/all.json"}); },
                   {"all.json", "test questions"});
  EXPECT_FALSE(fs::exists(dir + "/vqa.ckpt"));
  // Train and val traces only: both splits gain examples.
  std::vector<task::Trace> ok;
  for (size_t i = 0; i < traces.size(); ++i)
    if (d().SplitOf(d().questions[i].question) != eqa::Split::kTest) ok.push_back(traces[i]);
  task::SaveTraces(dir + "/ok.json", ok, d().checksum);
  const VqaReport r = TrainVqa(d(), cnn, c, dir + "/vqa.ckpt", false, false, "", nullptr, {dir + "/ok.json"});
  EXPECT_EQ(r.overall.count, 2 * per_split[eqa::Split::kVal]) << "val: expert and agent views";
  // At most half an agent-view example per expert one.
  const VqaReport half = TrainVqa(d(), cnn, c, dir + "/vqa_half.ckpt", false, false, "", nullptr,
                                  {dir + "/ok.json"}, 0.5);
  EXPECT_EQ(half.overall.count, per_split[eqa::Split::kVal] + per_split[eqa::Split::kVal] / 2);
  const VqaExamples sub = SubsetExamples(ex, {2, 0});
  ASSERT_EQ(sub.size(), 2);
  EXPECT_TRUE(sub.features[0].equal(ex.features[2]));
  EXPECT_EQ(sub.answers[1].item<int64_t>(), ex.answers[0].item<int64_t>());
}

// held_out_train_houses: the last train houses pick the epoch instead of
// val, stay out of training, and agent traces of val questions (the best
// row's selection) are refused.
TEST_F(TrainTest, HeldOutTrainHousesPickTheEpochAndKeepValUnseen) {
  const std::string dir = FreshDir("vqa_held_out");
  nn::MultitaskCnn cnn = SmallEvalCnn();
  std::vector<std::string> train_houses;
  for (const sim::House& h : d().houses)
    if (d().split_of.at(h.name) == eqa::Split::kTrain) train_houses.push_back(h.name);
  ASSERT_GE(train_houses.size(), 2u);
  const std::set<std::string> held = HeldOutTrainHouses(d(), 1);
  EXPECT_EQ(held, std::set<std::string>{train_houses.back()});
  EXPECT_TRUE(HeldOutTrainHouses(d(), 0).empty());
  ExpectInputError([&] { HeldOutTrainHouses(d(), static_cast<int>(train_houses.size())); },
                   {"held_out_train_houses", "no train house"});
  int n_held = 0;
  std::vector<task::Trace> train_traces, val_traces;
  for (const eqa::QuestionRecord& r : d().questions) {
    n_held += held.count(r.question.house) > 0;
    task::Trace t;
    t.question_id = r.question.id;
    t.house = r.question.house;
    t.poses = {r.path.poses[0]};
    t.answer_poses = {r.path.poses[0]};
    const eqa::Split split = d().SplitOf(r.question);
    if (split == eqa::Split::kTrain) train_traces.push_back(t);
    if (split == eqa::Split::kVal) val_traces.push_back(t);
  }
  ASSERT_GT(n_held, 0);
  ASSERT_FALSE(val_traces.empty());
  VqaTrainConfig c;
  c.epochs = 1;
  c.threads = TorchThreads();
  c.held_out_train_houses = 1;
  EXPECT_EQ(TrainVqa(d(), cnn, c, dir + "/vqa.ckpt", false, false).overall.count, n_held)
      << "the epoch is picked on the held-out house's questions";
  task::SaveTraces(dir + "/val.json", val_traces, d().checksum);
  ExpectInputError([&] { TrainVqa(d(), cnn, c, dir + "/vqa_val.ckpt", false, false, "", nullptr, {dir + "/val.json"}); },
                   {"val.json", "val questions", "held_out_train_houses"});
  task::SaveTraces(dir + "/train.json", train_traces, d().checksum);
  EXPECT_EQ(TrainVqa(d(), cnn, c, dir + "/vqa_av.ckpt", false, false, "", nullptr, {dir + "/train.json"})
                .overall.count,
            2 * n_held)
      << "the held-out house's agent views join its expert views in validation";
}

// TrainVqa resumes from <ckpt>.last at its epoch and carries the history
// on. Unlike the CNN (no dropout), the resumed parameters are not those of
// an uninterrupted run: dropout draws from LibTorch's global generator,
// which the checkpoint does not hold (printed, not asserted).
TEST_F(TrainTest, TrainVqaResumesAtTheLastEpoch) {
  const std::string dir = FreshDir("vqa_resume");
  const std::string full = dir + "/full.ckpt", parts = dir + "/parts.ckpt";
  nn::MultitaskCnn cnn = SmallEvalCnn();
  VqaTrainConfig c;
  c.epochs = 4;
  c.batch = 4;
  c.threads = TorchThreads();
  c.checkpoint_every = 2;
  TrainVqa(d(), cnn, c, full, false, false);
  c.epochs = 2;
  TrainVqa(d(), cnn, c, parts, false, false);
  EXPECT_EQ(nn::ReadCheckpointHeader(parts + ".last").state.value("epoch", -1), 2);
  c.epochs = 4;
  ::testing::internal::CaptureStderr();
  TrainVqa(d(), cnn, c, parts, /*resume=*/true, /*progress=*/true);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("resuming " + parts + ".last at epoch 2"), std::string::npos) << log;
  const nn::Checkpoint hp = nn::ReadCheckpointHeader(parts + ".last");
  const nn::Checkpoint hf = nn::ReadCheckpointHeader(full + ".last");
  EXPECT_EQ(hp.state.value("epoch", -1), 4);
  ASSERT_EQ(hp.state.at("history").size(), 4u);
  ASSERT_EQ(hf.state.at("history").size(), 4u);
  for (int e = 0; e < 4; ++e) EXPECT_EQ(hp.state.at("history")[e].value("epoch", -1), e + 1);
  // The first two epochs are the same run.
  for (int e = 0; e < 2; ++e)
    EXPECT_EQ(hp.state.at("history")[e], hf.state.at("history")[e]) << "epoch " << e + 1;
  VqaBundle a = LoadVqa(parts + ".last"), b = LoadVqa(full + ".last");
  std::printf("[ vqa resumed vs uninterrupted: max parameter difference %g ]\n",
              MaxTensorDiff(*a.model, *b.model));
}

}  // namespace
}  // namespace nmc::train
