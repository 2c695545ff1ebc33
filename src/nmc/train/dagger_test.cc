// DAgger (train/dagger.h): the expert's labels from states off its own
// path (a sub-policy after overshooting, the master after a wrong turn,
// PACMAN's planner and controller facing the wrong way in a corridor), the
// beta schedule, the aggregate keeping every earlier round's data, a tiny
// run on the in-memory corridor that lifts a cloned find-object policy's
// success from random poses and headings in the corridor (states its
// expert paths, all walking east, never show), and tiny PACMAN and master
// runs.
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
#include "nmc/sim/test_houses.h"
#include "nmc/task/teacher.h"
#include "nmc/eqa/build.h"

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
  DaggerConfig greedy, lookahead, planner;
  greedy.teacher = "greedy";
  lookahead.teacher = "lookahead";
  planner.teacher = "planner";
  const LabelledPath p = LabelSubgoalTrace(greedy, *target, tr, 0);
  const LabelledPath l = LabelSubgoalTrace(lookahead, *target, tr, 0);
  const LabelledPath a = LabelSubgoalTrace(planner, *target, tr, 0, d.config.planner);
  ASSERT_EQ(p.poses.size(), acts.size() + 1);
  EXPECT_EQ(p.task, expert::Task::kFindObject);
  EXPECT_EQ(p.prev[0], nn::kStartAction);
  for (size_t i = 1; i < p.prev.size(); ++i) EXPECT_EQ(p.prev[i], acts[i - 1]) << i;
  {  // A forward marked blocked: the token a sense_blocked policy was given.
    task::Trace blocked = tr;
    blocked.collisions = {static_cast<int>(acts.size()) - 1};
    nn::PolicyConfig sensing;
    sensing.sense_blocked = true;
    const LabelledPath s = LabelSubgoalTrace(greedy, *target, blocked, 0, {}, sensing);
    const LabelledPath n = LabelSubgoalTrace(greedy, *target, blocked, 0);
    EXPECT_EQ(s.prev.back(), nn::kBlockedForward);
    EXPECT_EQ(n.prev.back(), sim::kForward);
    EXPECT_EQ(s.prev[s.prev.size() - 2], sim::kForward);
    EXPECT_EQ(s.labels, p.labels);
  }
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
  // So does the planner, and from the last pose its plan, replayed, ends
  // where stopping succeeds in no more actions than the walk away took
  // back (turning round costs as much as turning away did).
  EXPECT_EQ(a.labels[0], sim::kStop);
  EXPECT_TRUE(a.labels.back() == sim::kTurnLeft || a.labels.back() == sim::kTurnRight) << a.labels.back();
  for (size_t i = 0; i < a.poses.size(); ++i) {
    if (a.labels[i] == sim::kStop) {
      EXPECT_TRUE(target->Success(a.poses[i])) << i;
    }
  }
  expert::ExpertPath back;
  ASSERT_TRUE(task::PlanToSubgoal(*target, d.config.planner, tr.poses.back(), &back));
  EXPECT_TRUE(expert::ReplayMatches(target->nav(), back));
  EXPECT_TRUE(target->Success(back.poses.back()));
  EXPECT_LE(back.size() - 1, static_cast<int>(acts.size()));
  EXPECT_EQ(back.actions.front(), a.labels.back());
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


// A question about a fridge in TwoRooms' kitchen (room 1), asked from the
// living room (room 0): the living room has one door, so the plan is
// exit-room, find-object[refrigerator], answer.
eqa::Dataset KitchenDataset() {
  eqa::Dataset d = agent::testing::FridgeDataset(sim::testing::TwoRooms(), 1, 7.55, 1.5);
  const sim::House& h = d.houses[0];
  const env::HouseWorld world(h, d.config.agent);
  Rng rng(5);
  const eqa::Question q = agent::testing::FridgeQuestion(d, -1);
  eqa::QuestionRecord r;
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (!eqa::ComputeExpert(world, q, d.config, &rng, &r)) continue;
    if (h.RoomAt(r.path.poses[0].x, r.path.poses[0].z) == 0) break;  // spawned in the living room
  }
  d.questions.push_back(std::move(r));
  return d;
}

TEST(DaggerTest, MasterLabelAfterAWrongTurnIsTheLiftedPlansFirstSubgoal) {
  const eqa::Dataset d = KitchenDataset();
  const eqa::QuestionRecord& r = d.questions[0];
  const sim::House& h = d.houses[0];
  ASSERT_EQ(h.RoomAt(r.path.poses[0].x, r.path.poses[0].z), 0) << "the expert starts in the living room";
  ASSERT_EQ(r.plan.Subgoals(),
            (std::vector<int>{expert::kExitRoomId, expert::FindObjectId(h.objects[0].type), expert::kAnswerId}));
  const env::HouseWorld world(h, d.config.agent);
  const task::QuestionGoal goal(world.nav(), r, false);
  const expert::PlannerConfig& pc = d.config.planner;
  const int find_fridge = expert::FindObjectId(h.objects[0].type);
  // On the expert's path: its own plan's subgoals.
  EXPECT_EQ(task::MasterExpertSubgoal(goal, pc, r.path.poses[0]), expert::kExitRoomId);
  EXPECT_EQ(task::MasterExpertSubgoal(goal, pc, r.path.poses[r.plan.steps[1].start]), find_fridge);
  EXPECT_EQ(task::MasterExpertSubgoal(goal, pc, r.path.poses.back()), expert::kAnswerId);
  // Where find-object stops (near the fridge, whichever way it faces), the
  // master answers; PACMAN's goal also asks to face it.
  const sim::Pose end = r.path.poses.back();
  const sim::Pose away{end.x, end.z, (end.heading + d.config.agent.num_headings / 2) % d.config.agent.num_headings};
  EXPECT_EQ(task::MasterExpertSubgoal(goal, pc, away), expert::kAnswerId);
  EXPECT_FALSE(task::QuestionGoal(world.nav(), r, true).Reached(away));
  // A wrong turn: through the door into the kitchen, then back into the
  // living room's far corner. Back there the expert says exit-room again;
  // anywhere in the kitchen, find the fridge.
  EXPECT_EQ(task::MasterExpertSubgoal(goal, pc, {0.5, 2.5, 0}), expert::kExitRoomId);
  EXPECT_EQ(task::MasterExpertSubgoal(goal, pc, {4.6, 0.4, 0}), find_fridge);
  // Labelled as an episode: the master's decisions keep their own history
  // (prev), and the context is the plan steps before the spawn.
  task::Trace tr;
  tr.poses = {r.path.poses[r.plan.steps[1].start], {0.5, 2.5, 0}};
  tr.actions = {sim::kForward};
  const std::vector<TakenDecision> taken = {
      {agent::DecisionBatch::Model::kMaster, 0, expert::kExitRoomId, expert::kAnswerId},
      {agent::DecisionBatch::Model::kMaster, 1, expert::kAnswerId, find_fridge}};
  LabelledPath p;
  const int spawn = r.plan.steps[1].start;
  ASSERT_TRUE(LabelEqaEpisode(BcModel::kMaster, goal, tr, taken, 0, spawn, 5, pc, &p));
  EXPECT_EQ(p.labels, (std::vector<int>{find_fridge, expert::kExitRoomId}));
  EXPECT_EQ(p.prev, (std::vector<int>{expert::kExitRoomId, expert::kAnswerId}));
  const DaggerContext c = ContextOf(BcModel::kMaster, r, spawn, 5);
  EXPECT_EQ(c.targets, (std::vector<int>{expert::kExitRoomId})) << "the step before the spawn's";
  EXPECT_EQ(c.prev, (std::vector<int>{nn::kStartSubgoal}));
  EXPECT_EQ(FeaturePoses(BcModel::kMaster, d, p, 5).size(), 3u) << "one context pose, two of its own";
  const LabelledPath q = LabelledPath::FromJson(JsonReader(p.ToJson(), "path"));
  EXPECT_EQ(q.at, p.at);
  EXPECT_EQ(q.spawn_index, spawn);
  // A find-object[fridge] call that stopped in the kitchen, off the fridge:
  // the planner says find the fridge again; answer_after_find_object says
  // answer, but only after find-object and only in the target's room.
  task::Trace miss;
  miss.poses = {{4.6, 0.4, 0}, {4.6, 0.4, 0}, {0.5, 2.5, 0}};
  miss.actions = {sim::kTurnLeft, sim::kForward};
  ASSERT_EQ(h.RoomAt(4.6, 0.4), r.question.target_room);
  ASSERT_NE(h.RoomAt(0.5, 2.5), r.question.target_room);
  const std::vector<TakenDecision> after = {
      {agent::DecisionBatch::Model::kMaster, 0, find_fridge, expert::kAnswerId},
      {agent::DecisionBatch::Model::kMaster, 1, expert::kExitRoomId, find_fridge},
      {agent::DecisionBatch::Model::kMaster, 2, find_fridge, expert::kAnswerId}};
  ASSERT_TRUE(LabelEqaEpisode(BcModel::kMaster, goal, miss, after, 0, spawn, 5, pc, &p));
  EXPECT_EQ(p.labels, (std::vector<int>{find_fridge, find_fridge, expert::kExitRoomId}));
  ASSERT_TRUE(LabelEqaEpisode(BcModel::kMaster, goal, miss, after, 0, spawn, 5, pc, &p, true));
  EXPECT_EQ(p.labels, (std::vector<int>{expert::kAnswerId, find_fridge, expert::kExitRoomId}));
}

TEST(DaggerTest, PacmanLabelsFacingTheWrongWayInTheCorridor) {
  const eqa::Dataset d = CorridorDataset(1);
  const eqa::QuestionRecord& r = d.questions[0];
  const env::HouseWorld world(d.houses[0], d.config.agent);
  const task::QuestionGoal goal(world.nav(), r, true);
  const expert::PlannerConfig& pc = d.config.planner;
  const int nh = d.config.agent.num_headings;
  const sim::Pose start = r.path.poses[0];
  ASSERT_LT(start.x, 5.0) << "the expert walks east down the corridor";
  // The goal: near the fridge, facing it.
  const sim::Pose end = r.path.poses.back();
  EXPECT_TRUE(goal.Reached(end)) << "the expert's path ends where the question can be answered";
  EXPECT_FALSE(goal.Reached({end.x, end.z, sim::NearestHeading(-1, 0, nh)})) << "facing away";
  EXPECT_FALSE(goal.Reached({start.x, 0.6, end.heading})) << "too far";
  const sim::Pose east{start.x, 0.6, sim::NearestHeading(1, 0, nh)};
  const sim::Pose west{start.x, 0.6, sim::NearestHeading(-1, 0, nh)};
  // Trace: facing west, two forward moves (away from the fridge), then the
  // agent's own episode is labelled as PACMAN made its decisions.
  task::Trace tr;
  tr.poses.push_back(west);
  for (int i = 0; i < 2; ++i) {
    tr.actions.push_back(sim::kForward);
    tr.poses.push_back(world.nav().Step(tr.poses.back(), sim::kForward).pose);
  }
  tr.poses.push_back(east);  // (a jump, to label a pose facing the fridge)
  tr.actions.push_back(sim::kTurnLeft);
  using M = agent::DecisionBatch::Model;
  const std::vector<TakenDecision> taken = {
      {M::kPlanner, 0, nn::kStartAction, sim::kForward},
      {M::kController, 1, sim::kForward, nn::kControllerContinue},
      {M::kController, 2, sim::kForward, nn::kControllerStop},
      {M::kPlanner, 2, sim::kForward, sim::kTurnLeft},
      {M::kController, 3, sim::kForward, nn::kControllerStop}};
  LabelledPath p;
  ASSERT_TRUE(LabelEqaEpisode(BcModel::kPacman, goal, tr, taken, 0, 0, 5, pc, &p));
  ASSERT_EQ(p.labels.size(), 2u);
  EXPECT_TRUE(p.labels[0] == sim::kTurnLeft || p.labels[0] == sim::kTurnRight)
      << "facing west the planner turns round";
  EXPECT_EQ(p.prev, (std::vector<int>{nn::kStartAction, sim::kForward}));
  EXPECT_EQ(p.ctrl_labels[0], nn::kControllerStop) << "walking west: do not repeat forward";
  EXPECT_EQ(p.ctrl_labels[2], nn::kControllerContinue) << "facing the fridge: go on forward";
  EXPECT_EQ(p.ctrl_parent, (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(p.poses.size(), 4u) << "the decisions at trace pose 2 share a row";
  EXPECT_EQ(p.at, (std::vector<int>{0, 2}));
  EXPECT_EQ(p.ctrl_at, (std::vector<int>{1, 2, 3}));
  // On the expert's own path the planner teacher takes the expert's
  // actions but for ties between equally short paths.
  task::PlanFollower f([&](const sim::Pose& x, expert::ExpertPath* path) { return goal.Plan(x, pc, path); });
  int same = 0;
  for (size_t k = 0; k < r.path.poses.size(); ++k) same += f.Action(r.path.poses[k]) == r.path.actions[k];
  EXPECT_GE(same, static_cast<int>(0.8 * r.path.poses.size()));
  EXPECT_LE(f.searches(), static_cast<int64_t>(r.path.poses.size() / 2)) << "the plan is reused along it";
  // The aggregate: PACMAN's sequence with its context and controller rows.
  PathFeatures pf;
  pf.records.push_back(&r);
  pf.offset.push_back(0);
  pf.features = torch::zeros({static_cast<int64_t>(r.path.poses.size()), 1});
  agent::EncodeQuestions(d.vocab, {r.question.text}, &pf.tokens, &pf.lengths);
  std::vector<agent::DecisionSequence> seqs;
  p.spawn_index = 12;
  const DaggerContext c = ContextOf(BcModel::kPacman, r, 12, 5);
  ASSERT_FALSE(c.targets.empty());
  const int nc = static_cast<int>(c.targets.size());
  for (int& parent : p.ctrl_parent) parent += nc;
  const int64_t rows = static_cast<int64_t>(FeaturePoses(BcModel::kPacman, d, p, 5).size());
  EXPECT_EQ(rows, nc + 4);
  AppendLabelledPaths({p}, torch::ones({rows, 1}), d, &pf, &seqs, BcModel::kPacman, 5);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_EQ(seqs[0].first_trained, nc);
  EXPECT_EQ(seqs[0].poses.size(), static_cast<size_t>(nc + 2));
  EXPECT_EQ(seqs[0].pacman.ctrl_pose, (std::vector<int>{nc + 1, nc + 2, nc + 3}));
  EXPECT_EQ(seqs[0].pacman.ctrl_parent[2], nc + 1);
}

TEST(DaggerTest, TinyPacmanAndMasterRunsLabelTheirOwnDecisions) {
  torch::set_num_threads(nn::testing::TorchThreads());
  torch::manual_seed(4);
  const eqa::Dataset d = CorridorDataset(6);
  nn::MultitaskCnn cnn = CalibratedCnn(d);
  const std::string dir = Scratch("eqa");
  BcConfig bc;
  bc.policy = agent::testing::SmallPolicy(cnn->feature_dim());
  bc.epochs = 3;
  bc.threads = nn::testing::TorchThreads();
  bc.checkpoint_every = 1000;
  for (BcModel m : {BcModel::kPacman, BcModel::kMaster, BcModel::kSubPolicies})
    TrainBc(d, cnn, m, bc, dir + "/" + agent::PolicyKindName(m) + ".ckpt", false, false);
  DaggerConfig c;
  c.bc = bc;
  c.iterations = 2;
  c.epochs_per_iteration = 2;
  for (BcModel m : {BcModel::kPacman, BcModel::kMaster}) {
    const std::string name = agent::PolicyKindName(m);
    const std::string out = dir + "/dagger_" + name + ".ckpt";
    const DaggerReport r = TrainDagger(d, cnn, c, dir + "/" + name + ".ckpt", out, false, false, "", m,
                                       m == BcModel::kMaster ? dir + "/subpolicies.ckpt" : "");
    ASSERT_EQ(r.rounds.size(), 3u) << name;
    EXPECT_GT(r.rounds[0].agreement, 0.5) << name << ": the planner agrees with the expert paths";
    for (size_t i = 1; i < r.rounds.size(); ++i) {
      EXPECT_EQ(r.rounds[i].episodes, 18) << name << ": 6 questions x 3 spawns";
      EXPECT_GT(r.rounds[i].env_steps, 0) << name;
      EXPECT_GT(r.rounds[i].decisions, 0) << name;
      EXPECT_GT(r.rounds[i].aggregate, r.rounds[i - 1].aggregate) << name;
      EXPECT_GE(r.rounds[i].agreement, 0.0);
      EXPECT_LE(r.rounds[i].agreement, 1.0);
    }
    agent::PolicyBundle b;
    agent::LoadPolicy(out, m, &b);  // the kept round loads as its kind
    // The labelled paths resume exactly: the same rounds.
    const DaggerReport again = TrainDagger(d, cnn, c, dir + "/" + name + ".ckpt", out, true, false, "", m,
                                           m == BcModel::kMaster ? dir + "/subpolicies.ckpt" : "");
    EXPECT_FALSE(again.trained);
    EXPECT_EQ(again.rounds.size(), 3u);
  }
  // The master needs its sub-policies.
  nn::testing::ExpectInputError(
      [&] { TrainDagger(d, cnn, c, dir + "/master.ckpt", dir + "/m2.ckpt", false, false, "", BcModel::kMaster); },
      {"--subpolicies"});
}

}  // namespace
}  // namespace nmc::train
