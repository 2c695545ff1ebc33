// Tests of the policies, behaviour cloning, the executors and the metrics:
// the PACMAN split of a known action sequence, metrics on hand-made traces,
// executors handing control back after stop and after 50 actions (with
// rigged policies), a sub-policy cloned on a corridor walking it, and a
// master cloned on a tiny dataset reproducing its training plans.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "nmc/core/test_files.h"
#include "nmc/core/file_io.h"
#include "nmc/core/rng.h"
#include "nmc/core/thread_pool.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/test_datasets.h"
#include "nmc/core/image.h"
#include "nmc/eval/demo.h"
#include "nmc/eval/episode_render.h"
#include "nmc/eval/evaluate.h"
#include "nmc/agent/calls.h"
#include "nmc/agent/executor.h"
#include "nmc/task/metrics.h"
#include "nmc/task/table1.h"
#include "nmc/agent/test_fixtures.h"
#include "nmc/task/trace.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/policy.h"
#include "nmc/nn/test_util.h"
#include "nmc/sim/test_houses.h"
#include "nmc/sim/types.h"
#include "nmc/train/bc.h"

namespace nmc::eval {
namespace {

namespace fs = std::filesystem;
using nn::testing::ExpectInputError;
using nn::testing::SmallEvalCnn;
using nn::testing::TorchThreads;
using sim::testing::MakeObject;
using agent::testing::CalibratedCnn;
using agent::testing::CorridorDataset;
using agent::testing::SmallPolicy;
using agent::DecisionBatch;
using agent::ExecutorConfig;
using agent::RunEpisodes;
using agent::ScoreSubgoals;
using agent::SubgoalEpisodes;
using agent::TaskSuccess;
using agent::WarmStart;
using task::Average;
using task::EpisodeColumn;
using task::EpisodeColumnFromJson;
using task::EpisodeColumnToJson;
using task::LoadTraces;
using task::MetricIntervals;
using task::OrderedSequenceIou;
using task::PairedComparison;
using task::SaveTraces;
using task::ScoreEpisode;
using task::SequenceIou;
using task::TargetDistance;

std::string Scratch(const std::string& name) {
  return nmc::testing::FreshDir("nmc_eval_test", name);
}


// --- PACMAN split ----------------------------------------------------------

// Row labels give traces file names: two labels of one name are refused
// before any episode runs, as are names that are empty or too long.
TEST(RowLabelsTest, LabelsThatShareATracesFileAreRefused) {
  EXPECT_EQ(RowSlug("Run A+B"), RowSlug("run a b"));
  Json table = {{"rows", {{"Run A+B", Json::object()}, {"nmc", Json::object()}}}};
  EXPECT_NO_THROW(CheckRowLabels(table, {"Run A+B"}, "t/table1.json", "--label"));  // a rerun
  EXPECT_NO_THROW(CheckRowLabels(table, {"PACMAN (BC)"}, "t/table1.json", "--label"));
  ExpectInputError([&] { CheckRowLabels(table, {"run a b"}, "t/table1.json", "--label"); },
                   {"--label", "run a b", "Run A+B", "traces_run_a_b.json", "t/table1.json"});
  ExpectInputError([&] { CheckRowLabels(table, {"NMC"}, "t/table1.json", "--label"); }, {"'nmc'"});
  ExpectInputError([&] { CheckRowLabels(Json::object(), {"pacman", "pacman"}, "t", "--model"); },
                   {"--model", "two rows"});
  ExpectInputError([&] { CheckRowLabels(Json::object(), {"+++"}, "t", "--label"); }, {"empty file name"});
  ExpectInputError([&] { CheckRowLabels(Json::object(), {std::string(300, 'a')}, "t", "--label"); },
                   {"too long"});
}

TEST(PacmanSplitTest, KnownSequence) {
  // fwd x7 (5 + 2), left, right x2, stop.
  const std::vector<int> a = {0, 0, 0, 0, 0, 0, 0, 1, 2, 2, 3};
  const agent::PacmanDecisions d = agent::SplitPacman(a, 5);
  EXPECT_EQ(d.plan_pose, (std::vector<int>{0, 5, 7, 8, 10}));
  EXPECT_EQ(d.plan_action, (std::vector<int>{0, 0, 1, 2, 3}));
  EXPECT_EQ(d.ctrl_pose, (std::vector<int>{1, 2, 3, 4, 6, 7, 8, 9, 10}));
  const int C = nn::kControllerContinue, S = nn::kControllerStop;
  // After the fifth forward control returns without a controller call.
  EXPECT_EQ(d.ctrl_target, (std::vector<int>{C, C, C, C, C, S, S, C, S}));
  EXPECT_EQ(d.ctrl_parent, (std::vector<int>{0, 0, 0, 0, 1, 1, 2, 3, 3}));
  EXPECT_EQ(d.ctrl_action, (std::vector<int>{0, 0, 0, 0, 0, 0, 1, 2, 2}));
}

TEST(PacmanSplitTest, RepeatLimitOfOneNeedsNoController) {
  const agent::PacmanDecisions d = agent::SplitPacman({0, 0, 1, 3}, 1);
  EXPECT_EQ(d.plan_pose, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(d.ctrl_pose.empty());
}

// --- Metrics on hand-made traces -----------------------------------------------

TEST(MetricsTest, SequenceIou) {
  EXPECT_DOUBLE_EQ(SequenceIou({0, 52, 3, 1}, {0, 3, 1}), 0.75);
  EXPECT_DOUBLE_EQ(SequenceIou({}, {}), 1.0);
  EXPECT_DOUBLE_EQ(SequenceIou({0, 0}, {0}), 0.5);
  EXPECT_DOUBLE_EQ(SequenceIou({2, 3}, {4, 5}), 0.0);
  EXPECT_DOUBLE_EQ(SequenceIou({0, 3, 1}, {1, 3, 0}), 1.0);  // order-free
}

class TwoRoomMetrics : public ::testing::Test {
 protected:
  void SetUp() override {
    house_ = sim::testing::TwoRooms();
    house_.objects.push_back(
        MakeObject("table", 1, 6.0, 1.5, 0, 1.2, 0.75, 0.8, sim::ParseColor("brown")));
    nav_ = std::make_unique<sim::NavMap>(house_, sim::AgentConfig{});
    rec_.question.target_object = 0;
    rec_.question.target_room = 1;
    rec_.target.pose = {6.0, 2.4, 30};
  }
  Trace Walk(std::vector<sim::Pose> poses, bool stopped) {
    Trace t;
    t.poses = std::move(poses);
    t.actions.assign(t.poses.size() - 1, 0);
    t.stopped = stopped;
    t.truth_rank = 2;
    return t;
  }
  sim::House house_;
  std::unique_ptr<sim::NavMap> nav_;
  eqa::QuestionRecord rec_;
};

TEST_F(TwoRoomMetrics, TowardsTheTargetAndAway) {
  const TargetDistance dist(*nav_, rec_);
  // Room 0 -> room 1, ending near the target.
  const EpisodeMetrics in =
      ScoreEpisode(house_, rec_, dist, Walk({{2, 1.5, 0}, {3.5, 1.5, 0}, {5.5, 2.2, 0}}, true));
  EXPECT_GT(in.d_delta, 2.0);
  EXPECT_TRUE(in.entered_room);
  EXPECT_TRUE(in.reached_room);
  EXPECT_TRUE(in.stopped);
  EXPECT_FALSE(in.correct);
  EXPECT_DOUBLE_EQ(in.reciprocal_rank, 0.5);
  EXPECT_NEAR(in.d_delta, in.d0 - in.dT, 1e-12);
  // Into room 1 and back out: entered, not reached; further than at the start.
  const EpisodeMetrics out = ScoreEpisode(
      house_, rec_, dist, Walk({{3.5, 1.5, 0}, {5.5, 1.5, 0}, {3.5, 1.5, 0}, {1.0, 1.0, 0}}, false));
  EXPECT_LT(out.d_delta, 0);
  EXPECT_TRUE(out.entered_room);
  EXPECT_FALSE(out.reached_room);
  EXPECT_LT(out.d_min, out.d0);
  // Never left room 0.
  const EpisodeMetrics stay = ScoreEpisode(house_, rec_, dist, Walk({{1, 1, 0}, {1.5, 1, 0}}, true));
  EXPECT_FALSE(stay.entered_room);
  const MetricMeans m = Average({in, out, stay});
  EXPECT_NEAR(m.r_e, 200.0 / 3, 1e-9);
  EXPECT_NEAR(m.r_T, 100.0 / 3, 1e-9);
  EXPECT_NEAR(m.stop, 200.0 / 3, 1e-9);
}

TEST(TraceTest, JsonRoundTripAndDamage) {
  Trace t;
  t.agent = "nmc";
  t.question_id = 7;
  t.house = "h";
  t.question = "what color is the sofa?";
  t.truth = "red";
  t.poses = {{1.25, 2.5, 3}, {1.75, 2.5, 3}, {1.75, 2.5, 4}};
  t.actions = {0, 2};
  t.collisions = {};
  t.subgoals = {{52, 0, 1}, {2, 1, 2}};
  t.stopped = true;
  t.answer_poses = t.poses;
  t.answer = "red";
  t.truth_rank = 1;
  t.top_answers = {{"red", 0.75}, {"blue", 0.25}};
  const std::string dir = Scratch("trace");
  SaveTraces(dir + "/t.json", {t});
  const std::vector<Trace> back = LoadTraces(dir + "/t.json");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].ToJson(), t.ToJson());
  Json j = t.ToJson();
  j["actions"] = {0, 7};
  SaveJsonFile(dir + "/bad.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
  ExpectInputError([&] { LoadTraces(dir + "/bad.json"); }, {"bad.json", "actions"});
  j = t.ToJson();
  j["poses"].erase(0);
  SaveJsonFile(dir + "/bad2.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
  ExpectInputError([&] { LoadTraces(dir + "/bad2.json"); }, {"bad2.json", "poses"});
  // Subgoal ids out of range are input errors (they were internal check
  // failures where a name was looked up).
  for (int bad : {1000000, -5}) {
    j = t.ToJson();
    j["subgoals"][0][0] = bad;
    SaveJsonFile(dir + "/bad3.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
    ExpectInputError([&] { LoadTraces(dir + "/bad3.json"); }, {"bad3.json", "subgoals"});
  }
  // The spawn label and the collision indices are range-checked too.
  j = t.ToJson();
  j["k"] = -1;
  SaveJsonFile(dir + "/bad4.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
  ExpectInputError([&] { LoadTraces(dir + "/bad4.json"); }, {"bad4.json", "k"});
  j = t.ToJson();
  j["collisions"] = {static_cast<int>(t.actions.size())};
  SaveJsonFile(dir + "/bad5.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
  ExpectInputError([&] { LoadTraces(dir + "/bad5.json"); }, {"bad5.json", "collisions"});
  // The dataset a file records comes back; QuestionOfTrace checks it.
  std::string recorded;
  SaveTraces(dir + "/d.json", {t}, "abc123");
  LoadTraces(dir + "/d.json", &recorded);
  EXPECT_EQ(recorded, "abc123");
  // Traces drawn on the wrong dataset's house are refused.
  eqa::Dataset d;
  d.checksum = "abc123";
  eqa::QuestionRecord r;
  r.question.id = 7;
  r.question.house = "h";
  r.question.text = t.question;
  d.questions.push_back(r);
  EXPECT_EQ(&QuestionOfTrace(d, recorded, t, "d.json"), &d.questions[0]);
  EXPECT_NO_THROW(QuestionOfTrace(d, "", t, "old.json"));  // files before the record
  ExpectInputError([&] { QuestionOfTrace(d, "fff", t, "d.json"); }, {"d.json", "another dataset"});
  Trace moved = t;
  moved.question = "what color is the bed?";
  ExpectInputError([&] { QuestionOfTrace(d, recorded, moved, "d.json"); }, {"question 7", "bed"});
  moved = t;
  moved.question_id = 8;
  ExpectInputError([&] { QuestionOfTrace(d, recorded, moved, "d.json"); }, {"question 8"});
}


// Sets a head so that it always picks `choice`: zero weights, one large bias.
void Rig(torch::nn::Module& m, const std::string& prefix, int choice) {
  torch::NoGradGuard no_grad;
  for (auto& p : m.named_parameters(true)) {
    if (p.key() == prefix + ".weight") p.value().zero_();
    if (p.key() == prefix + ".bias") {
      p.value().fill_(0);
      p.value()[choice] = 50;
    }
  }
}

class ExecutorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::set_num_threads(TorchThreads());
    torch::manual_seed(1);
    data_ = CorridorDataset(1);
    cnn_ = SmallEvalCnn();
    worlds_ = std::make_unique<env::Worlds>(data_.houses, data_.config.agent, cnn_->config().image_size);
    fx_ = std::make_unique<agent::FeatureExtractor>(cnn_, 1);
    const nn::PolicyConfig pc = SmallPolicy(cnn_->feature_dim());
    bundle_.master = nn::MasterPolicy(pc);
    bundle_.subpolicies = nn::SubPolicies(pc);
    bundle_.pacman = nn::Pacman(pc);
    bundle_.vocab = data_.vocab;
  }
  // The first decision the executor takes from `spec` under `warm`.
  DecisionBatch FirstDecision(const std::string& agent, const EpisodeSpec& spec, WarmStart warm) {
    ExecutorConfig cfg;
    cfg.warm_start = warm;
    cfg.max_actions = 3;
    std::vector<DecisionBatch> seen;
    RunEpisodes({agent, bundle_}, {spec}, nullptr, fx_.get(), cfg, false,
                [&](const DecisionBatch& b) { seen.push_back(b); });
    EXPECT_FALSE(seen.empty());
    return seen.empty() ? DecisionBatch() : seen.front();
  }
  EpisodeSpec Spec(int subgoal = -1) {
    EpisodeSpec s;
    s.record = &data_.questions[0];
    s.world = &worlds_->Of(data_.houses[0].name);
    s.spawn_index = 0;
    s.subgoal = subgoal;
    if (subgoal >= 0) {
      // Any instance of the subgoal's object type: only its target field matters here.
      task::SubgoalGoal g;
      g.subgoal = subgoal;
      const sim::House& h = s.world->house();
      const sim::Pose& p0 = s.record->path.poses[0];
      g.start_room = h.RoomAt(p0.x, p0.z);
      for (int o = 0; o < static_cast<int>(h.objects.size()); ++o)
        if (h.objects[o].type == expert::SubgoalArgument(subgoal)) g.object = o;
      s.target = targets_.Get(s.world->nav(), g);
    }
    return s;
  }
  task::TargetCache targets_;
  Trace RunNmc(const ExecutorConfig& cfg, int subgoal = -1) {
    return RunEpisodes({"nmc", bundle_}, {Spec(subgoal)}, nullptr, fx_.get(), cfg)[0];
  }
  eqa::Dataset data_;
  nn::MultitaskCnn cnn_{nullptr};
  std::unique_ptr<env::Worlds> worlds_;
  std::unique_ptr<agent::FeatureExtractor> fx_;
  agent::PolicyBundle bundle_;
};

TEST_F(ExecutorTest, ControlReturnsToTheMasterAfterFiftyActions) {
  // Master: always find-room[kitchen]; find-room policy: always turn left
  // (never blocked, never stops).
  const int kitchen = expert::FindRoomId(sim::RoomType::kKitchen);
  Rig(*bundle_.master, "policy", kitchen);
  Rig(*bundle_.subpolicies, "find_room.policy", sim::kTurnLeft);
  ExecutorConfig cfg;
  cfg.max_actions = 120;
  cfg.warm_start = WarmStart::kNone;
  const Trace t = RunNmc(cfg);
  ASSERT_EQ(t.actions.size(), 120u);
  ASSERT_EQ(t.subgoals.size(), 3u);
  EXPECT_EQ(t.subgoals[0].start, 0);
  EXPECT_EQ(t.subgoals[0].end, 50);
  EXPECT_EQ(t.subgoals[1].start, 50);
  EXPECT_EQ(t.subgoals[1].end, 100);
  EXPECT_EQ(t.subgoals[2].end, 120);  // cut by the episode cap
  for (const SubgoalSpan& s : t.subgoals) EXPECT_EQ(s.subgoal, kitchen);
  EXPECT_FALSE(t.stopped);
}

TEST_F(ExecutorTest, ControlReturnsToTheMasterAfterStop) {
  // The exit-room policy stops at once: the master is asked again at the
  // same pose every time, until its decision cap.
  Rig(*bundle_.master, "policy", expert::kExitRoomId);
  Rig(*bundle_.subpolicies, "exit_room.policy", sim::kStop);
  ExecutorConfig cfg;
  cfg.max_master_steps = 4;
  cfg.warm_start = WarmStart::kNone;
  const Trace t = RunNmc(cfg);
  EXPECT_TRUE(t.actions.empty());
  ASSERT_EQ(t.subgoals.size(), 4u);
  for (const SubgoalSpan& s : t.subgoals) EXPECT_EQ(s.start, s.end);
  EXPECT_FALSE(t.stopped);
}

TEST_F(ExecutorTest, AnswerEndsTheEpisodeAndSubPolicyEpisodesStopAlone) {
  Rig(*bundle_.master, "policy", expert::kAnswerId);
  ExecutorConfig cfg;
  cfg.warm_start = WarmStart::kNone;
  const Trace t = RunNmc(cfg);
  EXPECT_TRUE(t.stopped);
  EXPECT_TRUE(t.actions.empty());
  EXPECT_TRUE(t.subgoals.empty());
  // A sub-policy episode ends at its own cap, without a master.
  Rig(*bundle_.subpolicies, "find_object.policy", sim::kTurnRight);
  const int fridge = expert::FindObjectId(sim::ObjectTypeId("refrigerator"));
  const Trace s = RunNmc(cfg, fridge);
  EXPECT_EQ(s.actions.size(), 50u);
  ASSERT_EQ(s.subgoals.size(), 1u);
  EXPECT_EQ(s.subgoals[0].subgoal, fridge);
  EXPECT_FALSE(s.stopped);
}

// Table 1's per-episode subgoal calls: how each call and the episode ended.
TEST_F(ExecutorTest, SubgoalCallsRecordEachCallAndHowItEnded) {
  ExecutorConfig cfg;
  cfg.warm_start = WarmStart::kNone;
  task::TargetCache targets;
  const auto calls = [&](const Trace& t) {
    std::vector<std::pair<int, std::string>> out;
    for (const agent::SubgoalCall& c : agent::SubgoalCalls(Spec(), t, cfg, &targets))
      out.push_back({c.actions, agent::CallEndNames().Name(c.end)});
    return out;
  };
  using Calls = std::vector<std::pair<int, std::string>>;
  // find-room[kitchen] turning left for ever: two sub-policy caps, then the
  // episode's cap inside the third call.
  Rig(*bundle_.master, "policy", expert::FindRoomId(sim::RoomType::kKitchen));
  Rig(*bundle_.subpolicies, "find_room.policy", sim::kTurnLeft);
  cfg.max_actions = 120;
  const Trace capped = RunNmc(cfg);
  EXPECT_EQ(calls(capped), (Calls{{50, "cap"}, {50, "cap"}, {20, "cap"}}));
  EXPECT_STREQ(agent::EpisodeEnd(capped, cfg), "cap");
  // exit-room stopping at once in the start room: stops elsewhere, until
  // the master's decision cap.
  Rig(*bundle_.master, "policy", expert::kExitRoomId);
  Rig(*bundle_.subpolicies, "exit_room.policy", sim::kStop);
  cfg.max_master_steps = 2;
  const Trace stopped = RunNmc(cfg);
  EXPECT_EQ(calls(stopped), (Calls{{0, "elsewhere"}, {0, "elsewhere"}}));
  EXPECT_STREQ(agent::EpisodeEnd(stopped, cfg), "master");
  // find-object[refrigerator] on the ideal sub-policy: it walks to the
  // fridge and stops there; called again, it stops at once, successfully.
  const int fridge = expert::FindObjectId(sim::ObjectTypeId("refrigerator"));
  Rig(*bundle_.master, "policy", fridge);
  cfg.ideal_subpolicies = true;
  const Trace found = RunNmc(cfg);
  const auto c = agent::SubgoalCalls(Spec(), found, cfg, &targets);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_GT(c[0].actions, 0);
  EXPECT_EQ(c[0].end, agent::CallEnd::kSuccess);
  EXPECT_EQ(c[0].task, expert::Task::kFindObject);
  EXPECT_EQ(c[0].argument, sim::ObjectTypeId("refrigerator"));
  EXPECT_EQ(c[1].actions, 0);
  EXPECT_EQ(c[1].end, agent::CallEnd::kSuccess);
  // The answer ends it when the master answers.
  Rig(*bundle_.master, "policy", expert::kAnswerId);
  const Trace answered = RunNmc(cfg);
  EXPECT_TRUE(calls(answered).empty());
  EXPECT_STREQ(agent::EpisodeEnd(answered, cfg), "answer");
  // The expert master (DAgger's label from the agent's pose) replaces the
  // rigged master's exit-room: on the ideal sub-policies it finds the
  // fridge and answers.
  Rig(*bundle_.master, "policy", expert::kExitRoomId);
  cfg.expert_master = true;
  const Trace by_expert = RunNmc(cfg);
  EXPECT_STREQ(agent::EpisodeEnd(by_expert, cfg), "answer");
  const auto e = agent::SubgoalCalls(Spec(), by_expert, cfg, &targets);
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e.back().task, expert::Task::kFindObject);
  EXPECT_EQ(e.back().end, agent::CallEnd::kSuccess);
}

TEST_F(ExecutorTest, OracleReplaysTheExpertPath) {
  ExecutorConfig cfg;
  const Trace t = RunEpisodes({"oracle", bundle_}, {Spec()}, nullptr, fx_.get(), cfg)[0];
  const expert::ExpertPath& p = data_.questions[0].path;
  EXPECT_TRUE(t.stopped);
  EXPECT_EQ(t.poses, p.poses);
  EXPECT_EQ(t.actions, std::vector<int>(p.actions.begin(), p.actions.end() - 1));
}

TEST_F(ExecutorTest, SymmetricWarmStartLetsTheMasterChooseAtTheSpawn) {
  EpisodeSpec spec = Spec();
  const expert::ExpertPath& path = spec.record->path;
  spec.spawn_index = path.size() / 2;  // inside the one find-object step
  ASSERT_EQ(spec.record->plan.steps.size(), 2u);
  const DecisionBatch sym = FirstDecision("nmc", spec, WarmStart::kSymmetric);
  EXPECT_EQ(sym.model, DecisionBatch::Model::kMaster);
  EXPECT_EQ(sym.action_index, std::vector<int>{0});
  EXPECT_GT(sym.hidden.abs().sum().item<double>(), 0) << "teacher-forced along the path";
  // The old protocol hands NMC the expert's subgoal: a sub-policy acts first.
  const DecisionBatch hint = FirstDecision("nmc", spec, WarmStart::kSubgoalHint);
  EXPECT_EQ(hint.model, DecisionBatch::Model::kSubPolicy);
  EXPECT_GT(hint.hidden.abs().sum().item<double>(), 0);
  const DecisionBatch none = FirstDecision("nmc", spec, WarmStart::kNone);
  EXPECT_EQ(none.model, DecisionBatch::Model::kMaster);
  EXPECT_EQ(none.hidden.abs().sum().item<double>(), 0);
}

// The previous-step protocol: at a spawn inside a plan step the master is
// replayed through the steps before it only and decides at the spawn with
// the previous step's subgoal as input (as master BC's mid-step points);
// at a boundary it is the symmetric protocol.
TEST_F(ExecutorTest, PreviousStepWarmStartReplaysOnlyTheStepsBefore) {
  // A three-step plan on the corridor path: exit-room, find-object, answer.
  eqa::QuestionRecord r = data_.questions[0];
  const int n = r.path.size();
  const int a = n / 2;
  const int fridge = r.plan.steps[0].subgoal;
  r.plan.steps = {{expert::kExitRoomId, 0, a}, {fridge, a, n - 1}, {expert::kAnswerId, n - 1, n - 1}};
  EpisodeSpec spec = Spec();
  spec.record = &r;
  // The master's state after replaying `k` plan steps (zeros for none).
  auto replayed = [&](int k) {
    if (k == 0) return torch::zeros({bundle_.master->config().hidden});
    torch::Tensor tok, len;
    agent::EncodeQuestions(bundle_.vocab, {r.question.text}, &tok, &len);
    std::vector<agent::PoseQuery> q;
    std::vector<int64_t> prev;
    for (int s = 0; s < k; ++s) {
      q.push_back({spec.world, r.path.poses[r.plan.steps[s].start]});
      prev.push_back(s == 0 ? nn::kStartSubgoal : r.plan.steps[s - 1].subgoal);
    }
    torch::NoGradGuard ng;
    return bundle_.master
        ->Forward(bundle_.master->EncodeQuestion(tok, len), fx_->Features(q).unsqueeze(0),
                  torch::tensor(prev, torch::kLong).unsqueeze(0))
        .hidden[0][0];
  };
  auto first = [&](int spawn, WarmStart w) {
    spec.spawn_index = spawn;
    return FirstDecision("nmc", spec, w);
  };
  // Inside the second step: previous-step replays step 0 only; symmetric
  // replays both and feeds the spawn's own subgoal.
  const DecisionBatch prev_in = first(a + 2, WarmStart::kPreviousStep);
  EXPECT_EQ(prev_in.model, DecisionBatch::Model::kMaster);
  EXPECT_EQ(prev_in.prev[0].item<int64_t>(), expert::kExitRoomId);
  EXPECT_TRUE(torch::allclose(prev_in.hidden[0], replayed(1), 1e-5, 1e-6));
  const DecisionBatch sym_in = first(a + 2, WarmStart::kSymmetric);
  EXPECT_EQ(sym_in.prev[0].item<int64_t>(), fridge);
  EXPECT_TRUE(torch::allclose(sym_in.hidden[0], replayed(2), 1e-5, 1e-6));
  // At the boundary both replay the steps before and see the same input.
  const DecisionBatch prev_at = first(a, WarmStart::kPreviousStep);
  const DecisionBatch sym_at = first(a, WarmStart::kSymmetric);
  EXPECT_EQ(prev_at.prev[0].item<int64_t>(), expert::kExitRoomId);
  EXPECT_EQ(sym_at.prev[0].item<int64_t>(), expert::kExitRoomId);
  EXPECT_TRUE(torch::equal(prev_at.hidden, sym_at.hidden));
  EXPECT_TRUE(torch::allclose(prev_at.hidden[0], replayed(1), 1e-5, 1e-6));
  // Inside the first step nothing is replayed: the master starts afresh.
  const DecisionBatch prev_first = first(2, WarmStart::kPreviousStep);
  EXPECT_EQ(prev_first.prev[0].item<int64_t>(), nn::kStartSubgoal);
  EXPECT_EQ(prev_first.hidden.abs().sum().item<double>(), 0);
  EXPECT_EQ(first(2, WarmStart::kSymmetric).prev[0].item<int64_t>(), expert::kExitRoomId);
  // PACMAN gets the symmetric hand-off under both.
  EXPECT_EQ(FirstDecision("pacman", spec, WarmStart::kPreviousStep).model,
            FirstDecision("pacman", spec, WarmStart::kSymmetric).model);
}

// n-step rollouts over persistent environments (agent::PersistentRollout).
// A decision as the tests compare them: model, episode, choice, value.
struct SeenDecision {
  int model, episode, choice;
  double value;
  bool operator==(const SeenDecision& o) const {
    return model == o.model && episode == o.episode && choice == o.choice && value == o.value;
  }
};
agent::DecisionHook Collect(std::vector<SeenDecision>* out) {
  return [out](const DecisionBatch& b) {
    for (size_t k = 0; k < b.episodes.size(); ++k)
      out->push_back({static_cast<int>(b.model), b.episodes[k], b.choices[k],
                      b.value.defined() ? static_cast<double>(b.value[k].item<float>()) : 0.0});
  };
}
void ExpectSameTrace(const Trace& a, const Trace& b, const std::string& what) {
  EXPECT_EQ(a.actions, b.actions) << what;
  EXPECT_EQ(a.rewards, b.rewards) << what;
  EXPECT_EQ(a.stopped, b.stopped) << what;
  EXPECT_EQ(a.success, b.success) << what;
  ASSERT_EQ(a.subgoals.size(), b.subgoals.size()) << what;
  for (size_t k = 0; k < a.subgoals.size(); ++k) {
    EXPECT_EQ(a.subgoals[k].subgoal, b.subgoals[k].subgoal) << what;
    EXPECT_EQ(a.subgoals[k].end, b.subgoals[k].end) << what;
  }
}

// With n larger than any episode and one episode per slot (the spec list
// runs out), a persistent rollout is the complete-episode rollout: the
// same traces and the same decisions, for EQA and sub-policy episodes.
TEST_F(ExecutorTest, PersistentRolloutCoveringWholeEpisodesEqualsCompleteEpisodes) {
  ExecutorConfig cfg;
  cfg.sample = true;  // varied episodes from the untrained policies
  cfg.max_actions = 40;
  cfg.subgoal_max_actions = 15;
  const int find_object = expert::FindObjectId(data_.houses[0].objects[0].type);
  for (const int subgoal : {-1, find_object}) {
    std::vector<EpisodeSpec> specs;
    for (int k = 0; k < 6; ++k) {
      EpisodeSpec s = Spec(subgoal);
      s.spawn_index = k * (s.record->path.size() - 1) / 6;
      specs.push_back(s);
    }
    std::vector<SeenDecision> whole, persistent;
    const std::vector<Trace> want =
        RunEpisodes({"nmc", bundle_}, specs, nullptr, fx_.get(), cfg, false, Collect(&whole));
    const auto model = subgoal < 0 ? DecisionBatch::Model::kMaster : DecisionBatch::Model::kSubPolicy;
    agent::PersistentRollout pr(
        {"nmc", bundle_}, static_cast<int>(specs.size()), fx_.get(), cfg, model,
        expert::Task::kFindObject,
        [&](int, int64_t serial) {
          return serial < static_cast<int64_t>(specs.size()) ? specs[serial] : EpisodeSpec();
        },
        Collect(&persistent));
    const auto ended = pr.Segment(100000, nullptr);
    ASSERT_EQ(ended.size(), specs.size()) << "subgoal " << subgoal;
    for (const auto& e : ended) {
      EXPECT_EQ(e.slot, e.serial);
      ExpectSameTrace(e.trace, want[e.serial], "episode " + std::to_string(e.serial));
    }
    EXPECT_EQ(persistent, whole) << "subgoal " << subgoal;
    EXPECT_GT(whole.size(), specs.size());
    for (int i = 0; i < pr.slots(); ++i) EXPECT_FALSE(pr.in_flight(i));
    int64_t steps = 0;
    for (const Trace& t : want) steps += static_cast<int64_t>(t.actions.size()) + t.stopped;
    EXPECT_EQ(pr.env_steps(), steps);
  }
}

// Segments of n decisions: every slot makes n counted decisions per
// segment (a slot whose episode ends is refilled at once and goes on), and
// a rollout saved between segments and loaded into a new one goes on
// exactly as the original.
TEST_F(ExecutorTest, PersistentRolloutSegmentsRefillAndResumeExactly) {
  ExecutorConfig cfg;
  cfg.sample = true;
  cfg.sample_subpolicies = true;
  cfg.max_actions = 25;
  cfg.subgoal_max_actions = 6;
  const int find_object = expert::FindObjectId(data_.houses[0].objects[0].type);
  for (const int subgoal : {-1, find_object}) {
    const auto model = subgoal < 0 ? DecisionBatch::Model::kMaster : DecisionBatch::Model::kSubPolicy;
    const auto next = [&](int, int64_t serial) {
      EpisodeSpec s = Spec(subgoal);
      s.spawn_index = static_cast<int>(serial * 7 % (s.record->path.size() - 1));
      return s;
    };
    std::vector<SeenDecision> seen_a, seen_b;
    const int n = subgoal < 0 ? 2 : 5;
    agent::PersistentRollout a({"nmc", bundle_}, 4, fx_.get(), cfg, model, expert::Task::kFindObject,
                               next, Collect(&seen_a));
    int ended = 0;
    for (int seg = 0; seg < 3; ++seg) {
      seen_a.clear();
      ended += static_cast<int>(a.Segment(n, nullptr).size());
      std::map<int, int> per_slot;
      for (const SeenDecision& d : seen_a)
        if (d.model == static_cast<int>(model) && d.choice >= 0) ++per_slot[d.episode];
      for (int i = 0; i < 4; ++i) EXPECT_EQ(per_slot[i], n) << "segment " << seg << " slot " << i;
    }
    EXPECT_GT(ended, 0) << "episodes end and slots refill within segments";
    const auto save_spec = [](const EpisodeSpec& s) { return Json{{"spawn", s.spawn_index}}; };
    const Json saved = a.Save(save_spec);
    agent::PersistentRollout b({"nmc", bundle_}, 4, fx_.get(), cfg, model, expert::Task::kFindObject,
                               next, Collect(&seen_b));
    b.Load(saved, [&](const Json& j) {
      EpisodeSpec s = Spec(subgoal);
      s.spawn_index = j.at("spawn").get<int>();
      return s;
    });
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(b.serial(i), a.serial(i));
      ExpectSameTrace(b.trace(i), a.trace(i), "loaded slot " + std::to_string(i));
    }
    for (int seg = 0; seg < 2; ++seg) {
      seen_a.clear();
      seen_b.clear();
      const auto ea = a.Segment(n, nullptr), eb = b.Segment(n, nullptr);
      ASSERT_EQ(ea.size(), eb.size());
      for (size_t k = 0; k < ea.size(); ++k) {
        EXPECT_EQ(ea[k].serial, eb[k].serial);
        ExpectSameTrace(ea[k].trace, eb[k].trace, "ended after loading");
      }
      EXPECT_EQ(seen_a, seen_b) << "segment " << seg << " after loading, subgoal " << subgoal;
    }
    // A rollout of another size is refused, naming the field.
    agent::PersistentRollout c({"nmc", bundle_}, 3, fx_.get(), cfg, model, expert::Task::kFindObject, next);
    ExpectInputError([&] { c.Load(saved, [&](const Json&) { return Spec(subgoal); }); }, {"slots"});
  }
}

TEST_F(ExecutorTest, SymmetricWarmStartGivesPacmanTheControllerHandOff) {
  EpisodeSpec spec = Spec();
  const expert::ExpertPath& path = spec.record->path;
  // A spawn two steps into a run of the same expert action.
  const agent::PacmanDecisions d = agent::SplitPacman(path.actions, 5);
  int spawn = -1;
  for (size_t k = 0; k + 1 < d.plan_pose.size() && spawn < 0; ++k)
    if (d.plan_action[k] != sim::kStop && d.plan_pose[k + 1] - d.plan_pose[k] >= 3 && d.plan_pose[k] > 0)
      spawn = d.plan_pose[k] + 2;
  ASSERT_GT(spawn, 0) << "the corridor path has a repeat of at least 3";
  spec.spawn_index = spawn;
  const DecisionBatch sym = FirstDecision("pacman", spec, WarmStart::kSymmetric);
  EXPECT_EQ(sym.model, DecisionBatch::Model::kController);
  EXPECT_EQ(sym.action_index, std::vector<int>{0});
  EXPECT_EQ(sym.prev[0].item<int64_t>(), path.actions[spawn - 1]) << "repeats the expert's action";
  EXPECT_GT(sym.hidden.abs().sum().item<double>(), 0) << "the planner was teacher-forced";
  const DecisionBatch hint = FirstDecision("pacman", spec, WarmStart::kSubgoalHint);
  EXPECT_EQ(hint.model, DecisionBatch::Model::kPlanner);
  EXPECT_GT(hint.hidden.abs().sum().item<double>(), 0);
}

TEST_F(ExecutorTest, RandomAgentIsDeterministicGivenTheSeed) {
  ExecutorConfig cfg;
  const std::vector<EpisodeSpec> specs(5, Spec());
  const auto a = RunEpisodes({"random", bundle_}, specs, nullptr, fx_.get(), cfg);
  const auto b = RunEpisodes({"random", bundle_}, specs, nullptr, fx_.get(), cfg);
  cfg.seed = 2;
  const auto c = RunEpisodes({"random", bundle_}, specs, nullptr, fx_.get(), cfg);
  bool differs = false;
  for (size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(a[i].ToJson(), b[i].ToJson());
    differs |= a[i].actions != c[i].actions;
  }
  EXPECT_TRUE(differs) << "another seed should give other episodes";
  // Episodes of one batch draw from their own streams.
  EXPECT_NE(a[0].actions, a[1].actions);
}

TEST_F(ExecutorTest, EpisodeRenderWritesMapFramesAndSheet) {
  Trace t = RunEpisodes({"oracle", bundle_}, {Spec()}, nullptr, fx_.get(), ExecutorConfig())[0];
  t.subgoals = {{expert::FindObjectId(sim::ObjectTypeId("refrigerator")), 0,
                 static_cast<int>(t.actions.size())}};
  EXPECT_EQ(SubgoalAt(t, 0), "find-object[refrigerator]");
  const std::string dir = Scratch("episode");
  EpisodeRenderOptions o;
  o.frame_size = 48;
  RenderEpisode(t, data_.houses[0], data_.config.agent, dir, o);
  EXPECT_TRUE(fs::exists(dir + "/map.png"));
  EXPECT_TRUE(fs::exists(dir + "/sheet.png"));
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir + "/frames")) frames += e.is_regular_file();
  EXPECT_EQ(frames, static_cast<int>(t.poses.size()));
  const Image f = LoadPng(dir + "/frames/step_0000.png");
  EXPECT_EQ(f.width, 48);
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

namespace nmc::eval {
namespace {

TEST(MetricsTest, OrderedIouPenalisesAnotherOrder) {
  EXPECT_DOUBLE_EQ(OrderedSequenceIou({}, {}), 1);
  EXPECT_DOUBLE_EQ(OrderedSequenceIou({1, 2, 3}, {1, 2, 3}), 1);
  // Same multiset, reversed: LCS 1 of 3 + 3 - 1.
  EXPECT_DOUBLE_EQ(OrderedSequenceIou({1, 2, 3}, {3, 2, 1}), 0.2);
  EXPECT_DOUBLE_EQ(SequenceIou({1, 2, 3}, {3, 2, 1}), 1);
  // One missing: LCS 2 of 3 + 2 - 2.
  EXPECT_DOUBLE_EQ(OrderedSequenceIou({1, 2, 3}, {1, 3}), 2.0 / 3);
}

Json HandRow(const std::vector<int>& questions, const std::vector<double>& dT,
             const std::vector<int>& correct) {
  EpisodeColumn c;
  c.question = questions;
  for (size_t i = 0; i < dT.size(); ++i) {
    EpisodeMetrics m;
    m.dT = dT[i];
    m.correct = correct[i];
    c.metrics.push_back(m);
  }
  Json col = Average(c.metrics).ToJson();
  col["ci95"] = MetricIntervals(c);
  col["episodes"] = EpisodeColumnToJson(c);
  return {{"T-30", col}};
}

TEST(MetricsTest, PairedComparisonMatchesEpisodesByQuestion) {
  // b's episodes are in another order and one question only a has; a is
  // 1 m closer on every shared question and right on one more of them.
  const Json a = HandRow({1, 2, 3, 4}, {1, 2, 3, 9}, {1, 1, 0, 0});
  const Json b = HandRow({3, 2, 1}, {4, 3, 2}, {0, 1, 0});
  const Json cmp = PairedComparison(JsonReader(a, "a"), JsonReader(b, "b"));
  const Json& c = cmp["T-30"];
  EXPECT_EQ(c["pairs"].get<int>(), 3);
  EXPECT_DOUBLE_EQ(c["dT"]["mean"].get<double>(), -1);
  EXPECT_DOUBLE_EQ(c["dT"]["lo"].get<double>(), -1);
  EXPECT_DOUBLE_EQ(c["dT"]["hi"].get<double>(), -1);
  EXPECT_DOUBLE_EQ(c["dT"]["p_not_above"].get<double>(), 1);
  EXPECT_NEAR(c["accuracy"]["mean"].get<double>(), 100.0 / 3, 1e-9);
  // The per-episode values survive the JSON round trip.
  const EpisodeColumn back = EpisodeColumnFromJson(JsonReader(a["T-30"]["episodes"], "a"));
  EXPECT_EQ(back.question, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(back.metrics[3].dT, 9);
  EXPECT_TRUE(back.metrics[0].correct);
  // Rows without per-episode values, or with none shared, are input errors.
  Json bare = a;
  bare["T-30"].erase("episodes");
  EXPECT_THROW(PairedComparison(JsonReader(bare, "a"), JsonReader(b, "b")), InputError);
  const Json other = HandRow({7}, {1}, {1});
  EXPECT_THROW(PairedComparison(JsonReader(a, "a"), JsonReader(other, "c")), InputError);
}

// The demo page's flags: stuck, the action cap, an answer away from the
// target.
TEST(DemoTest, EpisodeFlagsSayWhatWentWrong) {
  Trace t;
  t.poses.assign(1, {1, 1, 0});
  for (int i = 0; i < 25; ++i) t.poses.push_back({1, 1, i % 40});  // turning in place
  t.poses.push_back({1.5, 1, 0});
  t.stopped = false;
  t.answer = "red";
  t.truth = "blue";
  EpisodeMetrics m;
  m.reached_room = false;
  const std::vector<std::string> f = EpisodeFlags(t, m, true);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0], "stuck (25 actions without moving)");
  EXPECT_EQ(f[1], "hit the action cap");
  t.stopped = true;
  EXPECT_EQ(EpisodeFlags(t, m, true).back(), "answered away from the target");
  // A right answer is not stuck; from outside the target's room it is lucky.
  t.truth = "red";
  EXPECT_EQ(EpisodeFlags(t, m, true), (std::vector<std::string>{"lucky: right from outside the target's room"}));
  m.reached_room = true;
  EXPECT_TRUE(EpisodeFlags(t, m, true).empty());
  t.truth = "blue";
  t.poses.resize(5);
  EXPECT_TRUE(EpisodeFlags(t, m, true).empty());
  m.reached_room = false;
  EXPECT_TRUE(EpisodeFlags(t, m, false).empty());  // a typed question: no target
}

// The map legend names each subgoal once, and a subgoal called again keeps
// its colour.
TEST(DemoTest, MapLegendNamesEachSubgoalOnce) {
  Trace t;
  const int exit_room = expert::kExitRoomId;
  const int answer = expert::kAnswerId;
  t.subgoals = {{exit_room, 0, 3}, {answer, 3, 3}, {exit_room, 3, 6}};
  std::vector<std::string> labels;
  EXPECT_EQ(SubgoalColours(t, &labels), (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(labels, (std::vector<std::string>{expert::SubgoalName(exit_room), expert::SubgoalName(answer)}));
}

// Labels wrap instead of running off the image.
TEST(DemoTest, WrapTextKeepsEveryLineWithinTheWidth) {
  for (const std::string& s : {std::string("find-object[coffee_machine]"),
                               std::string("what room is the dressing table located in?"),
                               std::string("x")}) {
    const std::vector<std::string> lines = WrapText(s, 1, 60);
    std::string joined;
    for (const std::string& l : lines) {
      int w = 0, h = 0;
      TextSize(l, 1, &w, &h);
      EXPECT_LE(w, 60) << l;
      joined += l;
    }
    std::string compact = s;
    compact.erase(std::remove(compact.begin(), compact.end(), ' '), compact.end());
    joined.erase(std::remove(joined.begin(), joined.end(), ' '), joined.end());
    EXPECT_EQ(joined, compact) << "nothing dropped";
  }
}

// Rows record their dataset and split; rows of another dataset or split do
// not pair, and a table is read and checked before a run adds to it (a
// table of {"rows": 5} fails before any episode runs).
TEST(MetricsTest, RowsOfOtherDatasetsOrSplitsNeitherPairNorMerge) {
  Json a = HandRow({1, 2}, {1, 2}, {1, 0});
  Json b = HandRow({1, 2}, {2, 3}, {0, 0});
  a["dataset"] = b["dataset"] = "abc";
  a["split"] = b["split"] = "test";
  EXPECT_NO_THROW(PairedComparison(JsonReader(a, "a"), JsonReader(b, "b")));
  Json val = b;
  val["split"] = "val";
  ExpectInputError([&] { PairedComparison(JsonReader(a, "a"), JsonReader(val, "b")); },
                   {"split", "do not pair"});
  Json other = b;
  other["dataset"] = "def";
  ExpectInputError([&] { PairedComparison(JsonReader(a, "a"), JsonReader(other, "b")); },
                   {"dataset"});
  const std::string dir = Scratch("table_merge");
  EXPECT_EQ(task::LoadTableToMerge(dir + "/none.json", "abc", "test"), Json::object());
  SaveJsonFile(dir + "/t.json", {{"rows", {{"NMC", a}, {"PACMAN", b}}}});
  EXPECT_NO_THROW(task::LoadTableToMerge(dir + "/t.json", "abc", "test"));
  ExpectInputError([&] { task::LoadTableToMerge(dir + "/t.json", "def", "test"); },
                   {"t.json", "rows.NMC", "dataset abc"});
  ExpectInputError([&] { task::LoadTableToMerge(dir + "/t.json", "abc", "val"); }, {"split"});
  SaveJsonFile(dir + "/five.json", {{"rows", 5}});
  ExpectInputError([&] { task::LoadTableToMerge(dir + "/five.json", "abc", "test"); },
                   {"five.json", "rows"});
  Json unrecorded = a;
  unrecorded.erase("dataset");
  SaveJsonFile(dir + "/old.json", {{"rows", {{"NMC", unrecorded}}}});
  ExpectInputError([&] { task::LoadTableToMerge(dir + "/old.json", "abc", "test"); },
                   {"unrecorded dataset"});
}

}  // namespace
}  // namespace nmc::eval
