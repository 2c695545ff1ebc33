// Executors: run batches of episodes of NMC (master + sub-policies),
// PACMAN (planner + controller), a random agent or the oracle (the expert
// path), then answer with the frozen VQA model. Episodes of a batch are
// stepped together so that every model call and every feature render is one
// batched call across environments.
#ifndef NMC_EVAL_EXECUTOR_H_
#define NMC_EVAL_EXECUTOR_H_

#include <string>
#include <vector>

#include "nmc/eqa/dataset.h"
#include "nmc/eval/trace.h"
#include "nmc/train/bc.h"
#include "nmc/train/features.h"
#include "nmc/train/vqa_train.h"

namespace nmc::eval {

enum class AgentKind : int { kNmc = 0, kPacman, kRandom, kOracle };
const char* AgentName(AgentKind a);  // "nmc", "pacman", "random", "oracle"
// Throws InputError naming `field` for an unknown name.
AgentKind ParseAgent(const std::string& name, const std::string& field);

struct EpisodeSpec {
  const eqa::QuestionRecord* record = nullptr;
  const env::HouseWorld* world = nullptr;
  int spawn_index = 0;  // pose index on the expert path to start from
  int k = 0;            // T-k label for reports (0: none)
  // >= 0: a sub-policy episode: run only this subgoal's sub-policy (NMC),
  // ending when it stops or after subgoal_max_actions; no answering.
  int subgoal = -1;
};

struct ExecutorConfig {
  int max_actions = 100;         // per episode (EQA: 100)
  int subgoal_max_actions = 50;  // a sub-policy's cap before the master decides again
  int max_master_steps = 30;     // master decisions per episode
  bool warm_start = true;        // run the recurrent state along the expert path
                                 //   up to the spawn, as EQA does
  bool sample = false;           // sample from the policies instead of argmax
  int batch = 64;                // episodes stepped together
  int top_answers = 5;           // answers (with probabilities) kept in a trace
  uint64_t seed = 1;             // random agent and sampling
};
Json ExecutorConfigToJson(const ExecutorConfig& c);
ExecutorConfig ExecutorConfigFromJson(const JsonReader& r);

// What the agents need: the policies for NMC / PACMAN and the VQA model
// (may be null for sub-policy episodes).
struct Agents {
  train::PolicyBundle* policies = nullptr;
  train::VqaBundle* vqa = nullptr;
};

// Runs every episode of `specs` with `agent` and returns their traces in
// the same order. Deterministic given the config's seed.
std::vector<Trace> RunEpisodes(AgentKind agent, const std::vector<EpisodeSpec>& specs,
                               const Agents& agents, train::FeatureExtractor* features,
                               const ExecutorConfig& config, bool progress = false);

// Fills trace->answer, top_answers and truth_rank from the VQA model over
// the last `vqa.model->config().frames` poses of (expert path before the
// spawn) + trace poses.
void AnswerEpisodes(const std::vector<EpisodeSpec>& specs, train::VqaBundle& vqa,
                    train::FeatureExtractor* features, int top_answers,
                    std::vector<Trace>* traces);

}  // namespace nmc::eval

#endif  // NMC_EVAL_EXECUTOR_H_
