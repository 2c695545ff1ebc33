#include "nmc/agent/episodes.h"

#include "nmc/agent/decompose.h"
#include "nmc/core/check.h"
#include "nmc/core/rng.h"
#include "nmc/nn/policy.h"

namespace nmc::agent {

using task::EpisodeColumn;
using task::MetricMeans;
using task::TargetDistance;
using task::Trace;

std::vector<EpisodeSpec> SubgoalEpisodes(const eqa::Dataset& data, eqa::Split split,
                                         const env::Worlds& worlds, task::TargetCache* cache,
                                         task::SpawnMode spawns, expert::Task only_task,
                                         uint64_t seed) {
  std::vector<EpisodeSpec> out;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    const env::HouseWorld& world = worlds.Of(r.question.house);
    for (size_t k = 0; k < r.plan.steps.size(); ++k) {
      const expert::PlanStep& st = r.plan.steps[k];
      if (st.subgoal == expert::kAnswerId) continue;
      if (only_task != expert::Task::kAnswer && expert::SubgoalTask(st.subgoal) != only_task)
        continue;
      EpisodeSpec s;
      s.record = &r;
      s.world = &world;
      s.spawn_index = st.start;
      s.subgoal = st.subgoal;
      s.plan_step = static_cast<int>(k);
      const task::SubgoalGoal goal = task::GoalOfPlanStep(world.house(), r, st);
      s.target = cache->Get(world.nav(), goal);
      if (spawns == task::SpawnMode::kSuitableRoom) {
        Rng rng(DeriveSeed(seed, static_cast<uint64_t>(r.question.id) * 64 + k));
        s.use_spawn_pose = true;
        s.spawn_pose = task::RandomPoseInRoom(world.nav(), goal.start_room, &rng);
      }
      out.push_back(s);
    }
  }
  return out;
}

std::vector<EpisodeSpec> EqaEpisodes(const eqa::Dataset& data, eqa::Split split,
                                     const env::Worlds& worlds) {
  std::vector<EpisodeSpec> out;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    for (const eqa::SpawnPoint& sp : r.spawns) {
      EpisodeSpec s;
      s.record = &r;
      s.world = &worlds.Of(r.question.house);
      s.spawn_index = sp.index;
      s.k = sp.k;
      out.push_back(s);
    }
  }
  return out;
}

std::vector<EpisodeSpec> PathStartEpisodes(const eqa::Dataset& data, eqa::Split split,
                                           const env::Worlds& worlds) {
  std::vector<EpisodeSpec> out;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    EpisodeSpec s;
    s.record = &r;
    s.world = &worlds.Of(r.question.house);
    s.spawn_index = 0;
    out.push_back(s);
  }
  return out;
}

std::vector<TaskSuccess> ScoreSubgoals(const eqa::Dataset& data,
                                       const std::vector<EpisodeSpec>& specs,
                                       const std::vector<Trace>& traces) {
  NMC_CHECK(specs.size() == traces.size());
  std::vector<TaskSuccess> out(nn::kNumSubTasks);
  for (size_t i = 0; i < specs.size(); ++i) {
    const int task = static_cast<int>(SubPolicyOf(specs[i].subgoal).task);
    ++out[task].episodes;
    out[task].stopped += traces[i].stopped;
    out[task].successes += traces[i].success;
  }
  return out;
}

std::map<int, EpisodeColumn> ScoreEqaEpisodes(const eqa::Dataset& data,
                                              const std::vector<EpisodeSpec>& specs,
                                              const std::vector<Trace>& traces) {
  NMC_CHECK(specs.size() == traces.size());
  std::map<int, EpisodeColumn> by_k;
  // Per question id: the spec's own distance where it carries one.
  std::map<int, std::shared_ptr<const TargetDistance>> dist;
  for (size_t i = 0; i < specs.size(); ++i) {
    const eqa::QuestionRecord& r = *specs[i].record;
    auto& d = dist[r.question.id];
    if (!d) d = specs[i].distance ? specs[i].distance
                                  : std::make_shared<const TargetDistance>(specs[i].world->nav(), r);
    EpisodeColumn& c = by_k[specs[i].k];
    c.question.push_back(r.question.id);
    c.metrics.push_back(task::ScoreEpisode(data.HouseOf(r.question), r, *d, traces[i]));
  }
  return by_k;
}

std::map<int, MetricMeans> ScoreEqa(const eqa::Dataset& data,
                                    const std::vector<EpisodeSpec>& specs,
                                    const std::vector<Trace>& traces) {
  std::map<int, MetricMeans> out;
  for (const auto& [k, c] : ScoreEqaEpisodes(data, specs, traces)) out[k] = task::Average(c.metrics);
  return out;
}

}  // namespace nmc::agent
