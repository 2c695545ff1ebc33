// The episode sets agents are run on: EQA episodes from the questions'
// T-k spawns (Table 1) and sub-policy episodes, one per plan step (Fig. 3),
// from the expert's step or from a random pose in the room the subgoal is
// called in (the paper's protocol).
#ifndef NMC_AGENT_EPISODES_H_
#define NMC_AGENT_EPISODES_H_

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "nmc/env/worlds.h"
#include "nmc/eqa/dataset.h"
#include "nmc/expert/lifting.h"
#include "nmc/task/eqa_task.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/task/metrics.h"
#include "nmc/task/task_env.h"
#include "nmc/task/trace.h"

namespace nmc::agent {

struct EpisodeSpec {
  const eqa::QuestionRecord* record = nullptr;
  const env::HouseWorld* world = nullptr;
  int spawn_index = 0;  // pose index on the expert path to start from
  int k = 0;            // T-k label for reports (0: none)
  // >= 0: a sub-policy episode: run only this subgoal's sub-policy (NMC),
  // ending when it stops or after subgoal_max_actions; no answering. It is
  // stepped through a task::SubgoalEpisode on `target` (required then).
  int subgoal = -1;
  int plan_step = -1;  // sub-policy episodes: the plan step (oracle: its end)
  std::shared_ptr<const task::SubgoalTarget> target;
  // Sub-policy episodes: start here instead of at path.poses[spawn_index]
  // (random spawns in a suitable room).
  bool use_spawn_pose = false;
  sim::Pose spawn_pose;
  // EQA episodes: the target distance (built per question if null).
  std::shared_ptr<const task::TargetDistance> distance;
};

// Sub-policy episodes: one per plan step (other than answer) of every
// question of `split`, of one task only unless `only_task` is kAnswer (all
// tasks), each with its task-layer target from `cache`. Spawns: kExpert at
// the plan step's first pose on the expert path; kSuitableRoom a random
// free pose (random heading) in the room the subgoal is called in, which is
// a suitable room by construction (find-object[sofa] in the room with the
// sofa, exit-room in a room with one way on), one per plan step, seeded.
std::vector<EpisodeSpec> SubgoalEpisodes(const eqa::Dataset& data, eqa::Split split,
                                         const env::Worlds& worlds, task::TargetCache* cache,
                                         task::SpawnMode spawns = task::SpawnMode::kExpert,
                                         expert::Task only_task = expert::Task::kAnswer,
                                         uint64_t seed = 1);

// EQA episodes of `split` from every stored T-k spawn.
std::vector<EpisodeSpec> EqaEpisodes(const eqa::Dataset& data, eqa::Split split,
                                     const env::Worlds& worlds);

// EQA episodes of `split` from the start of each question's expert path.
std::vector<EpisodeSpec> PathStartEpisodes(const eqa::Dataset& data, eqa::Split split,
                                           const env::Worlds& worlds);

struct TaskSuccess {
  int episodes = 0;
  int successes = 0;
  int stopped = 0;  // ended by the policy's own stop (not the cap)
  double Rate() const { return episodes ? 100.0 * successes / episodes : 0; }
};
// Success per task (indexed by expert::Task: exit-room, find-room,
// find-object) of traces of SubgoalEpisodes, as the task layer judged them
// (trace.success).
std::vector<TaskSuccess> ScoreSubgoals(const eqa::Dataset& data,
                                       const std::vector<EpisodeSpec>& specs,
                                       const std::vector<task::Trace>& traces);

// Metrics of EqaEpisodes traces per k, episode by episode.
std::map<int, task::EpisodeColumn> ScoreEqaEpisodes(const eqa::Dataset& data,
                                              const std::vector<EpisodeSpec>& specs,
                                              const std::vector<task::Trace>& traces);
// The same averaged per k.
std::map<int, task::MetricMeans> ScoreEqa(const eqa::Dataset& data,
                                    const std::vector<EpisodeSpec>& specs,
                                    const std::vector<task::Trace>& traces);

}  // namespace nmc::agent

#endif  // NMC_AGENT_EPISODES_H_
