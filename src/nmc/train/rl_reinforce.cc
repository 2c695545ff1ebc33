// PACMAN's REINFORCE update (as EQA's training code).
#include "nmc/train/rl_trainer.h"

#include "nmc/train/steps.h"

#include <algorithm>

namespace nmc::train::rl_internal {

namespace {


}  // namespace

Json Trainer::PacmanUpdate(const std::vector<agent::EpisodeSpec>& specs,
                           const std::vector<task::Trace>& traces, std::vector<EpisodeSteps>& steps) {
  const int n = static_cast<int>(specs.size());
  std::vector<std::vector<double>> plan_adv(n);
  std::vector<double> ctrl_adv;
  std::vector<torch::Tensor> c_feats, c_state;
  std::vector<int64_t> c_action, c_choice, c_row, c_parent;
  double reward_sum = 0;
  int correct = 0;
  const Padded p = Pad(steps);
  std::map<int, int> row_of;
  for (size_t b = 0; b < p.rows.size(); ++b) row_of[p.rows[b]] = static_cast<int>(b);
  std::vector<double> episode_rewards(n);
  for (int i = 0; i < n; ++i) {
    const task::Trace& t = traces[i];
    const EpisodeSteps& e = steps[i];
    const bool right = t.truth_rank == 1;
    correct += right;
    double total = 0;
    const std::vector<double> R =
        PacmanReturns(t.rewards, t.stopped, right, cfg_.rewards.success, cfg_.gamma, &total);
    episode_rewards[i] = total;
    reward_sum += total;
    for (int d = 0; d < e.size(); ++d) plan_adv[i].push_back(R[e.action_index[d]] - state_.baseline);
    for (size_t c = 0; c < e.c_choice.size(); ++c) {
      ctrl_adv.push_back(R[e.c_index[c]] - state_.baseline);
      c_feats.push_back(e.c_feats[c]);
      c_state.push_back(e.c_state[c]);
      c_action.push_back(e.c_action[c]);
      c_choice.push_back(e.c_choice[c]);
      c_row.push_back(row_of.count(i) ? row_of[i] : -1);
      c_parent.push_back(e.c_parent[c]);
    }
  }
  double pl_v = 0, cl_v = 0;
  torch::Tensor loss = torch::zeros({});
  nn::RecurrentOutput out;
  // In a group each loss is the mean over every rank's decisions.
  double plan_decisions = 0, ctrl_decisions = static_cast<double>(c_choice.size());
  for (const EpisodeSteps& e : steps) plan_decisions += e.size();
  if (group_) {
    const std::vector<double> d = group_->SumDoubles({plan_decisions, ctrl_decisions});
    plan_decisions = d[0];
    ctrl_decisions = d[1];
  }
  if (!p.rows.empty()) {
    std::vector<std::string> texts;
    for (int row : p.rows) texts.push_back(specs[row].record->question.text);
    torch::Tensor tok, len;
    agent::EncodeQuestions(bundle_.vocab, texts, &tok, &len);
    out = bundle_.pacman->Plan(bundle_.pacman->EncodeQuestion(tok, len), p.feats, p.prev, p.h0);
    const torch::Tensor logp = torch::log_softmax(out.logits, 2).gather(2, p.choice.unsqueeze(2)).squeeze(2);
    const torch::Tensor pl =
        group_ ? -(logp * PadValues(p, plan_adv) * p.mask).sum() / std::max(1.0, plan_decisions)
               : -(logp * PadValues(p, plan_adv) * p.mask).sum() / p.mask.sum().clamp_min(1);
    pl_v = pl.item<double>();
    loss = loss + pl;
  }
  if (!c_choice.empty()) {
    std::vector<torch::Tensor> states;
    for (size_t c = 0; c < c_choice.size(); ++c)
      states.push_back(c_parent[c] >= 0 && c_row[c] >= 0 ? out.states[c_row[c]][c_parent[c]]
                                                         : c_state[c]);
    const torch::Tensor logits = bundle_.pacman->Control(
        torch::stack(c_feats), torch::tensor(c_action, torch::kLong), torch::stack(states));
    const torch::Tensor logp = torch::log_softmax(logits, 1)
                                   .gather(1, torch::tensor(c_choice, torch::kLong).unsqueeze(1))
                                   .squeeze(1);
    const torch::Tensor w = torch::tensor(std::vector<float>(ctrl_adv.begin(), ctrl_adv.end()));
    const torch::Tensor cl = group_ ? -(logp * w).sum() / ctrl_decisions : -(logp * w).mean();
    cl_v = cl.item<double>();
    loss = loss + cl;
  }
  // Alone, a step when there is a loss; in a group every rank steps when
  // any rank has a decision (the gradients are summed over the ranks).
  if (group_ ? plan_decisions + ctrl_decisions > 0 : loss.requires_grad()) {
    opt_->zero_grad();
    if (loss.requires_grad()) loss.backward();
    GradientStep(*opt_, trained_->parameters(), cfg_.grad_clip, group_);
  }
  // The baseline and EQA's curriculum follow the episodes in order (in a
  // group: every rank's, in rank order).
  if (group_) {
    std::vector<double> all;
    for (const std::vector<double>& r : group_->AllGather(episode_rewards)) all.insert(all.end(), r.begin(), r.end());
    episode_rewards = all;
    const std::vector<double> sums = group_->SumDoubles({reward_sum, static_cast<double>(correct), pl_v, cl_v});
    reward_sum = sums[0];
    correct = static_cast<int>(sums[1]);
    pl_v = sums[2];  // each rank's share of the group's mean
    cl_v = sums[3];
  }
  const int n_all = static_cast<int>(episode_rewards.size());
  for (double total : episode_rewards) {
    state_.baseline = cfg_.pacman_baseline_decay * state_.baseline +
                      (1 - cfg_.pacman_baseline_decay) * total;
    state_.m_window_reward += total;
    if (++state_.m_window_episodes >= cfg_.pacman_m_check_episodes) {
      if (state_.m_window_reward / state_.m_window_episodes > cfg_.pacman_m_threshold)
        state_.pacman_m = std::min(1.0, state_.pacman_m + cfg_.pacman_m_step);
      state_.m_window_reward = 0;
      state_.m_window_episodes = 0;
    }
  }
  return {{"accuracy", 100.0 * correct / std::max(1, n_all)},
          {"mean_episode_reward", reward_sum / std::max(1, n_all)},
          {"baseline", state_.baseline},
          {"m", state_.pacman_m},
          {"planner_loss", pl_v},
          {"controller_loss", cl_v}};
}

}  // namespace nmc::train::rl_internal
