// An episode's trace: where the agent went, what it did under which
// subgoal, and what it answered. Saved as JSON so an episode can be drawn
// (nmc episode render) or re-scored later.
#ifndef NMC_TASK_TRACE_H_
#define NMC_TASK_TRACE_H_

#include <string>
#include <utility>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/sim/agent.h"

namespace nmc::task {

inline constexpr int kTraceFormatVersion = 1;

// The actions [start, end) of a trace taken under one subgoal (an empty
// span: the sub-policy stopped at once).
struct SubgoalSpan {
  int subgoal = 0;
  int start = 0;
  int end = 0;
};

struct Trace {
  std::string agent;        // "nmc", "pacman", "random", "oracle"
  int question_id = -1;
  std::string house;        // House::name
  std::string question;     // text
  std::string truth;        // the true answer
  int k = 0;                // T-k spawn (0: not a T-k episode)
  int spawn_index = 0;      // pose index on the expert path it started at
  int subgoal = -1;         // sub-policy episodes: the subgoal run; else -1
  // poses[0] is the spawn; poses[i + 1] follows actions[i] (forward, left
  // or right: a stop ends the episode or a subgoal and is not listed).
  std::vector<sim::Pose> poses;
  std::vector<int> actions;
  std::vector<int> collisions;        // action indices whose forward move was blocked
  std::vector<SubgoalSpan> subgoals;  // NMC: in order
  bool stopped = false;               // ended by the agent (stop / answer)
  // The task layer's rewards: one per action, plus one for the final stop
  // of a stopped sub-policy episode (task/subgoal_task.h, eqa_task.h).
  std::vector<double> rewards;
  bool success = false;  // sub-policy episodes: the task's success (Table 2)
  std::vector<sim::Pose> answer_poses;  // the frames the VQA model saw
  std::string answer;                   // the VQA model's top answer
  double truth_rank = 0;                // 1 = the top answer is right
  std::vector<std::pair<std::string, double>> top_answers;  // with probabilities

  Json ToJson() const;
  // Throws InputError naming `source` and the field of the first problem.
  static Trace FromJson(const JsonReader& r);
};

// Writes traces as {"format": "nmc-traces", "version": 1, "dataset":
// checksum, "traces": [...]} atomically; `dataset` is the checksum of the
// dataset they ran on (eqa::Dataset::checksum; omitted when empty).
// LoadTraces reads that file back and sets *dataset (empty for files
// written before traces recorded it).
void SaveTraces(const std::string& path, const std::vector<Trace>& traces,
                const std::string& dataset = "");
std::vector<Trace> LoadTraces(const std::string& path, std::string* dataset = nullptr);
// The same from a file's text; errors name `source`.
std::vector<Trace> ParseTraces(const std::string& text, const std::string& source,
                               std::string* dataset = nullptr);

}  // namespace nmc::task

#endif  // NMC_TASK_TRACE_H_
