#include "nmc/nn/policy.h"

#include "nmc/core/check.h"

namespace nmc::nn {

namespace {

torch::nn::GRU MakeGru(int64_t input, int64_t hidden) {
  return torch::nn::GRU(torch::nn::GRUOptions(input, hidden).num_layers(1).batch_first(true));
}

// Runs `gru` over `x` [B, T, D] from h0 (zeros if undefined) and applies
// the policy and value heads.
RecurrentOutput RunGru(torch::nn::GRU& gru, torch::nn::Linear& policy, torch::nn::Linear& value,
                       const torch::Tensor& x, const torch::Tensor& h0) {
  RecurrentOutput o;
  auto [states, hidden] = h0.defined() ? gru->forward(x, h0) : gru->forward(x);
  o.states = states;
  o.hidden = hidden;
  o.logits = policy->forward(states);
  o.value = value->forward(states).squeeze(-1);
  return o;
}

// Previous-action tokens: the actions, kStartAction and, with
// sense_blocked, kBlockedForward.
int64_t ActionTokens(const PolicyConfig& c) { return kNumActions + 1 + (c.sense_blocked ? 1 : 0); }

// relu(fc(image)) with the configured dropout in training mode.
torch::Tensor ImageLayer(torch::nn::Linear& fc, const torch::Tensor& image, double dropout,
                         bool training) {
  const torch::Tensor x = torch::relu(fc->forward(image));
  return dropout > 0 ? torch::dropout(x, dropout, training) : x;
}

}  // namespace

PolicyConfig PolicyPreset(const std::string& name) {
  PolicyConfig c;
  if (name == "cpu") return c;
  if (name == "paper") {
    c.hidden = 1024;
    return c;
  }
  ThrowInputError("policy preset", "name", "'" + name + "' is not one of cpu, paper");
}

const FieldTable<QuestionEncoderConfig>& QuestionEncoderConfigFields() {
  using C = QuestionEncoderConfig;
  static const FieldTable<C> t =
      FieldTable<C>("QuestionEncoderConfig", "question encoder setting")
          .Int("vocab_size", &C::vocab_size, 1, kMaxVocab, "words (follows the dataset)")
          .Int("embed_dim", &C::embed_dim, 1, kMaxWidth, "word embedding size")
          .Int("hidden", &C::hidden, 1, kMaxWidth, "LSTM hidden size")
          .Int("layers", &C::layers, 1, 8, "LSTM layers");
  return t;
}

const FieldTable<PolicyConfig>& PolicyConfigFields() {
  using C = PolicyConfig;
  static const FieldTable<C> t =
      FieldTable<C>("PolicyConfig", "policy setting")
          .Int("image_dim", &C::image_dim, 1, kMaxWidth, "CNN feature size (follows the CNN)")
          .Int("image_embed", &C::image_embed, 1, kMaxWidth, "image feature -> this (ReLU); paper: 128")
          .Int("action_embed", &C::action_embed, 1, kMaxWidth, "previous-action embedding; paper: 32")
          .Int("subgoal_embed", &C::subgoal_embed, 1, kMaxWidth,
               "master's previous-subgoal embedding; paper: 32")
          .Int("argument_embed", &C::argument_embed, 1, kMaxWidth, "sub-policy argument embedding")
          .Int("hidden", &C::hidden, 1, kMaxWidth, "every GRU's hidden size; paper: 1024")
          .Int("controller_hidden", &C::controller_hidden, 1, kMaxWidth,
               "PACMAN controller MLP; paper: 256")
          .Section("master_question", &C::master_question, QuestionEncoderConfigFields(),
                   "the master's question encoder (paper: hidden 128)")
          .Section("pacman_question", &C::pacman_question, QuestionEncoderConfigFields(),
                   "PACMAN's question encoder (EQA: hidden 64)")
          .Int("pacman_max_repeats", &C::pacman_max_repeats, 1, 1000,
               "a planner action is repeated at most this often")
          .Real("image_dropout", &C::image_dropout, Range::ClosedOpen(0, 1),
                "dropout on every policy's image layer (EQA: 0.5); training mode only")
          .Bool("pacman_question_transform", &C::pacman_question_transform,
                "EQA's PACMAN question transform: Linear, ReLU, dropout 0.5")
          .Bool("sense_blocked", &C::sense_blocked,
                "sub-policies' and PACMAN's previous action tells a blocked forward from a move");
  return t;
}

Json PolicyConfigToJson(const PolicyConfig& c) { return PolicyConfigFields().ToJson(c); }
// Missing fields take the struct's defaults: image_dropout,
// pacman_question_transform and sense_blocked are off there, as in
// checkpoints from before they existed.
PolicyConfig PolicyConfigFromJson(const JsonReader& r) { return PolicyConfigFields().FromJson(r); }

MasterPolicyImpl::MasterPolicyImpl(const PolicyConfig& c) : config_(c) {
  question_ = register_module("question", QuestionEncoder(c.master_question));
  image_fc_ = register_module("image_fc", torch::nn::Linear(c.image_dim, c.image_embed));
  subgoal_embed_ =
      register_module("subgoal_embed", torch::nn::Embedding(kNumSubgoals + 1, c.subgoal_embed));
  gru_ = register_module(
      "gru", MakeGru(c.master_question.hidden + c.image_embed + c.subgoal_embed, c.hidden));
  policy_ = register_module("policy", torch::nn::Linear(c.hidden, kNumSubgoals));
  value_ = register_module("value", torch::nn::Linear(c.hidden, 1));
}

torch::Tensor MasterPolicyImpl::EncodeQuestion(const torch::Tensor& tokens,
                                               const torch::Tensor& lengths) {
  return question_->Forward(tokens, lengths);
}

RecurrentOutput MasterPolicyImpl::Forward(const torch::Tensor& question,
                                          const torch::Tensor& image,
                                          const torch::Tensor& prev_subgoal,
                                          const torch::Tensor& h0) {
  const int64_t t = image.size(1);
  const torch::Tensor x = torch::cat(
      {question.unsqueeze(1).expand({-1, t, -1}),
       ImageLayer(image_fc_, image, config_.image_dropout, is_training()),
       subgoal_embed_->forward(prev_subgoal)},
      -1);
  return RunGru(gru_, policy_, value_, x, h0);
}

TaskPolicyImpl::TaskPolicyImpl(const PolicyConfig& c, int num_arguments)
    : num_arguments_(num_arguments), image_dropout_(c.image_dropout) {
  image_fc_ = register_module("image_fc", torch::nn::Linear(c.image_dim, c.image_embed));
  action_embed_ =
      register_module("action_embed", torch::nn::Embedding(ActionTokens(c), c.action_embed));
  argument_embed_ =
      register_module("argument_embed", torch::nn::Embedding(num_arguments, c.argument_embed));
  gru_ = register_module("gru",
                         MakeGru(c.image_embed + c.action_embed + c.argument_embed, c.hidden));
  policy_ = register_module("policy", torch::nn::Linear(c.hidden, kNumActions));
  value_ = register_module("value", torch::nn::Linear(c.hidden, 1));
}

RecurrentOutput TaskPolicyImpl::Forward(const torch::Tensor& image,
                                        const torch::Tensor& prev_action,
                                        const torch::Tensor& argument,
                                        const torch::Tensor& h0) {
  const int64_t t = image.size(1);
  const torch::Tensor x = torch::cat(
      {ImageLayer(image_fc_, image, image_dropout_, is_training()),
       action_embed_->forward(prev_action), argument_embed_->forward(argument).unsqueeze(1).expand({-1, t, -1})},
      -1);
  return RunGru(gru_, policy_, value_, x, h0);
}

SubPoliciesImpl::SubPoliciesImpl(const PolicyConfig& c) : config_(c) {
  const char* names[kNumSubTasks] = {"exit_room", "find_room", "find_object"};
  for (int t = 0; t < kNumSubTasks; ++t)
    tasks_[t] = register_module(names[t], TaskPolicy(c, kTaskArguments[t]));
}

PacmanImpl::PacmanImpl(const PolicyConfig& c) : config_(c) {
  question_ = register_module("question", QuestionEncoder(c.pacman_question));
  image_fc_ = register_module("image_fc", torch::nn::Linear(c.image_dim, c.image_embed));
  action_embed_ =
      register_module("action_embed", torch::nn::Embedding(ActionTokens(c), c.action_embed));
  gru_ = register_module(
      "gru", MakeGru(c.image_embed + c.pacman_question.hidden + c.action_embed, c.hidden));
  policy_ = register_module("policy", torch::nn::Linear(c.hidden, kNumActions));
  value_ = register_module("value", torch::nn::Linear(c.hidden, 1));
  control_fc_ = register_module(
      "control_fc",
      torch::nn::Linear(c.image_embed + c.action_embed + c.hidden, c.controller_hidden));
  control_out_ = register_module("control_out", torch::nn::Linear(c.controller_hidden, 2));
  if (c.pacman_question_transform) {
    const int64_t q = c.pacman_question.hidden;
    question_fc_ = register_module("question_fc", torch::nn::Linear(q, q));
  }
}

torch::Tensor PacmanImpl::EncodeQuestion(const torch::Tensor& tokens,
                                         const torch::Tensor& lengths) {
  const torch::Tensor q = question_->Forward(tokens, lengths);
  if (!config_.pacman_question_transform) return q;
  return torch::dropout(torch::relu(question_fc_->forward(q)), 0.5, is_training());  // EQA's ques_tr
}

torch::Tensor PacmanImpl::Image(const torch::Tensor& image) {
  return ImageLayer(image_fc_, image, config_.image_dropout, is_training());
}

RecurrentOutput PacmanImpl::Plan(const torch::Tensor& question, const torch::Tensor& image,
                                 const torch::Tensor& prev_action, const torch::Tensor& h0) {
  const int64_t t = image.size(1);
  const torch::Tensor x =
      torch::cat({Image(image), question.unsqueeze(1).expand({-1, t, -1}),
                  action_embed_->forward(prev_action)},
                 -1);
  return RunGru(gru_, policy_, value_, x, h0);
}

torch::Tensor PacmanImpl::Control(const torch::Tensor& image, const torch::Tensor& action,
                                  const torch::Tensor& planner_state) {
  const torch::Tensor x = torch::cat(
      {Image(image), action_embed_->forward(action), planner_state}, -1);
  return control_out_->forward(torch::relu(control_fc_->forward(x)));
}

}  // namespace nmc::nn
