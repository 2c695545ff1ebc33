#include "nmc/nn/policy.h"

#include "nmc/core/check.h"

namespace nmc::nn {

namespace {

Json QuestionToJson(const QuestionEncoderConfig& q) {
  return {{"vocab_size", q.vocab_size}, {"embed_dim", q.embed_dim},
          {"hidden", q.hidden}, {"layers", q.layers}};
}

void QuestionFromJson(const JsonReader& r, QuestionEncoderConfig* q) {
  for (auto it = r.json().begin(); it != r.json().end(); ++it) {
    const JsonReader f = r.Field(it.key());
    if (it.key() == "vocab_size") q->vocab_size = f.GetIntIn(1, nn::kMaxVocab);
    else if (it.key() == "embed_dim") q->embed_dim = f.GetIntIn(1, nn::kMaxWidth);
    else if (it.key() == "hidden") q->hidden = f.GetIntIn(1, nn::kMaxWidth);
    else if (it.key() == "layers") q->layers = f.GetIntIn(1, 8);
    else f.Fail("unknown question encoder setting");
  }
}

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

Json PolicyConfigToJson(const PolicyConfig& c) {
  return {{"image_dim", c.image_dim},
          {"image_embed", c.image_embed},
          {"action_embed", c.action_embed},
          {"subgoal_embed", c.subgoal_embed},
          {"argument_embed", c.argument_embed},
          {"hidden", c.hidden},
          {"controller_hidden", c.controller_hidden},
          {"master_question", QuestionToJson(c.master_question)},
          {"pacman_question", QuestionToJson(c.pacman_question)},
          {"pacman_max_repeats", c.pacman_max_repeats},
          {"image_dropout", c.image_dropout},
          {"pacman_question_transform", c.pacman_question_transform}};
}

PolicyConfig PolicyConfigFromJson(const JsonReader& r) {
  PolicyConfig c;
  for (auto it = r.json().begin(); it != r.json().end(); ++it) {
    const std::string& k = it.key();
    const JsonReader f = r.Field(k);
    if (k == "master_question") {
      QuestionFromJson(f, &c.master_question);
      continue;
    }
    if (k == "pacman_question") {
      QuestionFromJson(f, &c.pacman_question);
      continue;
    }
    if (k == "image_dropout") {
      c.image_dropout = f.GetDouble();
      if (!(c.image_dropout >= 0 && c.image_dropout < 1)) f.Fail("must be in [0, 1)");
      continue;
    }
    if (k == "pacman_question_transform") {
      c.pacman_question_transform = f.GetBool();
      continue;
    }
    const int64_t v = f.GetIntIn(1, k == "pacman_max_repeats" ? 1000 : nn::kMaxWidth);
    if (k == "image_dim") c.image_dim = v;
    else if (k == "image_embed") c.image_embed = static_cast<int>(v);
    else if (k == "action_embed") c.action_embed = static_cast<int>(v);
    else if (k == "subgoal_embed") c.subgoal_embed = static_cast<int>(v);
    else if (k == "argument_embed") c.argument_embed = static_cast<int>(v);
    else if (k == "hidden") c.hidden = static_cast<int>(v);
    else if (k == "controller_hidden") c.controller_hidden = static_cast<int>(v);
    else if (k == "pacman_max_repeats") c.pacman_max_repeats = static_cast<int>(v);
    else f.Fail("unknown policy setting");
  }
  if (!r.Has("image_dropout")) c.image_dropout = 0;
  if (!r.Has("pacman_question_transform")) c.pacman_question_transform = false;
  return c;
}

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
      register_module("action_embed", torch::nn::Embedding(kNumActions + 1, c.action_embed));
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
      register_module("action_embed", torch::nn::Embedding(kNumActions + 1, c.action_embed));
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
