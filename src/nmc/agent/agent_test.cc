// The agent layer: the feature pipeline (render + encode with a pose
// cache), loading policies by kind, the decompositions of expert paths.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "nmc/agent/features.h"
#include "nmc/agent/decompose.h"
#include "nmc/agent/episodes.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/models.h"
#include "nmc/agent/registry.h"
#include "nmc/agent/test_fixtures.h"
#include "nmc/env/worlds.h"
#include "nmc/core/test_files.h"
#include "nmc/core/thread_pool.h"
#include "nmc/env/env.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/test_util.h"
#include "nmc/sim/test_houses.h"
#include "nmc/sim/types.h"

namespace nmc::agent {
namespace {

using namespace nn::testing;
using namespace sim::testing;

// Hand-made worlds: a room with a red fridge and a sofa, and the two-room
// house with a table.
std::unique_ptr<env::HouseWorld> FridgeRoom() {
  sim::House h = sim::testing::OneRoom();
  h.objects.push_back(MakeObject("refrigerator", 0, 2.0, 0.45, 0, 0.8, 1.8, 0.7, sim::ParseColor("red")));
  h.objects.push_back(MakeObject("sofa", 0, 0.9, 2.4, 2, 1.4, 0.85, 0.8, sim::ParseColor("blue")));
  return std::make_unique<env::HouseWorld>(h, sim::AgentConfig{});
}
std::unique_ptr<env::HouseWorld> TwoRoomWorld() {
  sim::House h = sim::testing::TwoRooms();
  h.objects.push_back(MakeObject("table", 1, 6.0, 1.5, 0, 1.2, 0.75, 0.8, sim::ParseColor("brown")));
  return std::make_unique<env::HouseWorld>(h, sim::AgentConfig{});
}

class FeatureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::set_num_threads(TorchThreads());
    torch::manual_seed(3);
    room_ = FridgeRoom();
    two_ = TwoRoomWorld();
  }
  std::vector<PoseQuery> Queries() const {
    return {{room_.get(), {2.0, 2.5, 30}}, {room_.get(), {1.0, 1.5, 0}},
            {two_.get(), {6.0, 2.6, 30}},  {room_.get(), {3.0, 2.0, 25}},
            {two_.get(), {2.0, 1.5, 0}},   {two_.get(), {5.0, 1.0, 10}}};
  }
  std::unique_ptr<env::HouseWorld> room_, two_;
};

TEST_F(FeatureTest, RenderBatchShapeAndRange) {
  const std::vector<PoseQuery> q = Queries();
  ThreadPool pool(2);
  for (int size : {64, 32}) {
    const torch::Tensor t = RenderBatch(q, size, &pool);
    ASSERT_EQ(t.sizes(), (std::vector<int64_t>{6, 3, size, size}));
    EXPECT_EQ(t.scalar_type(), torch::kFloat);
    EXPECT_GE(t.min().item<float>(), 0.f);
    EXPECT_LE(t.max().item<float>(), 1.f);
    // Not blank, and different views differ.
    EXPECT_GT(t.std().item<float>(), 0.01f);
    EXPECT_FALSE(torch::equal(t[0], t[1]));
  }
  // Pixel for pixel the renderer's bytes / 255 in planar RGB.
  const torch::Tensor t = RenderBatch(q, 64, &pool);
  render::Camera cam = room_->CameraAt(q[0].pose);
  cam.width = cam.height = 64;
  render::Frame f;
  render::Render(room_->scene(), cam, render::kRgb, &f);
  const torch::Tensor bytes =
      torch::from_blob(f.rgb.data(), {64, 64, 3}, torch::kUInt8).permute({2, 0, 1}).to(torch::kFloat);
  EXPECT_LT((t[0] - bytes / 255).abs().max().item<float>(), 1e-6f);
  // The thread count does not change anything.
  ThreadPool one(1);
  EXPECT_TRUE(torch::equal(RenderBatch(q, 64, &one), t));
}

TEST_F(FeatureTest, CachedFeaturesEqualUncachedOnes) {
  nn::MultitaskCnn cnn = SmallEvalCnn();
  const std::vector<PoseQuery> q = Queries();
  FeatureExtractor fx(cnn, 2);
  EXPECT_EQ(fx.feature_dim(), 8 * 4 * 4);
  const torch::Tensor first = fx.Features(q);
  ASSERT_EQ(first.sizes(), (std::vector<int64_t>{6, 128}));
  EXPECT_EQ(fx.stats().queries, 6);
  EXPECT_EQ(fx.stats().hits, 0);
  // The CNN on the rendered batch directly.
  {
    ThreadPool pool(2);
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(torch::equal(first, cnn->Encode(RenderBatch(q, 64, &pool))));
  }
  // Again: every query is a hit, nothing is rendered or encoded.
  const FeatureStats before = fx.stats();
  const torch::Tensor second = fx.Features(q);
  EXPECT_TRUE(torch::equal(first, second));
  EXPECT_EQ(fx.stats().queries, 12);
  EXPECT_EQ(fx.stats().hits, 6);
  EXPECT_DOUBLE_EQ(fx.stats().HitRate(), 0.5);
  EXPECT_EQ(fx.stats().render_s, before.render_s);
  EXPECT_EQ(fx.stats().cnn_s, before.cnn_s);
  // After ClearCache the features are computed again, and equal.
  fx.ClearCache();
  const torch::Tensor third = fx.Features(q);
  EXPECT_EQ(fx.stats().hits, 6);
  EXPECT_TRUE(torch::equal(first, third));
  // A second extractor (own cache) agrees.
  FeatureExtractor other(cnn, 1);
  EXPECT_TRUE(torch::equal(first, other.Features(q)));
  fx.ResetStats();
  EXPECT_EQ(fx.stats().queries, 0);
}

// Poses that differ only in heading, or in a coordinate's last bit, or in
// the world, are different keys.
TEST_F(FeatureTest, CacheKeysTellPosesApart) {
  FeatureExtractor fx(SmallEvalCnn(), 2);
  const sim::Pose p{2.0, 2.5, 30};
  sim::Pose nudged = p;
  nudged.x = std::nextafter(p.x, 10.0);
  const std::vector<PoseQuery> q = {{room_.get(), p},
                                    {room_.get(), {p.x, p.z, 31}},
                                    {room_.get(), nudged},
                                    {two_.get(), p}};
  const torch::Tensor f = fx.Features(q);
  EXPECT_EQ(fx.stats().hits, 0);
  fx.Features(q);
  EXPECT_EQ(fx.stats().hits, 4);
  EXPECT_FALSE(torch::equal(f[0], f[1]));  // another heading
  EXPECT_FALSE(torch::equal(f[0], f[3]));  // another house
}

// A batch mixing cached and new poses keeps the query order.
TEST_F(FeatureTest, MixedBatchKeepsTheOrder) {
  nn::MultitaskCnn cnn = SmallEvalCnn();
  const std::vector<PoseQuery> all = Queries();
  FeatureExtractor fx(cnn, 2);
  fx.Features({all[1], all[4]});  // cache two of them
  EXPECT_EQ(fx.stats().hits, 0);
  // Reversed order, duplicates included.
  const std::vector<PoseQuery> mixed = {all[5], all[4], all[3], all[1], all[0], all[4], all[2]};
  const torch::Tensor got = fx.Features(mixed);
  EXPECT_EQ(fx.stats().hits, 3);  // all[4] twice and all[1]
  // Each row equals that pose's features on its own (a fresh extractor
  // per pose: batch size 1, no cache).
  for (size_t i = 0; i < mixed.size(); ++i) {
    FeatureExtractor single(cnn, 1);
    const torch::Tensor want = single.Features({mixed[i]});
    EXPECT_LT((got[i] - want[0]).abs().max().item<float>(), 1e-5f) << "row " << i;
  }
  // And the whole batch equals an uncached extractor's answer.
  FeatureExtractor cold(cnn, 2);
  EXPECT_LT((got - cold.Features(mixed)).abs().max().item<float>(), 1e-5f);
  EXPECT_TRUE(torch::equal(got[1], got[5]));
}

// Regression: cache_limit once did not bound the cache (a batch of misses
// was stored whole after clearing, so 0 still cached everything). Now 0
// disables caching and a limit holds at most `limit` features.
TEST_F(FeatureTest, CacheLimitBoundsTheCache) {
  const std::vector<PoseQuery> q = Queries();
  {
    FeatureExtractor off(SmallEvalCnn(), 1, /*cache_limit=*/0);
    const torch::Tensor a = off.Features(q);
    const torch::Tensor b = off.Features(q);
    EXPECT_TRUE(torch::equal(a, b));  // the values are right either way
    EXPECT_EQ(off.stats().hits, 0) << "cache_limit 0 still caches every miss";
  }
  {
    FeatureExtractor small(SmallEvalCnn(), 1, /*cache_limit=*/2);
    small.Features(q);
    small.Features(q);
    EXPECT_LE(small.stats().hits, 2) << "more than cache_limit features were cached";
  }
}

// Master BC's mid-step decision points on a hand-made plan: exit-room over
// poses 0..3, find-object over 4..9, answer at 10.
TEST(DecomposeTest, MasterMidStepSequencesReplayTheStepsBeforeAndLabelTheStep) {
  eqa::QuestionRecord r;
  for (int i = 0; i <= 10; ++i) r.path.poses.push_back({0.5 * i, 1.0, 0});
  r.path.actions.assign(10, sim::kForward);
  r.path.actions.push_back(sim::kStop);
  const int sofa = expert::FindObjectId(sim::ObjectTypeId("sofa"));
  r.plan.steps = {{expert::kExitRoomId, 0, 4}, {sofa, 4, 10}, {expert::kAnswerId, 10, 10}};
  Rng rng(3);
  const std::vector<DecisionSequence> seqs = MasterMidStepSequences(r, 7, 2, &rng);
  // Two points inside each of the two steps; answer has none.
  ASSERT_EQ(seqs.size(), 4u);
  for (int k = 0; k < 2; ++k) {
    const DecisionSequence& s = seqs[k];  // inside exit-room: no history
    EXPECT_EQ(s.record, 7);
    EXPECT_EQ(s.first_trained, 0);
    ASSERT_EQ(s.poses.size(), 1u);
    EXPECT_GT(s.poses[0], 0);
    EXPECT_LT(s.poses[0], 4);
    EXPECT_EQ(s.prev, std::vector<int>{nn::kStartSubgoal});
    EXPECT_EQ(s.targets, std::vector<int>{expert::kExitRoomId});
  }
  EXPECT_LT(seqs[0].poses[0], seqs[1].poses[0]) << "distinct points, in path order";
  for (int k = 2; k < 4; ++k) {
    const DecisionSequence& s = seqs[k];  // inside find-object: exit-room replayed
    EXPECT_EQ(s.first_trained, 1);
    ASSERT_EQ(s.poses.size(), 2u);
    EXPECT_EQ(s.poses[0], 0);
    EXPECT_GT(s.poses[1], 4);
    EXPECT_LT(s.poses[1], 10);
    EXPECT_EQ(s.prev, (std::vector<int>{nn::kStartSubgoal, expert::kExitRoomId}));
    EXPECT_EQ(s.targets, (std::vector<int>{expert::kExitRoomId, sofa}));
  }
  // More points than inside poses: each inside pose once.
  Rng rng2(3);
  EXPECT_EQ(MasterMidStepSequences(r, 0, 100, &rng2).size(), 3u + 5u);
  EXPECT_TRUE(MasterMidStepSequences(r, 0, 0, &rng2).empty());
}

// The other decompositions on a hand-made plan: exit-room over actions
// F F L, find-room[kitchen] over F F F F R, answer at the end.
TEST(DecomposeTest, MasterSubPolicyAndPacmanSequencesOfAHandMadePlan) {
  using sim::kForward;
  using sim::kTurnLeft;
  using sim::kTurnRight;
  eqa::QuestionRecord r;
  r.path.actions = {kForward, kForward, kTurnLeft, kForward, kForward, kForward, kForward, kTurnRight,
                    sim::kStop};
  for (size_t i = 0; i < r.path.actions.size(); ++i) r.path.poses.push_back({0.5 * i, 1.0, 0});
  const int kitchen = expert::FindRoomId(sim::RoomType::kKitchen);
  r.plan.steps = {{expert::kExitRoomId, 0, 3}, {kitchen, 3, 8}, {expert::kAnswerId, 8, 8}};

  const DecisionSequence m = MasterSequence(r, 4);
  EXPECT_EQ(m.record, 4);
  EXPECT_EQ(m.poses, (std::vector<int>{0, 3, 8}));
  EXPECT_EQ(m.prev, (std::vector<int>{nn::kStartSubgoal, expert::kExitRoomId, kitchen}));
  EXPECT_EQ(m.targets, (std::vector<int>{expert::kExitRoomId, kitchen, expert::kAnswerId}));

  // One sequence a step other than answer, every pose of the step and the
  // stop at its end.
  const std::vector<DecisionSequence> sub = SubPolicySequences(r, 4);
  ASSERT_EQ(sub.size(), 2u);
  EXPECT_EQ(sub[0].task, expert::Task::kExitRoom);
  EXPECT_EQ(sub[0].argument, 0);
  EXPECT_EQ(sub[0].poses, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(sub[0].prev, (std::vector<int>{nn::kStartAction, kForward, kForward, kTurnLeft}));
  EXPECT_EQ(sub[0].targets, (std::vector<int>{kForward, kForward, kTurnLeft, sim::kStop}));
  EXPECT_EQ(sub[1].task, expert::Task::kFindRoom);
  EXPECT_EQ(sub[1].argument, static_cast<int>(sim::RoomType::kKitchen));
  EXPECT_EQ(sub[1].poses, (std::vector<int>{3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(sub[1].prev.front(), nn::kStartAction) << "each step starts afresh";
  EXPECT_EQ(sub[1].targets, (std::vector<int>{kForward, kForward, kForward, kForward, kTurnRight, sim::kStop}));

  // PACMAN, at most 3 repeats: F F | L | F F F | F | R | stop.
  const DecisionSequence p = PacmanSequence(r, 4, 3);
  EXPECT_EQ(p.poses, (std::vector<int>{0, 2, 3, 6, 7, 8}));
  EXPECT_EQ(p.targets, (std::vector<int>{kForward, kTurnLeft, kForward, kForward, kTurnRight, sim::kStop}));
  EXPECT_EQ(p.prev, (std::vector<int>{nn::kStartAction, kForward, kTurnLeft, kForward, kForward, kTurnRight}));
  // The controller: continue inside a run, stop where it ends, nothing
  // after the third repeat (control goes back to the planner).
  EXPECT_EQ(p.pacman.ctrl_pose, (std::vector<int>{1, 2, 3, 4, 5, 7, 8}));
  EXPECT_EQ(p.pacman.ctrl_parent, (std::vector<int>{0, 0, 1, 2, 2, 3, 4}));
  EXPECT_EQ(p.pacman.ctrl_target,
            (std::vector<int>{nn::kControllerContinue, nn::kControllerStop, nn::kControllerStop,
                              nn::kControllerContinue, nn::kControllerContinue, nn::kControllerStop,
                              nn::kControllerStop}));
  EXPECT_EQ(SplitPacman(r.path.actions, 1).ctrl_pose.size(), 0u) << "one repeat: no controller";
  EXPECT_ANY_THROW(SubPolicyOf(expert::kAnswerId));
}

// The registry's smallest agent (docs/architecture.md): forward until
// blocked or 20 actions, then stop; run through the executor like any other.
TEST(AgentRegistryTest, ForwardAgentRunsThroughTheExecutor) {
  torch::set_num_threads(TorchThreads());
  const eqa::Dataset d = testing::CorridorDataset(1);
  nn::MultitaskCnn cnn = SmallEvalCnn();
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  FeatureExtractor fx(cnn, 1);
  const std::vector<EpisodeSpec> specs = EqaEpisodes(d, eqa::Split::kTrain, worlds);
  ASSERT_FALSE(specs.empty());
  const LoadedAgent forward = LoadAgent("forward", AgentCheckpoints());
  const std::vector<task::Trace> traces =
      RunEpisodes(forward, specs, nullptr, &fx, ExecutorConfig());
  ASSERT_EQ(traces.size(), specs.size());
  for (const task::Trace& t : traces) {
    EXPECT_EQ(t.agent, "forward");
    EXPECT_TRUE(t.stopped);
    EXPECT_GE(t.actions.size(), 1u);
    EXPECT_LE(t.actions.size(), 20u);
    for (int a : t.actions) EXPECT_EQ(a, sim::kForward);
    // It stops at its first collision, or after 20 moves.
    EXPECT_TRUE(t.actions.size() == 20u || (!t.collisions.empty() &&
                                            t.collisions.back() + 1 == static_cast<int>(t.actions.size())));
  }
  EXPECT_NE(AgentNames().find("forward"), std::string::npos);
}

TEST(AgentRegistryTest, UnknownAgentsAndMissingCheckpointsNameTheFlag) {
  ExpectInputError([] { FindAgent("wizard", "--model"); }, {"--model", "wizard", "nmc, pacman"});
  ExpectInputError([] { LoadAgent("pacman", AgentCheckpoints()); }, {"--pacman", "checkpoint"});
  LoadOptions sub_only;
  sub_only.without_master = true;
  ExpectInputError([&] { LoadAgent("nmc", AgentCheckpoints(), sub_only); }, {"--subpolicies"});
}

// Each question reader keeps its own checkpoint's vocabulary, not the
// sub-policies' (loaded after the master). It reads any dataset whose
// questions use only words it knows, and a question with another word is
// refused, naming the word, the question and the dataset.
TEST(AgentRegistryTest, PoliciesKeepTheirOwnVocabularyAndRefuseOnlyUnknownWords) {
  const std::string dir = nmc::testing::FreshDir("agent", "vocab");
  const eqa::Vocabulary a = eqa::Vocabulary::Build({"what color is the sofa?"});
  const eqa::Vocabulary b = eqa::Vocabulary::Build({"where is the fruit bowl located?"});
  nn::PolicyConfig pc = testing::SmallPolicy(8);
  pc.master_question.vocab_size = a.size();
  pc.pacman_question.vocab_size = a.size();
  nn::Checkpoint meta;
  meta.kind = "master";
  meta.config = {{"policy", nn::PolicyConfigToJson(pc)}, {"vocab", a.ToJson()}};
  nn::SaveCheckpoint(dir + "/master.ckpt", *nn::MasterPolicy(pc), meta);
  meta.kind = "subpolicies";
  meta.config["vocab"] = b.ToJson();  // another dataset's sub-policies
  nn::SaveCheckpoint(dir + "/sub.ckpt", *nn::SubPolicies(pc), meta);
  AgentCheckpoints ckpts;
  ckpts.master = dir + "/master.ckpt";
  ckpts.subpolicies = dir + "/sub.ckpt";
  const LoadedAgent nmc = LoadAgent("nmc", ckpts);
  EXPECT_EQ(nmc.policies.vocab.ToJson(), a.ToJson());
  // A dataset with other token ids (its own vocabulary has more words) but
  // only known words in its questions.
  eqa::Question known;
  known.id = 7;
  known.text = "What color is the sofa?";
  known.answer = "red";
  eqa::Question unknown = known;
  unknown.id = 8;
  unknown.text = "where is the fruit bowl located?";
  LoadOptions same;
  same.words = {{&known}, "data A"};
  EXPECT_NO_THROW(LoadAgent("nmc", ckpts, same));
  LoadOptions other;
  other.words = {{&known, &unknown}, "data B"};
  ExpectInputError([&] { LoadAgent("nmc", ckpts, other); },
                   {"master.ckpt", "data B", "vocab", "'where'", "question 8"});
  // Answers are matched by name: an answer outside the set is refused.
  const eqa::AnswerSet answers = eqa::AnswerSet::Build({"blue", "red"});
  EXPECT_NO_THROW(CheckWords("vqa.ckpt", a, &answers, same.words));
  known.answer = "green";
  ExpectInputError([&] { CheckWords("vqa.ckpt", a, &answers, same.words); },
                   {"vqa.ckpt", "answers", "'green'", "question 7", "data A"});
}

}  // namespace
}  // namespace nmc::agent
