// The executor: runs batches of episodes of any registered agent (NMC,
// PACMAN, random, oracle, ...; agent/registry.h), then answers with the
// frozen VQA model. Episodes of a batch are stepped together so that every
// model call and every feature render is one batched call across
// environments. Training (RL rollouts) and evaluation both run agents
// through here, so an episode means one thing everywhere
// (docs/evaluation.md, "The executor").
#ifndef NMC_AGENT_EXECUTOR_H_
#define NMC_AGENT_EXECUTOR_H_

#include <functional>
#include <map>
#include <memory>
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

// The navigation of RunEpisodes for specs [begin, end) only, without the
// answers: exactly the traces RunEpisodes gives those episodes when `begin`
// is a multiple of config.batch (the same batches, the same seeds), so
// that ranks running a share of the batches each (eval eqa in a group)
// together give a single process's traces.
std::vector<task::Trace> RunEpisodeRange(const LoadedAgent& agent,
                                         const std::vector<EpisodeSpec>& specs, size_t begin,
                                         size_t end, FeatureExtractor* features,
                                         const ExecutorConfig& config, bool progress = false,
                                         const DecisionHook& hook = nullptr);

// n-step rollouts over persistent environments (docs/training.md, "Rollouts"):
// `slots` episodes run at once. Segment(n) steps them until every slot has
// made n counted decisions (the counted model's rows with a choice; for
// sub-policies of `task` only) and waits at its next one (NMC's master: when
// no subgoal runs); a slot whose episode ends is refilled at once from
// `next`. The RL trainer runs one segment per update, so episodes straddle
// updates. Episode `serial` (0, 1, ... in the order they start) draws its
// actions from DeriveSeed(config.seed, serial), as RunEpisodes' episode
// `serial` does. The agent must implement Agent::Start (and SaveEpisode /
// LoadEpisode for Save / Load).
class PersistentRollout {
 public:
  // The episode to start as number `serial` in `slot`; a spec without a
  // record leaves the slot empty from then on.
  using NextSpec = std::function<EpisodeSpec(int slot, int64_t serial)>;
  PersistentRollout(const LoadedAgent& agent, int slots, FeatureExtractor* features,
                    const ExecutorConfig& config, DecisionBatch::Model counted,
                    expert::Task task, NextSpec next, DecisionHook hook = nullptr);
  ~PersistentRollout();

  struct Ended {
    int slot = 0;
    int64_t serial = 0;
    EpisodeSpec spec;
    task::Trace trace;
  };
  // Runs one segment of `decisions` counted decisions per slot; returns
  // the episodes that ended in it, answered with `vqa` when it is set.
  // With `stop_after_ended` > 0 the segment also ends at the first tick
  // after which that many episodes have ended (the slots still running go
  // on at the next call, wherever they stand). With `refill` false a slot
  // whose episode ends stays empty (the segment drains). When every slot
  // has emptied (drained, or NextSpec gave no record to each), the next
  // segment fills them all again from NextSpec, the serials going on.
  std::vector<Ended> Segment(int decisions, VqaBundle* vqa, int stop_after_ended = 0,
                             bool refill = true);
  // The serial the next episode to start gets; set it before the first
  // segment to go on from a run whose slots had all emptied.
  int64_t next_serial() const { return next_serial_; }
  void set_next_serial(int64_t s) { next_serial_ = s; }

  int slots() const { return static_cast<int>(specs_.size()); }
  // False for an empty slot (NextSpec gave no record).
  bool in_flight(int slot) const;
  int64_t serial(int slot) const { return serial_[slot]; }
  const EpisodeSpec& spec(int slot) const { return specs_[slot]; }
  const task::Trace& trace(int slot) const;
  // Features [n, F] of the current poses of `slots`.
  torch::Tensor Features(const std::vector<int>& slots);
  // Environment steps taken so far (Rollout::env_steps).
  int64_t env_steps() const;

  // The episodes in flight (and the serial counter) as JSON, and back; a
  // loaded rollout goes on exactly as the saved one would have. The caller
  // writes and reads each spec (what identifies it in its dataset).
  Json Save(const std::function<Json(const EpisodeSpec&)>& save_spec) const;
  void Load(const Json& saved, const std::function<EpisodeSpec(const Json&)>& load_spec);

 private:
  // Starts a rollout of `specs`, slot i's episode being serial
  // first_serial + i.
  void Begin(std::vector<EpisodeSpec> specs, int64_t first_serial = 0);
  // Checks a spec and gives an EQA one its question's target distance.
  void Fill(EpisodeSpec* s);
  // Resets `slot` to NextSpec's next episode, seeded by its serial (the
  // agent's Start is the caller's); false, the slot left empty, when
  // NextSpec gives no record.
  bool StartNext(int slot);
  bool AtDecision(int slot) const;

  LoadedAgent agent_;
  FeatureExtractor* fx_;
  ExecutorConfig cfg_;
  DecisionBatch::Model counted_;
  expert::Task task_;
  NextSpec next_;
  DecisionHook user_hook_, hook_;
  std::vector<EpisodeSpec> specs_;
  std::vector<int64_t> serial_;
  std::vector<int> counts_;
  std::vector<bool> empty_;
  std::map<const eqa::QuestionRecord*, std::shared_ptr<const task::TargetDistance>> distances_;
  int64_t next_serial_ = 0;
  std::unique_ptr<Rollout> rollout_;
  std::unique_ptr<Agent> impl_;
};

// Fills trace->answer, top_answers and truth_rank from the VQA model over
// the last `vqa.model->config().frames` poses of (expert path before the
// spawn) + trace poses.
void AnswerEpisodes(const std::vector<EpisodeSpec>& specs, VqaBundle& vqa,
                    FeatureExtractor* features, int top_answers,
                    std::vector<task::Trace>* traces);

}  // namespace nmc::agent

#endif  // NMC_AGENT_EXECUTOR_H_
