// The RL trainer's recorded decisions, their padding and the run state.
#include "nmc/train/rl_trainer.h"

#include <algorithm>

namespace nmc::train::rl_internal {

// Records the decisions of `model` (and, for PACMAN, the controller's).
agent::DecisionHook Recorder(agent::DecisionBatch::Model model, expert::Task task,
                            std::function<EpisodeSteps&(int episode)> steps_of) {
  return [=](const agent::DecisionBatch& b) {
    const bool ctrl = b.model == agent::DecisionBatch::Model::kController;
    if (b.model != model && !(ctrl && model == agent::DecisionBatch::Model::kPlanner)) return;
    if (b.model == agent::DecisionBatch::Model::kSubPolicy && b.task != task) return;
    // Views into the batch's tensors (they keep the batch alive) and
    // accessors: per-row copies and item() calls cost more than the step.
    const auto prev = b.prev.accessor<int64_t, 1>();
    for (size_t k = 0; k < b.episodes.size(); ++k) {
      if (b.choices[k] < 0) continue;
      EpisodeSteps& e = steps_of(b.episodes[k]);
      if (ctrl) {
        e.c_feats.push_back(b.features[k]);
        e.c_state.push_back(b.hidden[k]);
        e.c_action.push_back(prev[k]);
        e.c_choice.push_back(b.choices[k]);
        e.c_index.push_back(b.action_index[k]);
        e.c_parent.push_back(e.size() - 1);  // -1: the warm-start state (hand-off)
        continue;
      }
      if (e.choice.empty()) {
        e.h0 = b.hidden[k];
        if (b.argument.defined()) e.argument = b.argument.accessor<int64_t, 1>()[k];
      }
      e.h_last = b.hidden[k];
      e.feats.push_back(b.features[k]);
      e.prev.push_back(prev[k]);
      e.choice.push_back(b.choices[k]);
      e.action_index.push_back(b.action_index[k]);
      e.value.push_back(b.value.defined() ? b.value.accessor<float, 1>()[k] : 0.0);
    }
  };
}

// Episodes' per-decision sequences as padded [B, T] tensors.

Padded Pad(const std::vector<EpisodeSteps>& eps, const std::vector<int>& only) {
  Padded p;
  std::vector<int> take = only;
  if (take.empty())
    for (int i = 0; i < static_cast<int>(eps.size()); ++i) take.push_back(i);
  for (int i : take)
    if (eps[i].size() > 0) {
      p.rows.push_back(i);
      p.T = std::max<int64_t>(p.T, eps[i].size());
    }
  const int64_t B = static_cast<int64_t>(p.rows.size());
  if (B == 0) return p;
  const int64_t F = eps[p.rows[0]].feats[0].size(0);
  std::vector<torch::Tensor> rows;
  std::vector<int64_t> pos, prev(B * p.T, 0), choice(B * p.T, 0), args;
  std::vector<float> mask(B * p.T, 0.f);
  std::vector<torch::Tensor> h0;
  for (int64_t b = 0; b < B; ++b) {
    const EpisodeSteps& e = eps[p.rows[b]];
    for (int t = 0; t < e.size(); ++t) {
      rows.push_back(e.feats[t]);
      pos.push_back(b * p.T + t);
      prev[b * p.T + t] = e.prev[t];
      choice[b * p.T + t] = e.choice[t];
      mask[b * p.T + t] = 1.f;
    }
    args.push_back(e.argument);
    h0.push_back(e.h0);
  }
  p.feats = torch::zeros({B * p.T, F});
  p.feats.index_copy_(0, torch::tensor(pos, torch::kLong), torch::stack(rows));
  p.feats = p.feats.view({B, p.T, F});
  p.prev = torch::tensor(prev, torch::kLong).view({B, p.T});
  p.choice = torch::tensor(choice, torch::kLong).view({B, p.T});
  p.mask = torch::tensor(mask).view({B, p.T});
  p.argument = torch::tensor(args, torch::kLong);
  p.h0 = torch::stack(h0).unsqueeze(0);
  return p;
}

torch::Tensor PadValues(const Padded& p, const std::vector<std::vector<double>>& per_episode) {
  std::vector<float> v(p.rows.size() * p.T, 0.f);
  for (size_t b = 0; b < p.rows.size(); ++b) {
    const std::vector<double>& x = per_episode[p.rows[b]];
    for (size_t t = 0; t < x.size(); ++t) v[b * p.T + t] = static_cast<float>(x[t]);
  }
  return torch::tensor(v).view({static_cast<int64_t>(p.rows.size()), p.T});
}

Json RunState::ToJson() const {
  Json j = {{"updates", updates},         {"env_steps", env_steps},
            {"next_eval", next_eval},     {"history", history},
            {"evaluations", evaluations}, {"curriculum", curriculum.ToJson()},
            {"baseline", baseline},       {"pacman_m", pacman_m},
            {"m_window_reward", m_window_reward}, {"m_window_episodes", m_window_episodes}};
  if (!rollout.is_null()) j["rollout"] = rollout;
  return j;
}

void RunState::Load(const Json& j, const std::string& source) {
  const JsonReader r(j, source);
  updates = r.Int32("updates");
  env_steps = r.Int("env_steps");
  next_eval = r.Int("next_eval");
  history = j.at("history");
  evaluations = j.at("evaluations");
  curriculum.LoadState(r.Field("curriculum"));
  baseline = r.Double("baseline");
  pacman_m = r.Double("pacman_m");
  m_window_reward = r.Double("m_window_reward");
  m_window_episodes = r.Int32("m_window_episodes");
  rollout = j.value("rollout", Json());
}

}  // namespace nmc::train::rl_internal
