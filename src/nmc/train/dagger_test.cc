// DAgger for the sub-policies (train/dagger.h): the expert's labels from
// states off its own path, the beta schedule, the aggregate keeping every
// earlier round's data, and a tiny run on the in-memory corridor that lifts
// a cloned find-object policy's success from random poses and headings in
// the corridor (states its expert paths, all walking east, never show).
#include "nmc/train/dagger.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>

#include "nmc/agent/episodes.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/models.h"
#include "nmc/agent/test_fixtures.h"
#include "nmc/core/test_files.h"
#include "nmc/env/worlds.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/test_util.h"
#include "nmc/sim/agent.h"

namespace nmc::train {
namespace {

using agent::testing::CalibratedCnn;
using agent::testing::CorridorDataset;

std::string Scratch(const std::string& name) { return nmc::testing::FreshDir("nmc_dagger_test", name); }

// The corridor's find-object[refrigerator] target, as its sub-policy
// episodes use it.
std::shared_ptr<const task::SubgoalTarget> FridgeTarget(const eqa::Dataset& d, const env::Worlds& w,
                                                        task::TargetCache* cache) {
  const auto specs = agent::SubgoalEpisodes(d, eqa::Split::kTrain, w, cache);
  EXPECT_FALSE(specs.empty());
  return specs.front().target;
}

TEST(DaggerTest, LabelsAfterOvershootingTurnBackAndStopOnlyWhereItSucceeds) {
  const eqa::Dataset d = CorridorDataset(1);
  const env::Worlds worlds(d.houses, d.config.agent, 64);
  task::TargetCache cache;
  const auto target = FridgeTarget(d, worlds, &cache);
  const eqa::QuestionRecord& r = d.questions[0];
  // From the expert's last pose (stopped at the fridge), turn round and
  // walk back west, away from it: the agent has left the expert's path.
  task::SubgoalEpisode ep(target, task::RewardConfig());
  ep.Reset(r.path.poses.back());
  ASSERT_TRUE(target->Success(ep.pose()));
  task::Trace tr;
  tr.subgoal = expert::FindObjectId(d.houses[0].objects[0].type);
  tr.poses.push_back(ep.pose());
  // Left turns until it faces west (-x), down the corridor (which way a
  // left turn goes is the simulator's: probe it).
  const int nh = d.config.agent.num_headings;
  const int west = sim::NearestHeading(-1, 0, nh), h0 = ep.pose().heading;
  task::SubgoalEpisode probe(target, task::RewardConfig());
  probe.Reset(ep.pose());
  probe.Step(sim::kTurnLeft);
  const bool left_adds = (probe.pose().heading - h0 + nh) % nh == 1;
  std::vector<int> acts(left_adds ? (west - h0 + nh) % nh : (h0 - west + nh) % nh, sim::kTurnLeft);
  for (int i = 0; i < 8; ++i) acts.push_back(sim::kForward);
  for (int a : acts) {
    ep.Step(a);
    tr.actions.push_back(a);
    tr.poses.push_back(ep.pose());
  }
  ASSERT_FALSE(target->Success(tr.poses.back()))
      << "the walk must leave the success zone: from " << tr.poses.front().x << "," << tr.poses.front().z
      << " h " << tr.poses.front().heading << " to " << tr.poses.back().x << "," << tr.poses.back().z
      << " h " << tr.poses.back().heading << ", distance " << target->DistanceAt(tr.poses.back().x, tr.poses.back().z);
  DaggerConfig lookahead;
  lookahead.teacher = "lookahead";
  const LabelledPath p = LabelSubgoalTrace(DaggerConfig(), *target, tr, 0);
  const LabelledPath l = LabelSubgoalTrace(lookahead, *target, tr, 0);
  ASSERT_EQ(p.poses.size(), acts.size() + 1);
  EXPECT_EQ(p.task, expert::Task::kFindObject);
  EXPECT_EQ(p.prev[0], nn::kStartAction);
  for (size_t i = 1; i < p.prev.size(); ++i) EXPECT_EQ(p.prev[i], acts[i - 1]) << i;
  EXPECT_EQ(p.labels[0], sim::kStop) << "at the fridge the expert stops";
  // Facing west, away from the fridge: the expert turns back (never
  // forward, never stop).
  const int last = p.labels.back();
  EXPECT_TRUE(last == sim::kTurnLeft || last == sim::kTurnRight) << last;
  // Every label agrees with the ideal action at its pose and a stop label
  // only appears where stopping succeeds.
  for (size_t i = 0; i < p.poses.size(); ++i) {
    EXPECT_EQ(p.labels[i], task::IdealAction(*target, p.poses[i]));
    EXPECT_EQ(l.labels[i], task::LookaheadAction(*target, p.poses[i]));
    if (l.labels[i] == sim::kStop) {
      EXPECT_TRUE(target->Success(p.poses[i])) << i;
    }
  }
  // The lookahead teacher turns back too, and stops at the fridge.
  EXPECT_EQ(l.labels[0], sim::kStop);
  EXPECT_TRUE(l.labels.back() == sim::kTurnLeft || l.labels.back() == sim::kTurnRight) << l.labels.back();
  // JSON round trip (a resumed run reads them back).
  const LabelledPath q = LabelledPath::FromJson(JsonReader(p.ToJson(), "path"));
  EXPECT_EQ(q.poses, p.poses);
  EXPECT_EQ(q.labels, p.labels);
  EXPECT_EQ(q.prev, p.prev);
  Json bad = p.ToJson();
  bad["labels"].erase(0);
  EXPECT_THROW(LabelledPath::FromJson(JsonReader(bad, "path")), InputError);
}

TEST(DaggerTest, BetaDecaysFromOneAndTheAggregateKeepsEveryEarlierRound) {
  DaggerConfig c;
  c.beta = 0.6;
  c.beta_decay = 0.5;
  EXPECT_EQ(DaggerBeta(c, 0), 1.0);
  EXPECT_DOUBLE_EQ(DaggerBeta(c, 1), 0.6);
  EXPECT_DOUBLE_EQ(DaggerBeta(c, 3), 0.15);

  const eqa::Dataset d = CorridorDataset(2);
  PathFeatures pf;
  for (const eqa::QuestionRecord& r : d.questions) {
    pf.records.push_back(&r);
    pf.offset.push_back(pf.records.size() == 1 ? 0 : static_cast<int64_t>(d.questions[0].path.poses.size()));
  }
  const int64_t base_rows = static_cast<int64_t>(d.questions[0].path.poses.size() + d.questions[1].path.poses.size());
  pf.features = torch::arange(base_rows, torch::kFloat).unsqueeze(1);
  agent::EncodeQuestions(d.vocab, {d.questions[0].question.text, d.questions[1].question.text},
                         &pf.tokens, &pf.lengths);
  std::vector<agent::DecisionSequence> seqs = BcSequences(BcModel::kSubPolicies, pf, nn::PolicyConfig());
  const size_t bc_seqs = seqs.size();
  auto path = [&](int question, int n, int label) {
    LabelledPath p;
    p.question = question;
    p.task = expert::Task::kFindObject;
    for (int i = 0; i < n; ++i) {
      p.poses.push_back(d.questions[question].path.poses[0]);
      p.prev.push_back(i == 0 ? nn::kStartAction : sim::kForward);
      p.labels.push_back(label);
    }
    return p;
  };
  // Round 1: two paths (3 and 2 states), round 2: one (4 states).
  AppendLabelledPaths({path(1, 3, sim::kForward), path(0, 2, sim::kStop)},
                      torch::full({5, 1}, -1.0f), d, &pf, &seqs);
  AppendLabelledPaths({path(0, 4, sim::kTurnLeft)}, torch::full({4, 1}, -2.0f), d, &pf, &seqs);
  ASSERT_EQ(seqs.size(), bc_seqs + 3);
  ASSERT_EQ(pf.records.size(), 5u);
  EXPECT_EQ(pf.features.size(0), base_rows + 9);
  EXPECT_EQ(pf.offset[2], base_rows);
  EXPECT_EQ(pf.offset[3], base_rows + 3);
  EXPECT_EQ(pf.offset[4], base_rows + 5);
  EXPECT_EQ(pf.records[2], &d.questions[1]);
  EXPECT_TRUE(pf.tokens[2].equal(pf.tokens[1])) << "a labelled path reads its question's tokens";
  // The expert paths' rows and round 1's are untouched by round 2.
  EXPECT_TRUE(pf.features.slice(0, 0, base_rows).squeeze(1).equal(torch::arange(base_rows, torch::kFloat)));
  EXPECT_EQ(pf.features[base_rows + 4].item<float>(), -1.0f);
  EXPECT_EQ(pf.features[base_rows + 5].item<float>(), -2.0f);
  const agent::DecisionSequence& s = seqs[bc_seqs + 1];
  EXPECT_EQ(s.record, 3);
  EXPECT_EQ(s.poses, (std::vector<int>{0, 1}));
  EXPECT_EQ(s.targets, (std::vector<int>{sim::kStop, sim::kStop}));
  EXPECT_EQ(seqs[bc_seqs + 2].targets.size(), 4u);
}

// Greedy find-object successes of a sub-policies checkpoint from `n`
// random poses (random headings) in the corridor: the suitable-room spawns.
int RandomPoseSuccesses(const eqa::Dataset& d, nn::MultitaskCnn cnn, const std::string& ckpt,
                        uint64_t seed, int* episodes) {
  agent::PolicyBundle b;
  agent::LoadPolicy(ckpt, agent::PolicyKind::kSubPolicies, &b);
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, 1);
  task::TargetCache targets;
  std::vector<agent::EpisodeSpec> specs;
  for (uint64_t s = 0; s < 4; ++s) {
    const auto more = agent::SubgoalEpisodes(d, eqa::Split::kTrain, worlds, &targets,
                                             task::SpawnMode::kSuitableRoom, expert::Task::kAnswer,
                                             DeriveSeed(seed, s));
    specs.insert(specs.end(), more.begin(), more.end());
  }
  const auto s = agent::ScoreSubgoals(
      d, specs, agent::RunEpisodes({"nmc", b}, specs, nullptr, &fx, agent::ExecutorConfig()));
  *episodes = s[2].episodes;
  return s[2].successes;
}

TEST(DaggerTest, TinyRunLiftsAClonedPolicyFromStatesBcNeverSaw) {
  torch::set_num_threads(nn::testing::TorchThreads());
  torch::manual_seed(3);
  const eqa::Dataset d = CorridorDataset(8);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  const std::string dir = Scratch("tiny");
  BcConfig bc;
  bc.policy = agent::testing::SmallPolicy(cnn->feature_dim());
  bc.epochs = 30;
  bc.lr = 3e-3;
  bc.threads = nn::testing::TorchThreads();
  bc.checkpoint_every = 1000;
  TrainBc(d, cnn, BcModel::kSubPolicies, bc, dir + "/bc.ckpt", false, false);

  DaggerConfig c;
  c.bc = bc;
  c.iterations = 3;
  c.epochs_per_iteration = 10;
  const DaggerReport r = TrainDagger(d, cnn, c, dir + "/bc.ckpt", dir + "/dagger.ckpt", false, false);
  ASSERT_EQ(r.rounds.size(), 4u);
  EXPECT_EQ(r.rounds[1].beta, 0.5);
  EXPECT_EQ(r.rounds[3].beta, 0.125);
  for (size_t i = 1; i < r.rounds.size(); ++i) {
    EXPECT_GT(r.rounds[i].env_steps, 0);
    EXPECT_GT(r.rounds[i].aggregate, r.rounds[i - 1].aggregate) << "the aggregate only grows";
  }
  EXPECT_EQ(r.kept, 3) << "without val houses the last round is kept";

  int n = 0, m = 0;
  const int before = RandomPoseSuccesses(d, cnn, dir + "/bc.ckpt", 77, &n);
  const int after = RandomPoseSuccesses(d, cnn, dir + "/dagger.ckpt", 77, &m);
  ASSERT_EQ(n, m);
  std::printf("find-object from random corridor poses: BC %d / %d, BC+DAgger %d / %d\n", before, n,
              after, n);
  EXPECT_GE(after, before + n / 4) << "DAgger should add at least a quarter of the episodes";

  // A run killed after round 1 and resumed gives the uninterrupted run's
  // rounds (single thread: the same rollouts, features and updates).
  if (nn::testing::TorchThreads() == 1) {
    DaggerConfig one = c;
    one.iterations = 1;
    TrainDagger(d, cnn, one, dir + "/bc.ckpt", dir + "/resumed.ckpt", false, false);
    const DaggerReport resumed = TrainDagger(d, cnn, c, dir + "/bc.ckpt", dir + "/resumed.ckpt", true, false);
    ASSERT_EQ(resumed.rounds.size(), r.rounds.size());
    for (size_t i = 0; i < r.rounds.size(); ++i) {
      EXPECT_EQ(resumed.rounds[i].env_steps, r.rounds[i].env_steps) << i;
      EXPECT_EQ(resumed.rounds[i].agreement, r.rounds[i].agreement) << i;
      EXPECT_EQ(resumed.rounds[i].train.loss, r.rounds[i].train.loss) << i;
    }
  }

  // A finished run re-run writes nothing and reports the same rounds.
  const DaggerReport again = TrainDagger(d, cnn, c, dir + "/bc.ckpt", dir + "/dagger.ckpt", true, false);
  EXPECT_FALSE(again.trained);
  EXPECT_EQ(again.rounds.size(), r.rounds.size());
  // A resume under another beta is refused, naming the setting.
  DaggerConfig other = c;
  other.beta = 0.9;
  other.iterations = 4;
  nn::testing::ExpectInputError([&] { TrainDagger(d, cnn, other, dir + "/bc.ckpt", dir + "/dagger.ckpt", true, false); },
                                {"beta"});
}

}  // namespace
}  // namespace nmc::train
