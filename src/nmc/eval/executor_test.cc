// The executors with rigged policies: control handed back to the master after
// stop and after 50 actions, answers ending episodes, subgoal calls recorded,
// warm starts, persistent rollouts that refill and resume exactly, and the
// episode drawer.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "nmc/agent/calls.h"
#include "nmc/agent/decompose.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/test_fixtures.h"
#include "nmc/core/image.h"
#include "nmc/core/test_files.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/test_datasets.h"
#include "nmc/eval/episode_render.h"
#include "nmc/eval/evaluate.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/policy.h"
#include "nmc/nn/test_util.h"
#include "nmc/sim/test_houses.h"
#include "nmc/task/trace.h"

namespace nmc::eval {
namespace {

namespace fs = std::filesystem;
using namespace nn::testing;
using namespace agent::testing;
using agent::DecisionBatch;
using agent::ExecutorConfig;
using agent::RunEpisodes;
using agent::WarmStart;

std::string Scratch(const std::string& name) {
  return nmc::testing::FreshDir("nmc_eval_test", name);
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

// Refill segments (stop_after_ended): with 3 slots, each call returns once
// 2 episodes have ended, the others going on into the next call; when the
// specs run out every slot empties, and a later call fills them all again,
// the serials going on. The set of episodes is the complete-episode
// rollout's: the same specs, each with its own seed stream, the same traces.
TEST_F(ExecutorTest, PersistentRolloutRefillKeepsTheSetOfEpisodes) {
  ExecutorConfig cfg;
  cfg.sample = true;
  cfg.max_actions = 40;
  cfg.subgoal_max_actions = 15;
  const int find_object = expert::FindObjectId(data_.houses[0].objects[0].type);
  std::vector<EpisodeSpec> specs;
  for (int k = 0; k < 9; ++k) {
    EpisodeSpec s = Spec(find_object);
    s.spawn_index = k * (s.record->path.size() - 1) / 9;
    specs.push_back(s);
  }
  const std::vector<Trace> want = RunEpisodes({"nmc", bundle_}, specs, nullptr, fx_.get(), cfg);
  int64_t limit = 5;  // the first fill: serials 0-4, then every slot empties
  agent::PersistentRollout pr({"nmc", bundle_}, 3, fx_.get(), cfg, DecisionBatch::Model::kSubPolicy,
                              expert::Task::kFindObject, [&](int, int64_t serial) {
                                return serial < limit ? specs[serial] : EpisodeSpec();
                              });
  std::map<int64_t, Trace> got;
  int calls = 0;
  auto run = [&](int stop_after) {
    const auto ended = pr.Segment(std::numeric_limits<int>::max(), nullptr, stop_after);
    ++calls;
    for (const auto& e : ended) EXPECT_TRUE(got.emplace(e.serial, e.trace).second) << e.serial;
    return ended.size();
  };
  EXPECT_GE(run(2), 2u);  // 3 in flight, 2 (or 3 on one tick) end: the call returns
  while (got.size() < 5) run(2);
  for (int i = 0; i < pr.slots(); ++i) EXPECT_FALSE(pr.in_flight(i));
  EXPECT_EQ(pr.next_serial(), 5);
  limit = 9;  // the slots fill again: serials 5, 6, 7, then 8
  while (got.size() < 9) run(2);
  EXPECT_GT(calls, 4);
  ASSERT_EQ(got.size(), specs.size());
  int64_t steps = 0;
  for (const auto& [serial, t] : got) {
    ExpectSameTrace(t, want[serial], "episode " + std::to_string(serial));
    steps += static_cast<int64_t>(t.actions.size()) + t.stopped;
  }
  EXPECT_EQ(pr.env_steps(), steps);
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

// sense_blocked: after a forward the walls stopped, the previous-action
// input is kBlockedForward; after one that moved, the forward itself. A
// policy without it sees a forward either way.
TEST_F(ExecutorTest, BlockedForwardReachesThePreviousActionInput) {
  const int fridge = expert::FindObjectId(sim::ObjectTypeId("refrigerator"));
  ExecutorConfig cfg;
  cfg.warm_start = WarmStart::kNone;
  for (const bool sense : {true, false}) {
    SCOPED_TRACE(sense ? "sense_blocked" : "without it");
    nn::PolicyConfig pc = bundle_.subpolicies->config();
    pc.sense_blocked = sense;
    agent::PolicyBundle b = bundle_;
    b.subpolicies = nn::SubPolicies(pc);
    b.pacman = nn::Pacman(pc);
    Rig(*b.subpolicies, "find_object.policy", sim::kForward);  // presses on into the corridor's end
    Rig(*b.pacman, "policy", sim::kForward);
    Rig(*b.pacman, "control_out", nn::kControllerStop);  // the planner decides every step
    for (const std::string agent : {"nmc", "pacman"}) {
      SCOPED_TRACE(agent);
      std::vector<std::pair<int, int64_t>> seen;  // (actions before, previous-action input)
      EpisodeSpec spec = Spec(agent == "nmc" ? fridge : -1);
      const std::vector<int>& expert = spec.record->path.actions;  // a spawn facing free floor
      spec.spawn_index = static_cast<int>(std::find(expert.begin(), expert.end(), sim::kForward) - expert.begin());
      ASSERT_LT(spec.spawn_index, static_cast<int>(expert.size()));
      const Trace t = RunEpisodes({agent, b}, {spec}, nullptr, fx_.get(), cfg,
                                  false, [&](const DecisionBatch& d) {
                                    if (d.model == DecisionBatch::Model::kMaster ||
                                        d.model == DecisionBatch::Model::kController)
                                      return;
                                    seen.push_back({d.action_index[0], d.prev[0].item<int64_t>()});
                                  })[0];
      ASSERT_FALSE(t.collisions.empty()) << "the corridor's end stops the forwards";
      ASSERT_GT(t.collisions.front(), 0) << "some forwards moved first";
      const std::set<int> blocked(t.collisions.begin(), t.collisions.end());
      int blocked_inputs = 0;
      for (const auto& [before, prev] : seen) {
        if (before == 0) {
          EXPECT_EQ(prev, nn::kStartAction);
          continue;
        }
        const bool was_blocked = blocked.count(before - 1) > 0;
        EXPECT_EQ(prev, sense && was_blocked ? nn::kBlockedForward : sim::kForward) << "after action " << before - 1;
        blocked_inputs += prev == nn::kBlockedForward;
      }
      EXPECT_EQ(blocked_inputs > 0, sense);
    }
  }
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

}  // namespace
}  // namespace nmc::eval
