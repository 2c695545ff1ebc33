// The executor: runs batches of episodes of any registered agent (NMC,
// PACMAN, random, oracle, ...; agent/registry.h), then answers with the
// frozen VQA model. Episodes of a batch are stepped together so that every
// model call and every feature render is one batched call across
// environments. Training (RL rollouts) and evaluation both run agents
// through here, so an episode means one thing everywhere
// (docs/evaluation.md, "The executor").
#ifndef NMC_AGENT_EXECUTOR_H_
#define NMC_AGENT_EXECUTOR_H_

#include <vector>

#include "nmc/agent/agent.h"
#include "nmc/agent/episodes.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/task/trace.h"

namespace nmc::agent {

// Runs every episode of `specs` with `agent` and returns their traces in
// the same order; answers them with `vqa` when it is set. Deterministic
// given the config's seed. `hook`, if set, sees every model decision.
std::vector<task::Trace> RunEpisodes(const LoadedAgent& agent,
                                     const std::vector<EpisodeSpec>& specs, VqaBundle* vqa,
                                     FeatureExtractor* features, const ExecutorConfig& config,
                                     bool progress = false, const DecisionHook& hook = nullptr);

// Fills trace->answer, top_answers and truth_rank from the VQA model over
// the last `vqa.model->config().frames` poses of (expert path before the
// spawn) + trace poses.
void AnswerEpisodes(const std::vector<EpisodeSpec>& specs, VqaBundle& vqa,
                    FeatureExtractor* features, int top_answers,
                    std::vector<task::Trace>* traces);

}  // namespace nmc::agent

#endif  // NMC_AGENT_EXECUTOR_H_
