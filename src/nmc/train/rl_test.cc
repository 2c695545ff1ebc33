// Behavioural tests of reinforcement fine-tuning: on the in-memory
// corridor a find-object sub-policy trained by A2C from scratch learns to
// walk it and stop (far above random within 30-45k env steps, from spawns
// along the expert step), and a killed run resumed from its checkpoint
// equals an uninterrupted one in single-thread mode; on the smallest
// dataset the master fine-tuned on ideal sub-policies keeps its answers;
// PACMAN's REINFORCE returns on a known trace.
#include "nmc/train/rl.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "nmc/core/file_io.h"
#include "nmc/core/test_files.h"
#include "nmc/dist/test_ranks.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/test_datasets.h"
#include "nmc/agent/episodes.h"
#include "nmc/agent/models.h"
#include "nmc/env/worlds.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/test_fixtures.h"
#include "nmc/expert/lifting.h"
#include "nmc/task/eqa_task.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/test_util.h"
#include "nmc/train/bc.h"
#include "nmc/train/vqa_train.h"

namespace nmc::train {
namespace {

using namespace nn::testing;
using agent::LoadPolicy;
using agent::LoadVqa;
using agent::PolicyBundle;
using agent::VqaBundle;
using agent::FeatureExtractor;
using namespace agent::testing;

std::string Scratch(const std::string& name) { return nmc::testing::FreshDir("nmc_rl_test", name); }

// Successes (greedy) of the checkpoint's find-object policy and of the
// random agent on the train split's find-object steps, spawned at 0, 20,
// ..., 100% of the way along each expert step (the curriculum's range).
std::pair<int, int> Successes(const eqa::Dataset& d, nn::MultitaskCnn cnn, const std::string& ckpt,
                              int* episodes) {
  PolicyBundle b;
  LoadPolicy(ckpt, agent::PolicyKind::kSubPolicies, &b);
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  FeatureExtractor fx(cnn, 1);
  task::TargetCache targets;
  const auto once = agent::SubgoalEpisodes(d, eqa::Split::kTrain, worlds, &targets);
  std::vector<agent::EpisodeSpec> specs;
  for (int pct = 0; pct <= 100; pct += 20)
    for (agent::EpisodeSpec s : once) {
      const expert::PlanStep& st = s.record->plan.steps[s.plan_step];
      s.spawn_index = st.start + (st.end - st.start) * pct / 100;
      specs.push_back(s);
    }
  agent::ExecutorConfig ec;
  const auto rl = agent::ScoreSubgoals(
      d, specs, agent::RunEpisodes({"nmc", b}, specs, nullptr, &fx, ec));
  const auto rnd = agent::ScoreSubgoals(
      d, specs, agent::RunEpisodes({"random", b}, specs, nullptr, &fx, ec));
  *episodes = rl[2].episodes;
  return {rl[2].successes, rnd[2].successes};
}

// a and b equal, floating-point numbers to 1e-5 (absolute and relative):
// a resumed run's GRU states differ from an uninterrupted one's in the last
// bits where the two batch their work differently.
::testing::AssertionResult JsonNear(const Json& a, const Json& b, const std::string& at = "") {
  if (a.is_number_float() || b.is_number_float()) {
    if (!a.is_number() || !b.is_number()) return ::testing::AssertionFailure() << at << ": number vs not";
    const double x = a.get<double>(), y = b.get<double>();
    if (std::abs(x - y) <= 1e-5 * std::max(1.0, std::abs(y))) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << at << ": " << x << " vs " << y;
  }
  if (a.type() != b.type() || a.size() != b.size())
    return ::testing::AssertionFailure() << at << ": " << a.dump().substr(0, 200) << " vs "
                                         << b.dump().substr(0, 200);
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return ::testing::AssertionFailure() << at << "." << it.key() << ": missing";
      const auto r = JsonNear(it.value(), b.at(it.key()), at + "." + it.key());
      if (!r) return r;
    }
    return ::testing::AssertionSuccess();
  }
  if (a.is_array()) {
    for (size_t i = 0; i < a.size(); ++i) {
      const auto r = JsonNear(a[i], b[i], at + "[" + std::to_string(i) + "]");
      if (!r) return r;
    }
    return ::testing::AssertionSuccess();
  }
  if (a == b) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << at << ": " << a.dump() << " vs " << b.dump();
}

RlConfig CorridorConfig() {
  RlConfig c;
  c.task = expert::Task::kFindObject;  // find-object[refrigerator]
  c.episodes_per_update = 32;
  c.lr = 1e-3;  // from scratch
  c.threads = nn::testing::TorchThreads();
  c.eval_every = 0;
  c.checkpoint_every = 1000;
  return c;
}

class RlRolloutTest : public ::testing::TestWithParam<RlRollout> {};
std::string RolloutTestName(const ::testing::TestParamInfo<RlRollout>& info) {
  return info.param == RlRollout::kNStep ? "NStep" : info.param == RlRollout::kRefill ? "Refill" : "Episodes";
}

// Both rollouts: complete episodes, and n-step segments (32 decisions of
// 32 environments per update, episodes capped at 50 actions) over
// persistent environments. Short segments are fragile from scratch: on an
// AMD EPYC (Zen 5) machine 4 decisions a segment collapsed into turning in
// place for ever (0 successes, also at entropy 0.03-0.1, lr 3e-4, 60k
// steps or 8 decisions), because the success reward reaches early
// decisions only through a critic that is itself learning; 32 decisions
// learnt for run seeds 1-3 and 5 (seed 4: 12 successes). Complete
// episodes give 20-22 of 36 for run seeds 1-5. The margin below is far
// outside random's range (9 of 36: P(X >= 17) < 0.1%).
TEST_P(RlRolloutTest, A2cFromScratchLearnsToWalkTheCorridorAndStop) {
  torch::manual_seed(3);
  const eqa::Dataset d = CorridorDataset(6);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  RlConfig c = CorridorConfig();
  c.rollout = GetParam();
  c.rollout_decisions = 32;
  // About 6 s (episodes) and 9 s (n-step); 20,000 left complete episodes
  // one success short on some CPUs.
  c.env_steps = GetParam() == RlRollout::kNStep ? 45000 : 30000;
  const std::string out = Scratch(std::string("scratch_") + RlRolloutNames().Name(GetParam())) + "/sub.ckpt";
  const RlReport r = TrainRl(d, cnn, RlModel::kSubPolicies, c, RlInputs{}, out, false, false);
  EXPECT_GE(r.env_steps, c.env_steps);
  int episodes = 0;
  const auto [rl, rnd] = Successes(d, cnn, out, &episodes);
  EXPECT_EQ(episodes, 36);
  // Random succeeds only from the spawns next to the fridge.
  EXPECT_GE(rl, 17) << "A2C should have learnt to walk the corridor and stop (random: " << rnd << ")";
  EXPECT_GE(rl, rnd + 8);
  EXPECT_TRUE(std::filesystem::exists(out + ".history.json"));
}
INSTANTIATE_TEST_SUITE_P(Rollouts, RlRolloutTest,
                         ::testing::Values(RlRollout::kEpisodes, RlRollout::kNStep, RlRollout::kRefill),
                         RolloutTestName);

using RlResumeTest = RlRolloutTest;

// Complete episodes and n-step rollouts (whose environments in flight
// are saved with the checkpoint and go on after the resume).
TEST_P(RlResumeTest, ResumeEqualsAnUninterruptedRun) {
  torch::manual_seed(4);
  const eqa::Dataset d = CorridorDataset(3);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  RlConfig c = CorridorConfig();
  c.threads = 1;
  c.episodes_per_update = 8;
  c.checkpoint_every = 1;
  c.rollout = GetParam();
  c.rollout_decisions = 7;
  const std::string dir = Scratch(std::string("resume_") + RlRolloutNames().Name(GetParam()));
  c.env_steps = 1200;
  TrainRl(d, cnn, RlModel::kSubPolicies, c, RlInputs{}, dir + "/whole.ckpt", false, false);
  c.env_steps = 500;  // "killed" here ...
  TrainRl(d, cnn, RlModel::kSubPolicies, c, RlInputs{}, dir + "/part.ckpt", false, false);
  c.env_steps = 1200;  // ... and resumed
  TrainRl(d, cnn, RlModel::kSubPolicies, c, RlInputs{}, dir + "/part.ckpt", true, false);
  PolicyBundle a, b;
  LoadPolicy(dir + "/whole.ckpt", agent::PolicyKind::kSubPolicies, &a);
  LoadPolicy(dir + "/part.ckpt", agent::PolicyKind::kSubPolicies, &b);
  const auto ta = nn::testing::Tensors(*a.subpolicies), tb = nn::testing::Tensors(*b.subpolicies);
  ASSERT_EQ(ta.size(), tb.size());
  for (const auto& [name, t] : ta) EXPECT_TRUE(torch::allclose(t, tb.at(name), 1e-5, 1e-6)) << name;
  const Json ha = nn::ReadCheckpointHeader(dir + "/whole.ckpt").state["rl"];
  const Json hb = nn::ReadCheckpointHeader(dir + "/part.ckpt").state["rl"];
  EXPECT_EQ(ha["env_steps"], hb["env_steps"]);
  EXPECT_EQ(ha["updates"], hb["updates"]);
  EXPECT_EQ(ha["curriculum"]["alpha"], hb["curriculum"]["alpha"]);
  EXPECT_EQ(ha.contains("rollout"), GetParam() != RlRollout::kEpisodes);
  if (GetParam() == RlRollout::kRefill) {  // drained at every checkpoint: the serials go on
    EXPECT_EQ(ha["rollout"], hb["rollout"]);
    EXPECT_GT(ha["rollout"].value("next_serial", 0), 8);
  }
  if (GetParam() == RlRollout::kNStep) {
    EXPECT_TRUE(JsonNear(ha["rollout"], hb["rollout"], "rollout")) << "the environments in flight";
    // Updates of 8 environments x 7 decisions.
    for (const Json& u : ha["history"]) EXPECT_EQ(u["decisions"], 56) << u.dump();
  }
}
INSTANTIATE_TEST_SUITE_P(Rollouts, RlResumeTest,
                         ::testing::Values(RlRollout::kEpisodes, RlRollout::kNStep, RlRollout::kRefill),
                         RolloutTestName);

// Refill rollouts: an update learns from the first episodes_per_update
// episodes to end (and any that end on the same tick as the last of them), the others going on into the next update; the update
// before each checkpoint refills nothing and drains every slot.
TEST(RlRefillTest, UpdatesLearnFromWholeEpisodesAndDrainBeforeACheckpoint) {
  torch::manual_seed(5);
  const eqa::Dataset d = CorridorDataset(3);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  RlConfig c = CorridorConfig();
  c.threads = 1;
  c.episodes_per_update = 8;
  c.checkpoint_every = 4;
  c.rollout = RlRollout::kRefill;
  c.env_steps = 3000;
  const std::string out = Scratch("refill") + "/sub.ckpt";
  TrainRl(d, cnn, RlModel::kSubPolicies, c, RlInputs{}, out, false, false);
  const Json st = nn::ReadCheckpointHeader(out).state["rl"];
  int64_t ended = 0, drained = 0;
  const Json& hist = st["history"];
  ASSERT_GT(hist.size(), 8u);
  for (size_t u = 0; u < hist.size(); ++u) {
    const Json& h = hist[u];
    ended += h["episodes_ended"].get<int64_t>();
    if (h["drained"].get<bool>()) {
      ++drained;
      continue;
    }
    // The episodes that end on the tick of the 8th join it.
    EXPECT_GE(h["episodes_ended"].get<int64_t>(), 8) << "update " << u + 1;
    EXPECT_LT(h["episodes_ended"].get<int64_t>(), 16) << "update " << u + 1;
    EXPECT_NE((u + 1) % 4, 0u) << "update " << u + 1 << " comes before a checkpoint";
  }
  EXPECT_GE(drained, static_cast<int64_t>(hist.size() / 4));
  // Every episode started has ended and been learnt from: the last update drained.
  EXPECT_TRUE(hist.back()["drained"].get<bool>());
  EXPECT_EQ(st["rollout"]["next_serial"].get<int64_t>(), ended);
}

// A run records its settings and inputs: resuming it under other settings
// or inputs is refused naming what changed, and re-running a finished run
// writes nothing (not even a record with the re-run's flags).
TEST(RlRecordTest, ResumeWithOtherSettingsOrInputsIsRefusedAndAFinishedRunIsLeftAlone) {
  torch::manual_seed(5);
  const eqa::Dataset d = CorridorDataset(2);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  RlConfig c = CorridorConfig();
  c.threads = 1;
  c.episodes_per_update = 4;
  c.env_steps = 200;
  const std::string dir = Scratch("record");
  const std::string out = dir + "/run.ckpt";
  TrainRl(d, cnn, RlModel::kSubPolicies, c, RlInputs{}, out, false, false);
  const auto stamp = std::filesystem::last_write_time(out);
  const std::string history = ReadFile(out + ".history.json");
  const RlReport again = TrainRl(d, cnn, RlModel::kSubPolicies, c, RlInputs{}, out, true, false);
  EXPECT_FALSE(again.trained);
  EXPECT_EQ(std::filesystem::last_write_time(out), stamp);
  EXPECT_EQ(ReadFile(out + ".history.json"), history);
  RlConfig other = c;
  other.gamma = 0.5;
  other.env_steps = 400;
  ExpectInputError([&] { TrainRl(d, cnn, RlModel::kSubPolicies, other, RlInputs{}, out, true, false); },
                   {"run.ckpt.last", "rl_config.gamma"});
  // An input given now that was not given then (the run started from scratch).
  std::filesystem::copy_file(out, dir + "/bc.ckpt");
  RlInputs init;
  init.init = dir + "/bc.ckpt";
  c.env_steps = 400;
  ExpectInputError([&] { TrainRl(d, cnn, RlModel::kSubPolicies, c, init, dir + "/run.ckpt", true, false); },
                   {"inputs.files.init", "was not"});
  EXPECT_EQ(ReadFile(out + ".history.json"), history);  // nothing written by the refusals
}

// Accuracy and the share of episodes it ended by answering (fractions),
// and the mean d_delta of `master` on ideal sub-policies from every T-k
// spawn of the train split.
struct MasterScore {
  double accuracy = 0, answered = 0, d_delta = 0;
};
MasterScore MasterOnIdealSubpolicies(const eqa::Dataset& d, nn::MultitaskCnn cnn,
                                                   const std::string& master,
                                                   const std::string& vqa) {
  PolicyBundle b;
  LoadPolicy(master, agent::PolicyKind::kMaster, &b);
  VqaBundle v = LoadVqa(vqa);
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  FeatureExtractor fx(cnn, 1);
  const auto specs = agent::EqaEpisodes(d, eqa::Split::kTrain, worlds);
  agent::ExecutorConfig ec;
  ec.ideal_subpolicies = true;
  const auto traces = agent::RunEpisodes({"nmc", b}, specs, &v, &fx, ec);
  MasterScore s;
  for (const task::Trace& t : traces) {
    s.accuracy += t.truth_rank == 1;
    s.answered += t.stopped;
  }
  int n = 0;
  for (const auto& [k, m] : agent::ScoreEqa(d, specs, traces)) {
    s.d_delta += m.d_delta * m.count;
    n += m.count;
  }
  s.accuracy /= traces.size();
  s.answered /= traces.size();
  s.d_delta /= n;
  return s;
}

TEST(RlTest, MasterFineTunedOnIdealSubpoliciesKeepsItsAnswers) {
  torch::set_num_threads(nn::testing::TorchThreads());
  torch::manual_seed(5);
  const eqa::Dataset d = eqa::BuildDataset(eqa::testing::SmallestConfig(), false);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  const std::string dir = Scratch("master");
  BcConfig bc;
  bc.policy = agent::testing::SmallPolicy(cnn->feature_dim());
  bc.epochs = 300;  // one batch an epoch: the train plans by heart
  bc.lr = 5e-3;
  bc.threads = nn::testing::TorchThreads();
  bc.checkpoint_every = 1000;
  TrainBc(d, cnn, agent::PolicyKind::kMaster, bc, dir + "/m.ckpt", false, false);
  VqaTrainConfig vc;
  vc.threads = bc.threads;
  vc.epochs = 400;  // the train answers by heart (the .last checkpoint)
  vc.lr = 3e-3;
  vc.checkpoint_every = 1000;
  TrainVqa(d, cnn, vc, dir + "/vqa.ckpt", false, false);
  const MasterScore before =
      MasterOnIdealSubpolicies(d, cnn, dir + "/m.ckpt.last", dir + "/vqa.ckpt.last");
  EXPECT_GT(before.d_delta, 0.5) << "the cloned master on ideal sub-policies walks to the targets";
  EXPECT_GT(before.accuracy, 0.3);
  RlConfig c;
  c.master_ideal_subpolicies = true;
  c.episodes_per_update = 8;
  c.env_steps = 4000;
  c.value_warmup_updates = 2;
  c.eval_every = 0;
  c.threads = bc.threads;
  RlInputs in;
  in.init = dir + "/m.ckpt.last";
  in.vqa = dir + "/vqa.ckpt.last";
  const RlReport r = TrainRl(d, cnn, RlModel::kMaster, c, in, dir + "/rl.ckpt", false, false);
  EXPECT_GT(r.updates, c.value_warmup_updates + 3) << "the policy itself was updated";
  const MasterScore after = MasterOnIdealSubpolicies(d, cnn, dir + "/rl.ckpt", dir + "/vqa.ckpt.last");
  // Kept or improved (one episode is about 4%). The VQA model knows the 9
  // train answers by heart, so accuracy alone would hardly depend on the
  // navigation: the share answered and d_delta check the master's plans.
  EXPECT_GE(after.accuracy, before.accuracy - 0.04);
  EXPECT_GE(after.answered, before.answered - 0.04);
  EXPECT_GT(after.d_delta, before.d_delta - 0.3)
      << "d_delta before " << before.d_delta << ", after " << after.d_delta;
}

// In a group the curriculum's window gets every rank's episodes in rank
// order: each rank's curriculum (and alpha) is the one a single process
// gets from all of them.
TEST(RlGroupTest, TheCurriculumWindowIsReducedOverRanksInRankOrder) {
  task::CurriculumConfig cc;
  cc.window = 8;
  cc.check_every = 4;
  cc.threshold = 0.5;
  // Rank 0 succeeds, rank 1 fails: 3 updates of 4 episodes on each rank.
  auto mine = [](int rank, int u) { return std::vector<bool>(4, rank == 0 || u == 2); };
  task::Curriculum single(cc);
  for (int u = 0; u < 3; ++u)
    for (int rank = 0; rank < 2; ++rank) {
      const std::vector<bool> m = mine(rank, u);
      RecordEpisodeSuccesses(m, 100 * u, nullptr, &single);
    }
  ASSERT_LT(single.alpha(), 1.0);  // the rate crossed at least once
  std::vector<Json> states(2);
  dist::OnRanks(2, [&](dist::Group& g) {
    task::Curriculum c(cc);
    for (int u = 0; u < 3; ++u) {
      const auto [n, ok] = RecordEpisodeSuccesses(mine(g.rank(), u), 100 * u, &g, &c);
      EXPECT_EQ(n, 8);
      EXPECT_EQ(ok, u == 2 ? 8 : 4);
    }
    states[g.rank()] = c.ToJson();
  });
  EXPECT_EQ(states[0], single.ToJson());
  EXPECT_EQ(states[1], single.ToJson());
}

TEST(RlTest, PacmanRewardOnAKnownTrace) {
  // Three forward moves on EQA's connMap (progress of 1, 0 (a collision) and
  // 0.5 steps: rewards 0.005, 0, 0.0025), a turn (0), then stop.
  const std::vector<double> r = {0.005, 0.0, 0.0025, 0.0};
  double total = 0;
  const std::vector<double> R = PacmanReturns(r, true, true, 1.0, 0.99, &total);
  ASSERT_EQ(R.size(), 5u);
  EXPECT_DOUBLE_EQ(R[4], 1.0);                // the answer, at the stop
  EXPECT_DOUBLE_EQ(R[3], 0.99);               // 0 + 0.99 * 1
  EXPECT_DOUBLE_EQ(R[2], 0.0025 + 0.99 * 0.99);
  EXPECT_DOUBLE_EQ(R[0], 0.005 + 0.99 * (0.0 + 0.99 * R[2]));
  EXPECT_DOUBLE_EQ(total, 1.0075);
  // No terminal reward without stopping, or for a wrong answer.
  EXPECT_DOUBLE_EQ(PacmanReturns(r, false, true, 1.0, 0.99, &total)[4], 0.0);
  EXPECT_DOUBLE_EQ(PacmanReturns(r, true, false, 1.0, 0.99, &total)[4], 0.0);
  EXPECT_DOUBLE_EQ(total, 0.0075);
  // The task layer pays 0.005 for one step of connMap progress on a forward
  // move, nothing for a turn.
  const eqa::Dataset d = CorridorDataset(1);
  const env::Worlds worlds(d.houses, d.config.agent, 64);
  const sim::NavMap& nav = worlds.Of(d.houses[0].name).nav();
  auto dist = std::make_shared<const task::TargetDistance>(nav, d.questions[0]);
  task::RewardConfig rc;
  rc.progress_per_step = 0.005;
  rc.collision = 0;
  task::EqaEpisode e(nav, dist, rc);
  e.Reset({1.0, 0.6, 0});  // heading 0 looks east, at the fridge
  const double d0 = e.distance();
  const task::TaskStep fwd = e.Step(sim::kForward);
  EXPECT_NEAR(fwd.reward, 0.005 * (d0 - e.distance()) / 0.5, 1e-12);
  EXPECT_GT(fwd.reward, 0.003);
  EXPECT_DOUBLE_EQ(e.Step(sim::kTurnLeft).reward, 0.0);
}

}  // namespace
}  // namespace nmc::train
