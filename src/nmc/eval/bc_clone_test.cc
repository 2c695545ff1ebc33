// Behaviour cloning end to end: a sub-policy cloned on a corridor walks it
// and stops, a master cloned on a tiny dataset reproduces its plans, mid-step
// decision points, and resumed runs that repeat uninterrupted ones.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "nmc/agent/calls.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/test_fixtures.h"
#include "nmc/core/test_files.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/test_datasets.h"
#include "nmc/eval/evaluate.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/policy.h"
#include "nmc/nn/test_util.h"
#include "nmc/sim/test_houses.h"
#include "nmc/task/trace.h"
#include "nmc/train/bc.h"

namespace nmc::eval {
namespace {

using namespace nn::testing;
using namespace agent::testing;
using agent::DecisionBatch;
using agent::ExecutorConfig;
using agent::RunEpisodes;
using agent::ScoreSubgoals;
using agent::SubgoalEpisodes;
using agent::TaskSuccess;
using agent::WarmStart;

std::string Scratch(const std::string& name) {
  return nmc::testing::FreshDir("nmc_eval_test", name);
}

// --- Behaviour cloning ---------------------------------------------------------------

TEST(BcTest, SubPolicyClonedOnACorridorWalksItAndStops) {
  torch::set_num_threads(TorchThreads());
  torch::manual_seed(2);
  const eqa::Dataset d = CorridorDataset(6);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  train::BcConfig cfg;
  cfg.policy = SmallPolicy(cnn->feature_dim());
  cfg.epochs = 400;  // one batch an epoch
  cfg.batch = 8;
  cfg.lr = 5e-3;
  cfg.threads = TorchThreads();
  cfg.checkpoint_every = 1000;
  const std::string ckpt = Scratch("corridor") + "/sub.ckpt";
  const train::BcReport rep =
      train::TrainBc(d, cnn, train::BcModel::kSubPolicies, cfg, ckpt, false, false);
  EXPECT_GT(rep.train.accuracy, 0.97);
  agent::PolicyBundle b;
  agent::LoadPolicy(ckpt, train::BcModel::kSubPolicies, &b);
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, 1);
  task::TargetCache targets;
  const std::vector<EpisodeSpec> specs = SubgoalEpisodes(d, eqa::Split::kTrain, worlds, &targets);
  ASSERT_EQ(specs.size(), 6u);  // one find-object step per question
  ExecutorConfig ec;
  const std::vector<Trace> traces =
      RunEpisodes({"nmc", b}, specs, nullptr, &fx, ec);
  const std::vector<TaskSuccess> s = ScoreSubgoals(d, specs, traces);
  EXPECT_EQ(s[2].episodes, 6);
  EXPECT_GE(s[2].successes, 5) << "the cloned find-object policy should walk the corridor";
  for (const Trace& t : traces) EXPECT_GT(t.actions.size(), 8u) << "it must walk, not stop at once";
  // The random agent does far worse on the same spawns.
  const std::vector<Trace> rnd =
      RunEpisodes({"random", b}, specs, nullptr, &fx, ec);
  EXPECT_LE(ScoreSubgoals(d, specs, rnd)[2].successes, 1);
}

TEST(BcTest, MasterClonedOnATinyDatasetReproducesItsPlans) {
  torch::set_num_threads(TorchThreads());
  torch::manual_seed(4);
  const eqa::DatasetConfig c = eqa::testing::SmallestConfig();
  const eqa::Dataset d = eqa::BuildDataset(c, false);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  train::BcConfig cfg;
  cfg.policy = SmallPolicy(cnn->feature_dim());
  cfg.epochs = 300;  // one batch an epoch
  cfg.lr = 5e-3;
  cfg.threads = TorchThreads();
  cfg.checkpoint_every = 1000;
  const std::string dir = Scratch("master");
  train::TrainBc(d, cnn, train::BcModel::kMaster, cfg, dir + "/m.ckpt", false, false);
  // The kept checkpoint is the best val epoch; the last one has learned the
  // training plans by heart.
  agent::PolicyBundle b;
  agent::LoadPolicy(dir + "/m.ckpt.last", train::BcModel::kMaster, &b);
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, 1);
  const MasterScores m = EvaluateMaster(d, eqa::Split::kTrain, b, &fx, worlds);
  EXPECT_GT(m.questions, 3);
  EXPECT_DOUBLE_EQ(m.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(m.iou, 1.0);
}

// With mid-step decision points the cloned master, warm-started by the
// previous-step protocol at a spawn inside a plan step, goes on with that
// step's subgoal instead of answering at once.
// Without mid-step points the same master chose it at 41 of 54 spawns; with
// one point per step at least 90% is required.
class MidStepBcTest : public ::testing::TestWithParam<bool> {};

TEST_P(MidStepBcTest, MasterWithMidStepPointsGoesOnWithTheStepsSubgoal) {
  torch::set_num_threads(TorchThreads());
  torch::manual_seed(4);
  const eqa::Dataset d = eqa::BuildDataset(eqa::testing::SmallestConfig(), false);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  train::BcConfig cfg;
  cfg.policy = SmallPolicy(cnn->feature_dim());
  cfg.epochs = 300;
  cfg.lr = 5e-3;
  cfg.threads = TorchThreads();
  cfg.checkpoint_every = 1000;
  cfg.master_mid_step_points = 1;
  cfg.master_mid_step_branch = GetParam();
  const std::string dir = Scratch(GetParam() ? "master_mid_branch" : "master_mid");
  train::TrainBc(d, cnn, train::BcModel::kMaster, cfg, dir + "/m.ckpt", false, false);
  agent::PolicyBundle b;
  agent::LoadPolicy(dir + "/m.ckpt.last", train::BcModel::kMaster, &b);
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, 1);
  // One spawn in the middle of every train plan step with poses inside it.
  std::vector<EpisodeSpec> specs;
  std::vector<int> want;
  for (const eqa::QuestionRecord& r : d.questions) {
    if (d.SplitOf(r.question) != eqa::Split::kTrain) continue;
    for (const expert::PlanStep& st : r.plan.steps) {
      if (st.subgoal == expert::kAnswerId || st.end - st.start < 2) continue;
      EpisodeSpec s;
      s.record = &r;
      s.world = &worlds.Of(r.question.house);
      s.spawn_index = (st.start + st.end) / 2;
      specs.push_back(s);
      want.push_back(st.subgoal);
    }
  }
  ASSERT_GT(specs.size(), 5u);
  ExecutorConfig ec;
  ec.warm_start = WarmStart::kPreviousStep;
  ec.ideal_subpolicies = true;  // no sub-policies needed: only the first decision counts
  std::map<int, int> first;     // episode -> the master's first choice
  RunEpisodes({"nmc", b}, specs, nullptr, &fx, ec, false, [&](const DecisionBatch& batch) {
    if (batch.model != DecisionBatch::Model::kMaster) return;
    for (size_t k = 0; k < batch.episodes.size(); ++k)
      first.emplace(batch.episodes[k], batch.choices[k]);
  });
  int right = 0;
  for (size_t i = 0; i < specs.size(); ++i) right += first.at(static_cast<int>(i)) == want[i];
  // Branched, the contexts share one dropout draw and the tiny master
  // learns the mid-step choice a little less well (47 of 54): still well
  // above the 41 of 54 without mid-step points.
  const double need = GetParam() ? 0.85 : 0.9;
  EXPECT_GE(right, static_cast<int>(need * specs.size()))
      << right << " of " << specs.size() << " mid-step spawns chose the step's subgoal";
  std::printf("%d of %zu mid-step spawns chose the step's subgoal\n", right, specs.size());
}
// Replayed mid-step sequences (the default), and branches of the boundary
// sequence (master_mid_step_branch).
INSTANTIATE_TEST_SUITE_P(BcTest, MidStepBcTest, ::testing::Bool());

// Mid-step points computed as branches of their boundary sequence give the
// loss of the replayed sequences (eval mode: no dropout), decision for
// decision.
TEST(BcTest, MidStepBranchesGiveTheLossOfReplayedSequences) {
  torch::set_num_threads(TorchThreads());
  torch::manual_seed(5);
  const eqa::Dataset d = eqa::BuildDataset(eqa::testing::SmallestConfig(), false);
  nn::MultitaskCnn cnn = SmallEvalCnn();
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, 1);
  const train::PathFeatures pf = train::ComputePathFeatures(d, eqa::Split::kTrain, &fx, worlds);
  nn::PolicyConfig pc = train::SizedForData(SmallPolicy(cnn->feature_dim()), d, cnn);
  nn::MasterPolicy m(pc);
  const auto replay = train::BcSequences(train::BcModel::kMaster, pf, pc, 2, 9, false);
  const auto branch = train::BcSequences(train::BcModel::kMaster, pf, pc, 2, 9, true);
  size_t branches = 0;
  for (const auto& s : branch) branches += s.branch_step.size();
  ASSERT_GT(branches, 5u);
  EXPECT_EQ(branch.size() + branches, replay.size());
  const train::BcReport a = train::EvaluateBc(train::BcModel::kMaster, *m, pf, replay);
  const train::BcReport b = train::EvaluateBc(train::BcModel::kMaster, *m, pf, branch);
  EXPECT_EQ(a.val.decisions, b.val.decisions);
  EXPECT_NEAR(a.val.loss, b.val.loss, 1e-5 * std::abs(a.val.loss));
  EXPECT_DOUBLE_EQ(a.val.accuracy, b.val.accuracy);
}

// Trains `model` for `epochs` in one go, and for `stop` epochs then
// resumed to `epochs`; returns how many of the tensors differ.
int BcResumeDifferences(const eqa::Dataset& d, train::BcModel model, int stop, int epochs,
                        const std::string& dir) {
  nn::MultitaskCnn cnn = SmallEvalCnn();
  train::BcConfig cfg;
  cfg.policy = SmallPolicy(cnn->feature_dim());
  cfg.threads = TorchThreads();
  cfg.epochs = epochs;
  train::TrainBc(d, cnn, model, cfg, dir + "/full.ckpt", false, false);
  cfg.epochs = stop;
  train::TrainBc(d, cnn, model, cfg, dir + "/part.ckpt", false, false);
  cfg.epochs = epochs;
  train::TrainBc(d, cnn, model, cfg, dir + "/part.ckpt", true, false);
  agent::PolicyBundle a, b;
  const auto ta = nn::testing::Tensors(*agent::LoadPolicy(dir + "/full.ckpt.last", model, &a));
  const auto tb = nn::testing::Tensors(*agent::LoadPolicy(dir + "/part.ckpt.last", model, &b));
  int differ = 0;
  for (const auto& [n, t] : ta) differ += !t.equal(tb.at(n));
  return differ;
}

TEST(BcTest, ResumeRepeatsAnUninterruptedRun) {
  torch::set_num_threads(TorchThreads());
  const eqa::Dataset d = CorridorDataset(3);
  const std::string dir = Scratch("resume");
  EXPECT_EQ(BcResumeDifferences(d, train::BcModel::kPacman, 2, 4, dir), 0);
  // A checkpoint of another kind is refused by name.
  agent::PolicyBundle a;
  const std::string full = dir + "/full.ckpt";
  ExpectInputError([&] { agent::LoadPolicy(full, train::BcModel::kMaster, &a); },
                   {"full.ckpt", "pacman", "master"});
}

// The sub-policies share one optimizer over three tasks' parameters, each
// batch training one task: a resumed run must take exactly the steps of an
// uninterrupted one (it diverged while gradients were zeroed, not cleared).
TEST(BcTest, SubPoliciesResumeRepeatsAnUninterruptedRun) {
  torch::set_num_threads(TorchThreads());
  const eqa::Dataset d = eqa::BuildDataset(eqa::testing::SmallestConfig(), false);
  std::set<int> tasks;
  for (const eqa::QuestionRecord& r : d.questions)
    if (d.SplitOf(r.question) == eqa::Split::kTrain)
      for (const expert::PlanStep& st : r.plan.steps)
        if (st.subgoal != expert::kAnswerId) tasks.insert(static_cast<int>(expert::SubgoalTask(st.subgoal)));
  ASSERT_GE(tasks.size(), 2u) << "the fixture must train more than one task";
  EXPECT_EQ(BcResumeDifferences(d, train::BcModel::kSubPolicies, 1, 3, Scratch("resume_sub")), 0);
}

}  // namespace
}  // namespace nmc::eval
