// The navigation policies: NMC's master (picks one of the 64 subgoals) and
// its three sub-policies (exit-room, find-room, find-object; primitive
// actions), and EQA's flat PACMAN (planner GRU + controller MLP). Every
// policy also outputs a value, for the actor-critic fine-tuning to come.
//
// Every recurrent model has one sequence Forward (batch-first, used by
// behaviour cloning over whole trajectories); the executors call the same
// Forward with one time step and carry the hidden state themselves.
#ifndef NMC_NN_POLICY_H_
#define NMC_NN_POLICY_H_

#include <torch/torch.h>

#include <string>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/vqa.h"

namespace nmc::nn {

// Action and subgoal vocabularies the models see.
inline constexpr int kNumActions = 4;        // forward, left, right, stop
inline constexpr int kStartAction = 4;       // "no previous action" token
// "the previous action was a forward that did not move the agent" (a
// collision): a previous-action token of policies with sense_blocked.
inline constexpr int kBlockedForward = 5;
inline constexpr int kNumSubgoals = 64;      // expert/lifting.h
inline constexpr int kStartSubgoal = 64;     // "no previous subgoal" token
inline constexpr int kNumSubTasks = 3;       // exit-room, find-room, find-object
// Arguments per task: exit-room none (one slot), 12 room types, 50 objects.
inline constexpr int kTaskArguments[kNumSubTasks] = {1, 12, 50};
inline constexpr int kControllerStop = 0;    // controller: return to planner
inline constexpr int kControllerContinue = 1;  // controller: repeat the action

struct PolicyConfig {
  int64_t image_dim = 512;     // CNN feature size (input)
  int image_embed = 128;       // image feature -> this (ReLU); paper: 128
  int action_embed = 32;       // previous-action embedding; paper: 32
  int subgoal_embed = 32;      // master's previous-subgoal embedding; paper: 32
  int argument_embed = 32;     // sub-policy argument embedding
  int hidden = 256;            // every GRU's hidden size; paper: 1024
  int controller_hidden = 256; // PACMAN controller MLP; paper: 256
  QuestionEncoderConfig master_question{100, 64, 128, 2};  // paper: 128
  QuestionEncoderConfig pacman_question{100, 64, 64, 2};   // EQA: 64
  int pacman_max_repeats = 5;  // a planner action is repeated at most this often
  // Dropout on every policy's image layer (image_fc -> ReLU -> dropout), as
  // EQA's cnn_fc_layer (EQA: 0.5). Active in training mode only: behaviour
  // cloning; reinforcement learning runs its policies in eval mode.
  double image_dropout = 0;
  // EQA's PACMAN question transform: question encoding -> Linear -> ReLU ->
  // dropout 0.5 before the planner sees it.
  bool pacman_question_transform = false;
  // The sub-policies' and PACMAN's previous-action input tells a blocked
  // forward (kBlockedForward) from one that moved the agent, so that a
  // policy can feel a collision (beyond the paper: its inputs carry no sign
  // of one).
  bool sense_blocked = false;
};
// The previous-action token a policy of config `c` is given after `action`
// (blocked: it was a forward the walls stopped).
inline int PrevActionToken(const PolicyConfig& c, int action, bool blocked) {
  return c.sense_blocked && blocked ? kBlockedForward : action;
}
// "cpu" (the default above: hidden 256) or "paper" (hidden 1024). Throws
// InputError for another name.
PolicyConfig PolicyPreset(const std::string& name);
const FieldTable<PolicyConfig>& PolicyConfigFields();
Json PolicyConfigToJson(const PolicyConfig& c);
// Missing fields keep their defaults (image_dropout,
// pacman_question_transform and sense_blocked are off there, as in
// checkpoints from before they existed); unknown fields are an error.
PolicyConfig PolicyConfigFromJson(const JsonReader& r);

// One recurrent pass: outputs at every step and the final hidden state.
struct RecurrentOutput {
  torch::Tensor logits;  // [B, T, choices]
  torch::Tensor value;   // [B, T]
  torch::Tensor states;  // [B, T, hidden]: the GRU output at every step
  torch::Tensor hidden;  // [1, B, hidden]: the state after the last step
};

// NMC's master: GRU over [question, image, previous subgoal].
class MasterPolicyImpl : public torch::nn::Module {
 public:
  explicit MasterPolicyImpl(const PolicyConfig& c);
  // tokens [B, L] int64, lengths [B] -> [B, question hidden].
  torch::Tensor EncodeQuestion(const torch::Tensor& tokens, const torch::Tensor& lengths);
  // question [B, Q] (EncodeQuestion), image [B, T, F], prev_subgoal [B, T]
  // int64 (kStartSubgoal before the first); h0 [1, B, H] or undefined
  // (zeros). Logits over the 64 subgoals.
  RecurrentOutput Forward(const torch::Tensor& question, const torch::Tensor& image,
                          const torch::Tensor& prev_subgoal, const torch::Tensor& h0 = {});
  const PolicyConfig& config() const { return config_; }

 private:
  PolicyConfig config_;
  QuestionEncoder question_{nullptr};
  torch::nn::Linear image_fc_{nullptr}, policy_{nullptr}, value_{nullptr};
  torch::nn::Embedding subgoal_embed_{nullptr};
  torch::nn::GRU gru_{nullptr};
};
TORCH_MODULE(MasterPolicy);

// One sub-policy task: GRU over [image, previous action, argument], shared
// by every argument of the task.
class TaskPolicyImpl : public torch::nn::Module {
 public:
  TaskPolicyImpl(const PolicyConfig& c, int num_arguments);
  // image [B, T, F], prev_action [B, T] int64 (kStartAction first;
  // PrevActionToken), argument [B] int64; h0 as MasterPolicy. Logits over
  // the 4 actions.
  RecurrentOutput Forward(const torch::Tensor& image, const torch::Tensor& prev_action,
                          const torch::Tensor& argument, const torch::Tensor& h0 = {});
  int num_arguments() const { return num_arguments_; }

 private:
  int num_arguments_;
  double image_dropout_;
  torch::nn::Linear image_fc_{nullptr}, policy_{nullptr}, value_{nullptr};
  torch::nn::Embedding action_embed_{nullptr}, argument_embed_{nullptr};
  torch::nn::GRU gru_{nullptr};
};
TORCH_MODULE(TaskPolicy);

// The three sub-policies in one module (one checkpoint).
class SubPoliciesImpl : public torch::nn::Module {
 public:
  explicit SubPoliciesImpl(const PolicyConfig& c);
  // The policy of a sub-policy task (expert::Task other than answer).
  TaskPolicy& task(int t) { return tasks_[t]; }
  TaskPolicy& task(expert::Task t) { return tasks_[static_cast<int>(t)]; }
  const PolicyConfig& config() const { return config_; }

 private:
  PolicyConfig config_;
  TaskPolicy tasks_[kNumSubTasks] = {nullptr, nullptr, nullptr};
};
TORCH_MODULE(SubPolicies);

// EQA's PACMAN: the planner GRU over [image, question, previous action]
// picks an action; the controller MLP over [image, action, planner state]
// decides after each step whether to repeat it.
class PacmanImpl : public torch::nn::Module {
 public:
  explicit PacmanImpl(const PolicyConfig& c);
  torch::Tensor EncodeQuestion(const torch::Tensor& tokens, const torch::Tensor& lengths);
  // question [B, Q], image [B, T, F], prev_action [B, T] int64 at the
  // planner's decisions. Logits over the 4 actions.
  RecurrentOutput Plan(const torch::Tensor& question, const torch::Tensor& image,
                       const torch::Tensor& prev_action, const torch::Tensor& h0 = {});
  // image [..., F], action [...] int64 (the action being repeated),
  // planner_state [..., H] (Plan's states at the decision that chose it).
  // Logits [..., 2] over (kControllerStop, kControllerContinue).
  torch::Tensor Control(const torch::Tensor& image, const torch::Tensor& action,
                        const torch::Tensor& planner_state);
  const PolicyConfig& config() const { return config_; }

 private:
  torch::Tensor Image(const torch::Tensor& image);

  PolicyConfig config_;
  QuestionEncoder question_{nullptr};
  torch::nn::Linear image_fc_{nullptr}, policy_{nullptr}, value_{nullptr};
  torch::nn::Linear control_fc_{nullptr}, control_out_{nullptr};
  torch::nn::Linear question_fc_{nullptr};  // pacman_question_transform
  torch::nn::Embedding action_embed_{nullptr};
  torch::nn::GRU gru_{nullptr};
};
TORCH_MODULE(Pacman);

}  // namespace nmc::nn

#endif  // NMC_NN_POLICY_H_
