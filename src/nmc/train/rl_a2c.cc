// Sub-policy and master actor-critic: decision rewards, GAE over episodes or n-step segments, the update.
#include "nmc/train/rl_trainer.h"

#include "nmc/train/steps.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nmc/core/check.h"
#include "nmc/core/stopwatch.h"
#include "nmc/task/advantage.h"

namespace nmc::train::rl_internal {

namespace {

struct LossStats {
  double policy = 0, value = 0, entropy = 0;
};

// The actor-critic loss summed over the masked decisions: policy gradient
// with `adv` (already normalised if asked), value regression to `ret`,
// entropy bonus. With value_only the policy term and entropy are left out.
// The caller divides by the number of decisions.
torch::Tensor A2cLossSum(const torch::Tensor& logits, const torch::Tensor& value, const Padded& p,
                         const torch::Tensor& adv, const torch::Tensor& ret, const RlConfig& cfg,
                         bool value_only, LossStats* sums) {
  const torch::Tensor logp = torch::log_softmax(logits, 2);
  const torch::Tensor chosen = logp.gather(2, p.choice.unsqueeze(2)).squeeze(2);
  const torch::Tensor entropy = -(logp.exp() * logp).sum(2);
  const torch::Tensor pl = -(chosen * adv * p.mask).sum();
  const torch::Tensor vl = ((value - ret).pow(2) * p.mask).sum();
  const torch::Tensor ent = (entropy * p.mask).sum();
  sums->policy += pl.item<double>();
  sums->value += vl.item<double>();
  sums->entropy += ent.item<double>();
  if (value_only) return cfg.value_coef * vl;
  return pl + cfg.value_coef * vl - cfg.entropy * ent;
}

// Normalises the advantages of all episodes together (zero mean, unit
// standard deviation over every decision).
// In a group, over every rank's decisions.
void NormalizeAdvantages(std::vector<std::vector<double>>* adv, dist::Group* group) {
  double sum = 0, sq = 0;
  int64_t n = 0;
  for (const auto& a : *adv)
    for (double x : a) {
      sum += x;
      sq += x * x;
      ++n;
    }
  if (group) {
    const std::vector<double> all = group->SumDoubles({sum, sq, static_cast<double>(n)});
    sum = all[0];
    sq = all[1];
    n = static_cast<int64_t>(all[2]);
  }
  if (n == 0) return;
  const double mean = sum / n, sd = std::sqrt(std::max(0.0, sq / n - mean * mean));
  for (auto& a : *adv)
    for (double& x : a) x = (x - mean) / (sd + 1e-8);
}

// Episode indices with decisions, longest first, in groups of `size`: each
// group is padded to its own longest episode (sub-policy episodes range
// from 1 to 50 decisions; one padded batch wasted about 60% of the GRU's
// work).
std::vector<std::vector<int>> LengthBuckets(const std::vector<EpisodeSteps>& eps, int size) {
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(eps.size()); ++i)
    if (eps[i].size() > 0) order.push_back(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return eps[a].size() > eps[b].size(); });
  std::vector<std::vector<int>> out;
  for (size_t k = 0; k < order.size(); k += size)
    out.emplace_back(order.begin() + k, order.begin() + std::min(order.size(), k + size));
  return out;
}

}  // namespace

std::vector<double> Trainer::DecisionRewards(const EpisodeSteps& e, const task::Trace& t, bool ended) const {
  std::vector<double> r;
  for (int d = 0; d < e.size(); ++d) {
    const int a0 = static_cast<int>(e.action_index[d]);
    if (model_ == RlModel::kSubPolicies) {
      NMC_CHECK_MSG(a0 < static_cast<int>(t.rewards.size()),
                    "decision " << d << " at action " << a0 << " of " << t.rewards.size() << " rewards");
      r.push_back(t.rewards[a0]);
      continue;
    }
    const int a1 = d + 1 < e.size() ? static_cast<int>(e.action_index[d + 1])
                                    : static_cast<int>(t.rewards.size());
    double sum = 0;
    for (int a = a0; a < a1; ++a) sum += t.rewards[a];
    r.push_back(sum);
  }
  if (model_ != RlModel::kSubPolicies && ended && !r.empty() && Success(t))
    r.back() += cfg_.rewards.success;
  return r;
}

Json Trainer::ActorCriticUpdate(const std::vector<agent::EpisodeSpec>& specs,
                                const std::vector<task::Trace>& traces,
                                std::vector<EpisodeSteps>& steps) {
  const int n = static_cast<int>(specs.size());
  std::vector<std::vector<double>> adv(n), ret(n);
  double reward_sum = 0;
  std::vector<bool> successes;
  for (int i = 0; i < n; ++i) {
    const task::Trace& t = traces[i];
    EpisodeSteps& e = steps[i];
    if (model_ == RlModel::kSubPolicies)
      NMC_CHECK_MSG(static_cast<int>(t.rewards.size()) == e.size(),
                    "rewards " << t.rewards.size() << " vs decisions " << e.size());
    const std::vector<double> r = DecisionRewards(e, t, true);
    successes.push_back(Success(t));
    for (double x : r) reward_sum += x;
    adv[i] = task::Gae(r, e.value, 0.0, cfg_.gamma, cfg_.lambda, &ret[i]);
  }
  const auto [episodes, ok] = RecordSuccesses(successes);
  if (group_) reward_sum = group_->Sum(reward_sum);
  Json h = Learn(steps, &adv, ret);
  h["success"] = 100.0 * ok / std::max<int64_t>(1, episodes);
  h["mean_episode_reward"] = reward_sum / std::max<int64_t>(1, episodes);
  h["alpha"] = state_.curriculum.alpha();
  return h;
}

Json Trainer::Learn(const std::vector<EpisodeSteps>& steps, std::vector<std::vector<double>>* adv,
                    const std::vector<std::vector<double>>& ret) {
  if (cfg_.normalize_advantages) NormalizeAdvantages(adv, group_);
  LossStats ls;
  const bool warm = state_.updates < warmup_;
  int64_t decisions = 0;
  for (const EpisodeSteps& e : steps) decisions += e.size();
  decisions = Total(decisions);  // in a group: the loss is the mean over every rank's decisions
  if (decisions > 0) {
    torch::optim::Optimizer& opt = warm ? *value_opt_ : *opt_;
    opt.zero_grad();
    for (const std::vector<int>& bucket : LengthBuckets(steps, kLearnBucket)) {
      const Padded p = Pad(steps, bucket);
      nn::RecurrentOutput out;
      if (model_ == RlModel::kSubPolicies) {
        out = bundle_.subpolicies->task(cfg_.task)->Forward(p.feats, p.prev, p.argument, p.h0);
      } else {
        std::vector<std::string> texts;
        for (int row : p.rows) texts.push_back(steps[row].record->question.text);
        out = bundle_.master->Forward(MasterQuestions(texts), p.feats, p.prev, p.h0);
      }
      const torch::Tensor loss = A2cLossSum(out.logits, out.value, p, PadValues(p, *adv),
                                            PadValues(p, ret), cfg_, warm, &ls);
      (loss / static_cast<double>(decisions)).backward();
    }
    const std::vector<torch::Tensor> params = warm ? value_params_ : trained_->parameters();
    GradientStep(opt, params, cfg_.grad_clip, group_);
    if (group_) {
      const std::vector<double> sums = group_->SumDoubles({ls.policy, ls.value, ls.entropy});
      ls.policy = sums[0];
      ls.value = sums[1];
      ls.entropy = sums[2];
    }
    ls.policy /= decisions;
    ls.value /= decisions;
    ls.entropy /= decisions;
  }
  return {{"policy_loss", ls.policy},
          {"value_loss", ls.value},
          {"entropy", ls.entropy},
          {"critic_warmup", warm},
          {"decisions", decisions}};
}

torch::Tensor Trainer::MasterQuestions(const std::vector<std::string>& texts) {
  torch::Tensor tok, len;
  agent::EncodeQuestions(bundle_.vocab, texts, &tok, &len);
  return bundle_.master->EncodeQuestion(tok, len);
}

agent::PersistentRollout& Trainer::Persistent() {
  if (persistent_) return *persistent_;
  agent::ExecutorConfig ec = Executor(true);
  ec.seed = DeriveSeed(seed_, kActionStream);  // episode s: DeriveSeed(this, s)
  persistent_ = std::make_unique<agent::PersistentRollout>(
      Agent(), cfg_.episodes_per_update, &fx_, ec, Kind(), cfg_.task,
      [this](int, int64_t serial) {
        Rng rng(DeriveSeed(seed_, kNStepSpawnStream + static_cast<uint64_t>(serial)));
        return DrawSpec(&rng);
      },
      Recorder(Kind(), cfg_.task,
               [this](int slot) -> EpisodeSteps& { return Refill() ? OpenOf(slot) : PieceOf(slot); }));
  if (state_.rollout.is_null()) return *persistent_;
  if (Refill())
    persistent_->set_next_serial(JsonReader(RankRollout(), "state.rl.rollout").Int("next_serial"));
  else
    persistent_->Load(RankRollout(), [this](const Json& j) { return SpecFromJson(j); });
  return *persistent_;
}

bool Trainer::Draining() const {
  if ((state_.updates + 1) % cfg_.checkpoint_every == 0) return true;
  // Near the budget (two updates of the last one's size away): the final
  // checkpoint follows.
  const Json& h = state_.history;
  const int64_t n = static_cast<int64_t>(h.size());
  const int64_t last = n == 0   ? 0
                       : n == 1 ? h[0].value("env_steps", int64_t{0})
                                : h[n - 1].value("env_steps", int64_t{0}) - h[n - 2].value("env_steps", int64_t{0});
  return state_.env_steps + 2 * last >= cfg_.env_steps;
}

int64_t Trainer::UpdateRefill() {
  const uint64_t u = static_cast<uint64_t>(state_.updates);
  torch::manual_seed(DeriveSeed(seed_, kTorchStream + u));
  const auto ts = Clock::now();
  const bool draining = Draining();
  agent::PersistentRollout& pr = Persistent();
  module_->eval();
  const int64_t steps0 = pr.env_steps();
  const agent::FeatureStats f0 = fx_.stats();
  std::vector<agent::PersistentRollout::Ended> ended = pr.Segment(
      std::numeric_limits<int>::max(), Vqa(), draining ? 0 : cfg_.episodes_per_update, !draining);
  const double rollout_s = SecondsSince(ts);
  const double feature_s = FeatureSeconds(f0);
  const auto t1 = Clock::now();
  const int64_t taken = Total(pr.env_steps() - steps0);
  std::vector<agent::EpisodeSpec> specs;
  std::vector<task::Trace> traces;
  std::vector<EpisodeSteps> steps;
  for (agent::PersistentRollout::Ended& e : ended) {
    EpisodeSteps s;
    s.record = e.spec.record;  // an episode that ended before any decision of the model
    const auto it = open_.find(e.serial);
    if (it != open_.end()) {
      s = std::move(it->second);
      open_.erase(it);
    }
    specs.push_back(std::move(e.spec));
    traces.push_back(std::move(e.trace));
    steps.push_back(std::move(s));
  }
  Json h = ActorCriticUpdate(specs, traces, steps);
  h["episodes_ended"] = Total(static_cast<int64_t>(ended.size()));
  h["drained"] = draining;
  return EndUpdate(std::move(h), taken,
                   {{"total", SecondsSince(ts)}, {"rollout", rollout_s}, {"features", feature_s},
                    {"learn", SecondsSince(t1)}});
}

EpisodeSteps& Trainer::PieceOf(int slot) {
  const int64_t serial = persistent_->serial(slot);
  auto it = current_.find(slot);
  if (it == current_.end() || pieces_[it->second].serial != serial) {
    EpisodeSteps e;
    e.slot = slot;
    e.serial = serial;
    e.record = persistent_->spec(slot).record;
    pieces_.push_back(std::move(e));
    current_[slot] = static_cast<int>(pieces_.size()) - 1;
  }
  return pieces_[current_[slot]];
}

EpisodeSteps& Trainer::OpenOf(int slot) {
  const int64_t serial = persistent_->serial(slot);
  EpisodeSteps& e = open_[serial];
  if (!e.record) {
    e.record = persistent_->spec(slot).record;
    e.slot = slot;
    e.serial = serial;
  }
  return e;
}

std::vector<double> Trainer::CutValues(const std::vector<int>& cut) {
  if (cut.empty()) return {};
  torch::NoGradGuard no_grad;
  std::vector<int> slots;
  std::vector<torch::Tensor> last, h;
  std::vector<int64_t> prev, args;
  std::vector<std::string> texts;
  for (int p : cut) {
    const EpisodeSteps& e = pieces_[p];
    slots.push_back(e.slot);
    last.push_back(e.feats.back());
    h.push_back(e.h_last);
    prev.push_back(e.prev.back());
    prev.push_back(e.choice.back());  // the next decision's previous action / subgoal
    args.push_back(e.argument);
    texts.push_back(e.record->question.text);
  }
  const int64_t B = static_cast<int64_t>(cut.size());
  const torch::Tensor feats =
      torch::stack({torch::stack(last), persistent_->Features(slots)}, 1);  // [B, 2, F]
  const torch::Tensor prev_t = torch::tensor(prev, torch::kLong).view({B, 2});
  const torch::Tensor h0 = torch::stack(h).unsqueeze(0);
  const nn::RecurrentOutput out =
      model_ == RlModel::kSubPolicies
          ? bundle_.subpolicies->task(cfg_.task)->Forward(feats, prev_t, torch::tensor(args, torch::kLong), h0)
          : bundle_.master->Forward(MasterQuestions(texts), feats, prev_t, h0);
  const torch::Tensor v = out.value.select(1, 1).contiguous();
  return std::vector<double>(v.data_ptr<float>(), v.data_ptr<float>() + B);
}

int64_t Trainer::UpdateNStep() {
  const uint64_t u = static_cast<uint64_t>(state_.updates);
  torch::manual_seed(DeriveSeed(seed_, kTorchStream + u));
  const auto ts = Clock::now();
  agent::PersistentRollout& pr = Persistent();
  pieces_.clear();
  current_.clear();
  module_->eval();
  const int64_t steps0 = pr.env_steps();
  const agent::FeatureStats f0 = fx_.stats();
  const int n = model_ == RlModel::kSubPolicies ? cfg_.rollout_decisions : cfg_.master_rollout_decisions;
  const std::vector<agent::PersistentRollout::Ended> ended = pr.Segment(n, Vqa());
  const double rollout_s = SecondsSince(ts);
  const double feature_s = FeatureSeconds(f0);
  const auto t1 = Clock::now();
  const int64_t taken = Total(pr.env_steps() - steps0);
  std::map<int64_t, const task::Trace*> ended_trace;
  for (const auto& e : ended) ended_trace[e.serial] = &e.trace;
  std::map<int, std::vector<int>> by_slot;  // each slot's pieces, in order
  for (int p = 0; p < static_cast<int>(pieces_.size()); ++p) by_slot[pieces_[p].slot].push_back(p);
  std::vector<int> cut;
  for (const auto& [slot, ps] : by_slot)
    if (!ended_trace.count(pieces_[ps.back()].serial)) cut.push_back(ps.back());
  const std::vector<double> cut_v = CutValues(cut);
  std::map<int, double> bootstrap;
  for (size_t k = 0; k < cut.size(); ++k) bootstrap[cut[k]] = cut_v[k];
  std::vector<std::vector<double>> adv(pieces_.size()), ret(pieces_.size());
  double reward_sum = 0;
  for (const auto& [slot, ps] : by_slot) {
    std::vector<double> r, v;
    std::vector<bool> ends;
    for (int p : ps) {
      const EpisodeSteps& e = pieces_[p];
      const auto it = ended_trace.find(e.serial);
      const bool done = it != ended_trace.end();
      const std::vector<double> pr_r = DecisionRewards(e, done ? *it->second : pr.trace(slot), done);
      r.insert(r.end(), pr_r.begin(), pr_r.end());
      v.insert(v.end(), e.value.begin(), e.value.end());
      for (int d = 0; d < e.size(); ++d) ends.push_back(done && d + 1 == e.size());
    }
    const auto b = bootstrap.find(ps.back());
    std::vector<double> ret_all;
    const std::vector<double> a = task::SegmentGae(
        r, v, ends, b == bootstrap.end() ? 0.0 : b->second, cfg_.gamma, cfg_.lambda, &ret_all);
    size_t at = 0;
    for (int p : ps) {
      const size_t m = pieces_[p].size();
      adv[p].assign(a.begin() + at, a.begin() + at + m);
      ret[p].assign(ret_all.begin() + at, ret_all.begin() + at + m);
      at += m;
    }
    for (double x : r) reward_sum += x;
  }
  std::vector<bool> successes;
  for (const auto& e : ended) successes.push_back(Success(e.trace));
  const auto [episodes, ok] = RecordSuccesses(successes);
  if (group_) reward_sum = group_->Sum(reward_sum);
  Json h = Learn(pieces_, &adv, ret);
  h["success"] = 100.0 * ok / std::max<int64_t>(1, episodes);
  h["episodes_ended"] = episodes;
  h["mean_decision_reward"] = reward_sum / std::max<int64_t>(1, h["decisions"].get<int64_t>());
  h["alpha"] = state_.curriculum.alpha();
  return EndUpdate(std::move(h), taken,
                   {{"total", SecondsSince(ts)}, {"rollout", rollout_s}, {"features", feature_s},
                    {"learn", SecondsSince(t1)}});
}

}  // namespace nmc::train::rl_internal
