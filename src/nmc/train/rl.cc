#include "nmc/train/rl.h"
#include "nmc/train/run_record.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "nmc/core/check.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/dist/config.h"
#include "nmc/dist/episodes.h"
#include "nmc/agent/episodes.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/models.h"
#include "nmc/env/worlds.h"
#include "nmc/expert/lifting.h"
#include "nmc/expert/targets.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/task/advantage.h"
#include "nmc/train/bc.h"

namespace nmc::train {

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Random streams of one update, derived so that a resumed run draws the
// same numbers as an uninterrupted one.
constexpr uint64_t kSpawnStream = 0x5A000000ull;
constexpr uint64_t kActionStream = 0xAC000000ull;
constexpr uint64_t kTorchStream = 0x70000000ull;
// n-step rollouts: episode s's spawn (its actions: ExecutorConfig::seed).
constexpr uint64_t kNStepSpawnStream = 0x5B00000000ull;
// Episodes per padded learning pass (LengthBuckets).
constexpr int kLearnBucket = 16;

}  // namespace

const EnumNames<RlModel>& RlModelNames() {
  static const EnumNames<RlModel> names = {{RlModel::kSubPolicies, "subpolicies"},
                                           {RlModel::kMaster, "master"},
                                           {RlModel::kPacman, "pacman"}};
  return names;
}
const char* RlModelName(RlModel m) { return RlModelNames().Name(m); }

const EnumNames<RlRollout>& RlRolloutNames() {
  static const EnumNames<RlRollout> names = {{RlRollout::kEpisodes, "episodes"},
                                             {RlRollout::kNStep, "n-step"}};
  return names;
}

const FieldTable<RlConfig>& RlConfigFields() {
  using C = RlConfig;
  constexpr int64_t kMaxSteps = int64_t{1} << 40;
  static const FieldTable<C> t =
      FieldTable<C>("RlConfig", "RL setting")
          .EnumIndex("task", &C::task, 0, nn::kNumSubTasks - 1, expert::TaskNames(),
                     "sub-policies: the task trained (--task)")
          .Int("env_steps", &C::env_steps, 1, kMaxSteps,
               "training budget in environment steps (actions, stops included)")
          .Int("episodes_per_update", &C::episodes_per_update, 1, 4096,
               "episodes per update (one batched rollout); n-step: environments stepped together")
          .Enum("rollout", &C::rollout, RlRolloutNames(),
                "episodes: complete episodes per update; n-step: segments over persistent "
                "environments, bootstrapped by the critic (sub-policies, master; PACMAN: episodes)")
          .Int("rollout_decisions", &C::rollout_decisions, 1, 100000,
               "n-step: sub-policy decisions per environment and update")
          .Int("master_rollout_decisions", &C::master_rollout_decisions, 1, 100000,
               "n-step: master decisions per environment and update (sub-policies run in between)")
          .Enum("warm_start", &C::warm_start, agent::WarmStartNames(),
                "how the master's and PACMAN's states are warmed before the spawn "
                "(docs/evaluation.md)")
          .Real("gamma", &C::gamma, Range::Closed(0, 1), "discount")
          .Real("lambda", &C::lambda, Range::Closed(0, 1), "GAE lambda")
          .Real("lr", &C::lr, Range::Closed(1e-12, 1),
                "Adam (sub-policies, master); under BC's 1e-3 (1e-4 learnt slower on small)")
          .Real("entropy", &C::entropy, Range::Closed(0, 10), "entropy bonus weight")
          .Real("value_coef", &C::value_coef, Range::Closed(0, 100), "value-loss weight")
          .Real("grad_clip", &C::grad_clip, Range::Closed(0, 1e6), "global gradient-norm clip; 0: none")
          .Bool("normalize_advantages", &C::normalize_advantages, "per update batch")
          .Int("value_warmup_updates", &C::value_warmup_updates, 0, 1000000,
               "critic-only updates first when starting from BC")
          .Section("rewards", &C::rewards, task::RewardConfigFields(),
                   "sub-policy rewards; the master and PACMAN take theirs below")
          .Real("master_progress_per_step", &C::master_progress_per_step, Range::Closed(0, 100),
                "master's shaped reward per step of progress")
          .Bool("master_ideal_subpolicies", &C::master_ideal_subpolicies,
                "the master on ideal sub-policies (no --subpolicies)")
          .Section("curriculum", &C::curriculum, task::CurriculumConfigFields(),
                   "the paper's spawn curriculum (sub-policies, master)")
          .Real("pacman_progress_per_step", &C::pacman_progress_per_step, Range::Closed(0, 100),
                "EQA: 0.005 per step of connMap progress")
          .Real("pacman_lr", &C::pacman_lr, Range::Closed(1e-12, 1),
                "EQA: SGD 1e-5 per episode; ours: Adam (batched)")
          .Real("pacman_baseline_decay", &C::pacman_baseline_decay, Range::Closed(0, 1),
                "moving average of episode reward (EQA 0.95 / 0.05)")
          .Real("pacman_m0", &C::pacman_m0, Range::Closed(0, 1),
                "EQA's curriculum: spawn max(3, floor(m L)) back, m from this")
          .Real("pacman_m_step", &C::pacman_m_step, Range::Closed(0, 1),
                "  + this when the average reward exceeds pacman_m_threshold")
          .Real("pacman_m_threshold", &C::pacman_m_threshold, Range::Closed(-100, 100),
                "  (EQA: 0.35)")
          .Int("pacman_m_check_episodes", &C::pacman_m_check_episodes, 1, 1000000,
               "  checked every this many episodes")
          .Int("eval_every", &C::eval_every, 0, kMaxSteps,
               "env steps between evaluations on val (0: only at the end)")
          .Int("eval_max_episodes", &C::eval_max_episodes, 1, 1000000,
               "per evaluation (the first ones of the val split)")
          .Int("threads", &C::threads, 1, 256, "LibTorch and rendering threads")
          .Int("checkpoint_every", &C::checkpoint_every, 1, 1000000, "updates between checkpoints")
          .Int("seed", &C::seed, 0, INT64_MAX, "spawns, sampling and initialisation");
  return t;
}
Json RlConfigToJson(const RlConfig& c) { return RlConfigFields().ToJson(c); }
RlConfig RlConfigFromJson(const JsonReader& r) { return RlConfigFields().FromJson(r); }

Json RlReport::ToJson() const {
  Json j = {{"env_steps", env_steps}, {"updates", updates}, {"seconds", seconds},
            {"steps_per_s", steps_per_s}};
  if (world_size > 0) {  // single-process reports stay as they were
    j["world_size"] = world_size;
    j["effective_batch"] = effective_batch;
  }
  return j;
}

namespace {

// One episode's decisions by the model being trained, as the executor's
// hook saw them (rows with a choice only).
struct EpisodeSteps {
  std::vector<torch::Tensor> feats;  // [F] each
  std::vector<int64_t> prev, choice, action_index;
  std::vector<double> value;
  torch::Tensor h0;      // [H]: the recurrent state before the first decision
  torch::Tensor h_last;  // [H]: the state before the last decision (n-step bootstrap)
  int64_t argument = 0;
  const eqa::QuestionRecord* record = nullptr;
  // n-step: the environment and episode this piece of an episode belongs to.
  int slot = -1;
  int64_t serial = -1;
  // PACMAN's controller decisions.
  std::vector<torch::Tensor> c_feats, c_state;
  std::vector<int64_t> c_action, c_choice, c_index, c_parent;
  int size() const { return static_cast<int>(choice.size()); }
};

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
struct Padded {
  std::vector<int> rows;  // episode index of each batch row
  int64_t T = 0;
  torch::Tensor feats, prev, choice, mask, h0;  // [B,T,F], [B,T], [B,T], [B,T] float, [1,B,H]
  torch::Tensor argument;                       // [B]
};

// `only`: the episodes to take (all if empty); episodes without decisions
// are left out.
Padded Pad(const std::vector<EpisodeSteps>& eps, const std::vector<int>& only = {}) {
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

// [B, T] tensor of per-decision numbers of the padded rows.
torch::Tensor PadValues(const Padded& p, const std::vector<std::vector<double>>& per_episode) {
  std::vector<float> v(p.rows.size() * p.T, 0.f);
  for (size_t b = 0; b < p.rows.size(); ++b) {
    const std::vector<double>& x = per_episode[p.rows[b]];
    for (size_t t = 0; t < x.size(); ++t) v[b * p.T + t] = static_cast<float>(x[t]);
  }
  return torch::tensor(v).view({static_cast<int64_t>(p.rows.size()), p.T});
}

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

std::vector<torch::Tensor> ValueParameters(torch::nn::Module& m) {
  std::vector<torch::Tensor> out;
  for (const auto& kv : m.named_parameters())
    if (kv.key().rfind("value.", 0) == 0) out.push_back(kv.value());
  return out;
}

void Step(torch::optim::Optimizer& opt, const torch::Tensor& loss,
          const std::vector<torch::Tensor>& params, double clip) {
  opt.zero_grad();
  loss.backward();
  if (clip > 0) torch::nn::utils::clip_grad_norm_(params, clip);
  opt.step();
}

// Everything one RL run keeps between updates (and across a resume).
struct RunState {
  int updates = 0;
  int64_t env_steps = 0;
  int64_t next_eval = 0;
  Json history = Json::array();      // per update
  Json evaluations = Json::array();  // per evaluation on val
  task::Curriculum curriculum;
  // PACMAN.
  double baseline = 0;
  double pacman_m = 0.1;
  double m_window_reward = 0;
  int m_window_episodes = 0;
  Json rollout;  // n-step: the environments in flight (PersistentRollout::Save)
  Json ToJson() const {
    Json j = {{"updates", updates},         {"env_steps", env_steps},
              {"next_eval", next_eval},     {"history", history},
              {"evaluations", evaluations}, {"curriculum", curriculum.ToJson()},
              {"baseline", baseline},       {"pacman_m", pacman_m},
              {"m_window_reward", m_window_reward}, {"m_window_episodes", m_window_episodes}};
    if (!rollout.is_null()) j["rollout"] = rollout;
    return j;
  }
  void Load(const Json& j, const std::string& source) {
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
};

// The model being trained and what it runs with.
class Trainer {
 public:
  Trainer(const eqa::Dataset& data, nn::MultitaskCnn cnn, RlModel model, const RlConfig& cfg,
          const RlInputs& in, dist::Group* group)
      : data_(data), model_(model), cfg_(cfg), worlds_(data.houses, data.config.agent, cnn->config().image_size),
        fx_(cnn, cfg.threads), group_(group),
        seed_(dist::RankSeed(cfg.seed, group)) {
    torch::set_num_threads(cfg.threads);
    torch::manual_seed(cfg.seed);
    state_.curriculum = task::Curriculum(cfg.curriculum);
    state_.pacman_m = cfg.pacman_m0;
    const nn::PolicyConfig scratch = SizedForData(nn::PolicyConfig(), data, cnn);
    agent::AgentCheckpoints ckpt;
    agent::LoadOptions load;
    const agent::DatasetWords words = agent::WordsOf(data, "the dataset (--data)");
    load.words = words;
    // An input the run does not use would still be recorded as if it had.
    if (model != RlModel::kMaster && !in.subpolicies.empty())
      ThrowInputError("--subpolicies", in.subpolicies, "only the master's RL runs sub-policies");
    if (model == RlModel::kSubPolicies && !in.vqa.empty())
      ThrowInputError("--vqa", in.vqa, "a sub-policy's reward does not use the VQA model");
    switch (model) {
      case RlModel::kSubPolicies:
        if (!in.init.empty()) {
          ckpt.subpolicies = in.init;
          load.without_master = true;
          bundle_ = agent::LoadAgent("nmc", ckpt, load).policies;
        } else {
          bundle_.subpolicies = nn::SubPolicies(scratch);
        }
        bundle_.vocab = data.vocab;  // what its checkpoint records
        module_ = bundle_.subpolicies.ptr();
        trained_ = bundle_.subpolicies->task(cfg.task).ptr();
        break;
      case RlModel::kMaster:
        if (in.subpolicies.empty() && !cfg.master_ideal_subpolicies)
          ThrowInputError("--subpolicies", "subpolicies", "the master needs sub-policies to run");
        ckpt.master = in.init;
        ckpt.subpolicies = in.subpolicies;
        load.without_master = in.init.empty();
        load.without_subpolicies = in.subpolicies.empty();
        bundle_ = agent::LoadAgent("nmc", ckpt, load).policies;
        if (in.init.empty()) {
          bundle_.master = nn::MasterPolicy(scratch);
          bundle_.vocab = data.vocab;
        }
        module_ = trained_ = bundle_.master.ptr();
        break;
      case RlModel::kPacman:
        if (in.init.empty())
          ThrowInputError("--init", "init", "PACMAN's REINFORCE starts from a BC checkpoint");
        ckpt.pacman = in.init;
        bundle_ = agent::LoadAgent("pacman", ckpt, load).policies;
        module_ = trained_ = bundle_.pacman.ptr();
        break;
    }
    if (model != RlModel::kSubPolicies) {
      if (in.vqa.empty()) ThrowInputError("--vqa", "vqa", "the answer reward needs the VQA model");
      vqa_ = agent::LoadVqa(in.vqa, words);
    }
    const double lr = model == RlModel::kPacman ? cfg.pacman_lr : cfg.lr;
    opt_ = std::make_unique<torch::optim::Adam>(trained_->parameters(), torch::optim::AdamOptions(lr));
    value_params_ = ValueParameters(*trained_);
    if (!value_params_.empty())
      value_opt_ = std::make_unique<torch::optim::Adam>(value_params_,
                                                        torch::optim::AdamOptions(cfg.lr));
    warmup_ = model != RlModel::kPacman && !in.init.empty() ? cfg.value_warmup_updates : 0;
    BuildPools();
  }

  dist::Group* group() const { return group_; }
  bool main() const { return !group_ || group_->main(); }
  // A count over the group (this rank's alone without one).
  int64_t Total(int64_t x) const {
    return group_ ? static_cast<int64_t>(group_->Sum(static_cast<double>(x))) : x;
  }

  RunState& state() { return state_; }
  torch::nn::Module& module() { return *module_; }
  torch::optim::Optimizer& optimizer() { return *opt_; }
  int64_t Budget() const { return cfg_.env_steps; }

  // One rollout of a batch of episodes and one update from it; returns the
  // env steps it took.
  int64_t Update() {
    if (NStep()) return UpdateNStep();
    const uint64_t u = static_cast<uint64_t>(state_.updates);
    Rng rng(DeriveSeed(seed_, kSpawnStream + u));
    torch::manual_seed(DeriveSeed(seed_, kTorchStream + u));
    const auto ts = Clock::now();
    const std::vector<agent::EpisodeSpec> specs = TrainSpecs(&rng);
    const double spawn_s = Since(ts);  // target fields built for new goals
    agent::ExecutorConfig ec = Executor(true);
    ec.seed = DeriveSeed(seed_, kActionStream + u);
    std::vector<EpisodeSteps> steps(specs.size());
    for (size_t i = 0; i < specs.size(); ++i) steps[i].record = specs[i].record;
    module_->eval();
    const auto t0 = Clock::now();
    const agent::FeatureStats f0 = fx_.stats();
    const std::vector<task::Trace> traces = agent::RunEpisodes(
        Agent(), specs, Vqa(), &fx_, ec, false,
        Recorder(Kind(), cfg_.task, [&](int ep) -> EpisodeSteps& { return steps[ep]; }));
    const double rollout_s = Since(t0);
    const double feature_s = FeatureSeconds(f0);
    const auto t1 = Clock::now();
    int64_t taken = 0;
    for (const task::Trace& t : traces) taken += static_cast<int64_t>(t.actions.size()) + t.stopped;
    taken = Total(taken);
    // Eval mode for the update too: the policies' only mode-dependent
    // layers are BC's dropout, and the update must score the actions with
    // the policy that sampled them.
    Json h = model_ == RlModel::kPacman ? PacmanUpdate(specs, traces, steps)
                                        : ActorCriticUpdate(specs, traces, steps);
    return EndUpdate(std::move(h), taken,
                     {{"total", Since(ts)}, {"spawns", spawn_s}, {"rollout", rollout_s},
                      {"features", feature_s}, {"learn", Since(t1)}});
  }

  // Counts an update's env steps and appends its history entry.
  int64_t EndUpdate(Json h, int64_t taken, Json seconds) {
    state_.env_steps += taken;
    ++state_.updates;
    h["seconds"] = std::move(seconds);
    h["update"] = state_.updates;
    h["env_steps"] = state_.env_steps;
    state_.history.push_back(std::move(h));
    return taken;
  }

  // Render and CNN seconds of the feature pipeline since `f0`.
  double FeatureSeconds(const agent::FeatureStats& f0) const {
    const agent::FeatureStats f = fx_.stats();
    return f.render_s + f.cnn_s - f0.render_s - f0.cnn_s;
  }

  // Success (sub-policies) or accuracy (master, PACMAN) on validation with
  // greedy actions; appended to the evaluations.
  Json Evaluate() {
    module_->eval();
    Json e = {{"env_steps", state_.env_steps}, {"updates", state_.updates}};
    const agent::ExecutorConfig ec = Executor(false);
    if (model_ == RlModel::kSubPolicies) {
      for (const auto& [name, specs] : {std::make_pair("suitable_room", &val_suitable_),
                                        std::make_pair("expert_step", &val_expert_)}) {
        const auto traces = Run(*specs, ec, false);
        if (!main()) continue;
        const auto s = agent::ScoreSubgoals(data_, *specs, traces);
        const int t = static_cast<int>(cfg_.task);
        e[std::string("success_") + name] = s[t].Rate();
        e[std::string("episodes_") + name] = s[t].episodes;
      }
    } else {
      const auto traces = Run(val_eqa_, ec, true);
      if (main())
        for (const auto& [k, m] : agent::ScoreEqa(data_, val_eqa_, traces)) e["T-" + std::to_string(k)] = m.ToJson();
    }
    // The other ranks keep the entry without scores: every rank's run state
    // takes the same turns.
    state_.evaluations.push_back(e);
    return e;
  }

  // Episodes on validation: in a group over the ranks, traces on rank 0.
  std::vector<task::Trace> Run(const std::vector<agent::EpisodeSpec>& specs, const agent::ExecutorConfig& ec,
                               bool answer) {
    if (!group_) return agent::RunEpisodes(Agent(), specs, answer ? Vqa() : nullptr, &fx_, ec);
    std::vector<task::Trace> traces = dist::RunEpisodesSharded(*group_, Agent(), specs, &fx_, ec);
    if (answer && main()) agent::AnswerEpisodes(specs, *Vqa(), &fx_, ec.top_answers, &traces);
    return traces;
  }

  std::pair<int64_t, int64_t> RecordSuccesses(const std::vector<bool>& mine) {
    return RecordEpisodeSuccesses(mine, state_.env_steps, group_, &state_.curriculum);
  }

  Json CheckpointConfig() const {
    const nn::PolicyConfig& pc = model_ == RlModel::kSubPolicies ? bundle_.subpolicies->config()
                                 : model_ == RlModel::kMaster    ? bundle_.master->config()
                                                                 : bundle_.pacman->config();
    return {{"policy", nn::PolicyConfigToJson(pc)}, {"vocab", bundle_.vocab.ToJson()}};
  }

 private:
  // The agent being trained, sharing the trained modules.
  agent::LoadedAgent Agent() const {
    return {model_ == RlModel::kPacman ? "pacman" : "nmc", bundle_};
  }
  agent::VqaBundle* Vqa() {
    return model_ == RlModel::kSubPolicies ? nullptr : &vqa_;
  }

  agent::ExecutorConfig Executor(bool sample) const {
    agent::ExecutorConfig ec;
    ec.sample = sample;
    ec.sample_subpolicies = false;
    ec.ideal_subpolicies = model_ == RlModel::kMaster && cfg_.master_ideal_subpolicies;
    ec.batch = cfg_.episodes_per_update;
    ec.warm_start = cfg_.warm_start;
    ec.rewards = cfg_.rewards;
    if (model_ == RlModel::kMaster) {
      ec.rewards.progress_per_step = cfg_.master_progress_per_step;
      ec.rewards.collision = 0;  // the master's shaping is progress only (paper)
    } else if (model_ == RlModel::kPacman) {
      ec.rewards.progress_per_step = cfg_.pacman_progress_per_step;
      ec.rewards.collision = 0;  // EQA: collisions cost nothing
    }
    ec.seed = cfg_.seed;
    return ec;
  }

  void BuildPools() {
    for (const eqa::QuestionRecord& r : data_.questions) {
      if (data_.SplitOf(r.question) != eqa::Split::kTrain) continue;
      train_questions_.push_back(&r);
      for (size_t k = 0; k < r.plan.steps.size(); ++k) {
        const int sg = r.plan.steps[k].subgoal;
        if (sg != expert::kAnswerId && expert::SubgoalTask(sg) == cfg_.task)
          train_steps_.push_back({&r, static_cast<int>(k)});
      }
    }
    if (train_questions_.empty()) ThrowInputError("dataset", "train", "has no questions");
    if (model_ == RlModel::kSubPolicies) {
      if (train_steps_.empty())
        ThrowInputError("dataset", "plans", std::string("no train plan step of task ") +
                                                expert::TaskName(cfg_.task));
      auto first = [&](std::vector<agent::EpisodeSpec> v) {
        if (static_cast<int>(v.size()) > cfg_.eval_max_episodes) v.resize(cfg_.eval_max_episodes);
        return v;
      };
      val_suitable_ = first(agent::SubgoalEpisodes(data_, eqa::Split::kVal, worlds_, &targets_,
                                                   task::SpawnMode::kSuitableRoom, cfg_.task,
                                                   cfg_.seed));
      val_expert_ = first(agent::SubgoalEpisodes(data_, eqa::Split::kVal, worlds_, &targets_,
                                                 task::SpawnMode::kExpert, cfg_.task));
    } else {
      val_eqa_ = agent::EqaEpisodes(data_, eqa::Split::kVal, worlds_);
      if (static_cast<int>(val_eqa_.size()) > cfg_.eval_max_episodes)
        val_eqa_.resize(cfg_.eval_max_episodes);
      // One connMap per question for every evaluation, rollout and score.
      for (agent::EpisodeSpec& s : val_eqa_) s.distance = DistanceOf(s.record);
    }
  }

  std::shared_ptr<const task::TargetDistance> DistanceOf(const eqa::QuestionRecord* r) {
    auto& d = distances_[r];
    if (!d) d = std::make_shared<const task::TargetDistance>(worlds_.Of(r->question.house).nav(), *r);
    return d;
  }

  // The batch's spawns under the curriculum.
  std::vector<agent::EpisodeSpec> TrainSpecs(Rng* rng) {
    std::vector<agent::EpisodeSpec> specs(cfg_.episodes_per_update);
    for (agent::EpisodeSpec& s : specs) s = DrawSpec(rng);
    return specs;
  }

  // One training spawn under the curriculum: a plan step of the task
  // (sub-policies) or a question (master, PACMAN).
  agent::EpisodeSpec DrawSpec(Rng* rng) {
    agent::EpisodeSpec s;
    if (model_ == RlModel::kSubPolicies) {
      const auto& [r, k] = train_steps_[rng->UniformInt(0, static_cast<int>(train_steps_.size()) - 1)];
      const int index = state_.curriculum.SampleIndex(r->plan.steps[k].start, r->plan.steps[k].end, rng);
      return SubgoalSpec(r, k, index);
    }
    const eqa::QuestionRecord* r =
        train_questions_[rng->UniformInt(0, static_cast<int>(train_questions_.size()) - 1)];
    const int last = r->path.size() - 1;
    if (model_ == RlModel::kMaster) return EqaSpec(r, state_.curriculum.SampleIndex(0, last, rng));
    // EQA's curriculum: max(3, floor(m L)) actions before the end.
    const int back = std::max(3, static_cast<int>(std::floor(state_.pacman_m * r->path.size())));
    return EqaSpec(r, expert::SpawnIndexBeforeEnd(r->path, back));
  }

  agent::EpisodeSpec SubgoalSpec(const eqa::QuestionRecord* r, int k, int spawn_index) {
    const expert::PlanStep& st = r->plan.steps[k];
    const env::HouseWorld& w = worlds_.Of(r->question.house);
    agent::EpisodeSpec s;
    s.record = r;
    s.world = &w;
    s.subgoal = st.subgoal;
    s.plan_step = k;
    s.spawn_index = spawn_index;
    s.target = targets_.Get(w.nav(), task::GoalOfPlanStep(w.house(), *r, st));
    return s;
  }
  agent::EpisodeSpec EqaSpec(const eqa::QuestionRecord* r, int spawn_index) {
    agent::EpisodeSpec s;
    s.record = r;
    s.world = &worlds_.Of(r->question.house);
    s.distance = DistanceOf(r);
    s.spawn_index = spawn_index;
    return s;
  }

  // A training spec in a checkpoint: its question's index in the dataset,
  // plan step (sub-policies) and spawn.
  Json SpecToJson(const agent::EpisodeSpec& s) const {
    return {{"question", s.record - data_.questions.data()}, {"plan_step", s.plan_step},
            {"spawn_index", s.spawn_index}};
  }
  agent::EpisodeSpec SpecFromJson(const Json& j) {
    const JsonReader r(j, "RL checkpoint's persistent rollout");
    const int q = r.IntIn("question", 0, static_cast<int>(data_.questions.size()) - 1);
    const eqa::QuestionRecord* rec = &data_.questions[q];
    const int spawn = r.IntIn("spawn_index", 0, rec->path.size() - 1);
    if (model_ != RlModel::kSubPolicies) return EqaSpec(rec, spawn);
    return SubgoalSpec(rec, r.IntIn("plan_step", 0, static_cast<int>(rec->plan.steps.size()) - 1), spawn);
  }

  agent::DecisionBatch::Model Kind() const {
    return model_ == RlModel::kSubPolicies ? agent::DecisionBatch::Model::kSubPolicy
           : model_ == RlModel::kMaster    ? agent::DecisionBatch::Model::kMaster
                                           : agent::DecisionBatch::Model::kPlanner;
  }
  bool NStep() const { return cfg_.rollout == RlRollout::kNStep && model_ != RlModel::kPacman; }
  bool Success(const task::Trace& t) const {
    return model_ == RlModel::kSubPolicies ? t.success : t.truth_rank == 1;
  }

  // The rewards of decisions `e` (one episode's, or in n-step rollouts a
  // piece of one) from the episode's trace: a sub-policy's, one per action
  // and for its stop; the master's, the shaped rewards of the actions its
  // subgoal took (the connMap progress over the master step), plus the
  // answer's on the episode's last decision when it `ended`.
  std::vector<double> DecisionRewards(const EpisodeSteps& e, const task::Trace& t, bool ended) const {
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

  // Sub-policy or master, complete episodes: GAE over each episode's
  // decisions and one actor-critic step.
  Json ActorCriticUpdate(const std::vector<agent::EpisodeSpec>& specs,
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

  // One actor-critic step from decisions `steps` (episodes or pieces of
  // them, each from its own h0) with their advantages (normalised here if
  // asked) and returns; critic only during the warm-up.
  Json Learn(const std::vector<EpisodeSteps>& steps, std::vector<std::vector<double>>* adv,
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
      if (group_) {
        group_->AllReduceGradients(params);
        const std::vector<double> sums = group_->SumDoubles({ls.policy, ls.value, ls.entropy});
        ls.policy = sums[0];
        ls.value = sums[1];
        ls.entropy = sums[2];
      }
      if (cfg_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(params, cfg_.grad_clip);
      opt.step();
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

  torch::Tensor MasterQuestions(const std::vector<std::string>& texts) {
    torch::Tensor tok, len;
    agent::EncodeQuestions(bundle_.vocab, texts, &tok, &len);
    return bundle_.master->EncodeQuestion(tok, len);
  }

  // ---- n-step rollouts over persistent environments ----

  agent::PersistentRollout& Persistent() {
    if (persistent_) return *persistent_;
    agent::ExecutorConfig ec = Executor(true);
    ec.seed = DeriveSeed(seed_, kActionStream);  // episode s: DeriveSeed(this, s)
    persistent_ = std::make_unique<agent::PersistentRollout>(
        Agent(), cfg_.episodes_per_update, &fx_, ec, Kind(), cfg_.task,
        [this](int, int64_t serial) {
          Rng rng(DeriveSeed(seed_, kNStepSpawnStream + static_cast<uint64_t>(serial)));
          return DrawSpec(&rng);
        },
        Recorder(Kind(), cfg_.task, [this](int slot) -> EpisodeSteps& { return PieceOf(slot); }));
    if (!state_.rollout.is_null())
      persistent_->Load(RankRollout(), [this](const Json& j) { return SpecFromJson(j); });
    return *persistent_;
  }

  // The piece of slot's current episode that this segment records.
  EpisodeSteps& PieceOf(int slot) {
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

  // The critic at the cut of pieces `cut` (episodes that go on): one
  // no-grad pass over each piece's last decision and the state it waits at.
  std::vector<double> CutValues(const std::vector<int>& cut) {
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

  // One segment of n decisions per environment and one update from it.
  int64_t UpdateNStep() {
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
    const double rollout_s = Since(ts);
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
                     {{"total", Since(ts)}, {"rollout", rollout_s}, {"features", feature_s},
                      {"learn", Since(t1)}});
  }

 public:
  // Before a checkpoint: the environments in flight go into the run state.
  // In a group every rank calls it (rank 0 gets each rank's environments,
  // as {"ranks": [...]}, in rank order).
  void SaveRollout() {
    if (!persistent_) return;
    const Json mine = persistent_->Save([this](const agent::EpisodeSpec& sp) { return SpecToJson(sp); });
    if (!group_) {
      state_.rollout = mine;
      return;
    }
    Json ranks = Json::array();
    for (const std::string& part : group_->GatherToMain(mine.dump())) ranks.push_back(Json::parse(part));
    if (main()) state_.rollout = {{"ranks", ranks}};
  }

 private:
  // This rank's saved environments; a checkpoint of another group size is
  // refused (its environments are not this group's).
  Json RankRollout() const {
    const int world = group_ ? group_->size() : 1;
    const bool grouped = state_.rollout.is_object() && state_.rollout.contains("ranks");
    const int saved = grouped ? static_cast<int>(state_.rollout["ranks"].size()) : 1;
    if (saved != world)
      ThrowInputError("RL checkpoint", "state.rl.rollout",
                      "holds the environments of " + std::to_string(saved) + " rank(s); resume it with " +
                          std::to_string(saved) + " (this run has " + std::to_string(world) + ")");
    return grouped ? state_.rollout["ranks"][group_ ? group_->rank() : 0] : state_.rollout;
  }
 public:

 private:
  // PACMAN by REINFORCE as EQA's code: returns with gamma over the actions,
  // advantage against a moving average of episode reward, planner and
  // controller losses each averaged over their own decisions.
  Json PacmanUpdate(const std::vector<agent::EpisodeSpec>& specs,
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
    if (!group_) {
      if (loss.requires_grad()) Step(*opt_, loss, trained_->parameters(), cfg_.grad_clip);
    } else if (plan_decisions + ctrl_decisions > 0) {
      opt_->zero_grad();
      if (loss.requires_grad()) loss.backward();
      group_->AllReduceGradients(trained_->parameters());
      if (cfg_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(trained_->parameters(), cfg_.grad_clip);
      opt_->step();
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

  const eqa::Dataset& data_;
  RlModel model_;
  RlConfig cfg_;
  env::Worlds worlds_;
  agent::FeatureExtractor fx_;
  agent::PolicyBundle bundle_;
  agent::VqaBundle vqa_;
  std::shared_ptr<torch::nn::Module> module_, trained_;
  std::unique_ptr<torch::optim::Adam> opt_, value_opt_;
  std::vector<torch::Tensor> value_params_;
  int warmup_ = 0;
  dist::Group* group_ = nullptr;
  uint64_t seed_ = 0;  // this rank's training streams (the run's seed on rank 0; eval keeps cfg_.seed)
  task::TargetCache targets_;
  std::map<const eqa::QuestionRecord*, std::shared_ptr<const task::TargetDistance>> distances_;
  std::vector<const eqa::QuestionRecord*> train_questions_;
  std::vector<std::pair<const eqa::QuestionRecord*, int>> train_steps_;
  std::vector<agent::EpisodeSpec> val_suitable_, val_expert_, val_eqa_;
  RunState state_;
  // n-step rollouts: the environments, and this segment's decisions.
  std::unique_ptr<agent::PersistentRollout> persistent_;
  std::vector<EpisodeSteps> pieces_;
  std::map<int, int> current_;  // slot -> its piece in pieces_
};

std::string KindOf(RlModel m) {
  return agent::PolicyKindName(m == RlModel::kSubPolicies ? agent::PolicyKind::kSubPolicies
                               : m == RlModel::kMaster    ? agent::PolicyKind::kMaster
                                                          : agent::PolicyKind::kPacman);
}

}  // namespace

RlReport TrainRl(const eqa::Dataset& data, nn::MultitaskCnn cnn, RlModel model,
                 const RlConfig& cfg, const RlInputs& in, const std::string& out, bool resume,
                 bool progress, dist::Group* group) {
  Trainer tr(data, cnn, model, cfg, in, group);
  const bool main = tr.main();
  progress = progress && main;
  // Every rank must take the same turns: what rank 0 sees on disk decides.
  auto agreed = [&](bool mine) {
    if (!group) return mine;
    const double n = group->Sum(mine ? 1.0 : 0.0);
    if (n != 0 && n != group->size())
      throw std::runtime_error("ranks disagree on what is on disk under " + out +
                               ": run every rank on one shared file system");
    return mine;
  };
  const std::string kind = KindOf(model);
  const std::string last = out + ".last";
  RunState& st = tr.state();
  // What the run reads, by checksum: a resume on other inputs would mix
  // two experiments (and a record naming only paths would not say so).
  // The paths stay beside the checksums (scripts and Fig. 3 read them).
  Json inputs = RecordInputs(data.checksum, {{"init", in.init},
                                             {"subpolicies", in.subpolicies},
                                             {"vqa", in.vqa},
                                             {"cnn", in.cnn}});
  inputs["init"] = in.init;
  inputs["subpolicies"] = in.subpolicies;
  inputs["vqa"] = in.vqa;
  if (agreed(resume && std::filesystem::exists(last))) {
    const nn::Checkpoint c = nn::LoadCheckpoint(last, kind, &tr.module());
    nn::DeserializeOptimizer(c.optimizer, &tr.optimizer());
    if (!c.state.contains("rl")) ThrowInputError(last, "state.rl", "is not an RL checkpoint");
    // A run resumed under other settings or inputs would mix two
    // experiments; how long it runs and how it is checkpointed may change.
    CheckSameRun(last, c.state, "rl_config", RlConfigToJson(cfg),
                 {"env_steps", "threads", "checkpoint_every"}, inputs);
    if (c.state.value("model", std::string()) != RlModelName(model))
      ThrowInputError(last, "state.model", "holds a '" + c.state.value("model", std::string()) +
                                               "' run, not '" + RlModelName(model) + "'");
    st.Load(c.state.at("rl"), last);
    if (progress)
      std::fprintf(stderr, "resuming %s at update %d (%lld env steps)\n", last.c_str(), st.updates,
                   static_cast<long long>(st.env_steps));
  }
  if (group) group->BroadcastModule(tr.module());  // one start on every rank
  auto save = [&](const std::string& path) {
    tr.SaveRollout();  // in a group, on every rank
    if (!main) return;  // rank 0 writes
    nn::Checkpoint c;
    c.kind = kind;
    c.config = tr.CheckpointConfig();
    c.state = {{"rl", st.ToJson()}, {"rl_config", RlConfigToJson(cfg)}, {"inputs", inputs},
               {"model", RlModelName(model)}};
    c.optimizer = nn::SerializeOptimizer(tr.optimizer());
    nn::SaveCheckpoint(path, tr.module(), c);
  };
  auto write_history = [&] {
    if (!main) return;
    SaveJsonFile(out + ".history.json",
                 {{"model", RlModelName(model)}, {"task", static_cast<int>(cfg.task)}, {"config", RlConfigToJson(cfg)},
                  {"inputs", inputs}, {"updates", st.history}, {"evaluations", st.evaluations},
                  {"curriculum", st.curriculum.ToJson()}});
  };
  RlReport rep;
  const auto t0 = Clock::now();
  const int64_t start_steps = st.env_steps;
  if (st.updates == 0 && st.evaluations.empty()) {
    tr.Evaluate();  // the starting point of the curve
    st.next_eval = cfg.eval_every;
  }
  ProgressBar bar(std::string("rl ") + RlModelName(model) + " env steps", cfg.env_steps, progress);
  bar.Add(std::min(st.env_steps, cfg.env_steps));
  while (st.env_steps < cfg.env_steps) {
    const int64_t taken = tr.Update();
    bar.Add(std::min(taken, std::max<int64_t>(0, cfg.env_steps - (st.env_steps - taken))));
    if (cfg.eval_every > 0 && st.env_steps >= st.next_eval && st.env_steps < cfg.env_steps) {
      tr.Evaluate();
      st.next_eval += cfg.eval_every;
    }
    if (st.updates % cfg.checkpoint_every == 0) {
      save(last);
      write_history();
    }
  }
  bar.Finish();
  const bool final_done = !st.evaluations.empty() &&
                          st.evaluations.back().value("env_steps", int64_t{-1}) == st.env_steps;
  // A re-run of a finished run changes nothing, so it writes nothing.
  const bool finished_before =
      agreed(st.env_steps == start_steps && final_done && std::filesystem::exists(out));
  if (!final_done) tr.Evaluate();
  if (!finished_before) {
    save(out);
    save(last);
    write_history();
  }
  rep.env_steps = st.env_steps;
  rep.updates = st.updates;
  rep.seconds = Since(t0);
  rep.steps_per_s = rep.seconds > 0 ? (st.env_steps - start_steps) / rep.seconds : 0;
  rep.trained = st.env_steps > start_steps;
  rep.history = st.evaluations;
  if (group) {
    rep.world_size = group->size();
    rep.effective_batch = cfg.episodes_per_update * group->size();
    group->Barrier();  // the checkpoint is on disk before any rank goes on
  }
  return rep;
}

std::pair<int64_t, int64_t> RecordEpisodeSuccesses(const std::vector<bool>& mine, int64_t env_steps,
                                                   dist::Group* group, task::Curriculum* curriculum) {
  std::vector<std::vector<double>> all;
  if (group) {
    all = group->AllGather(std::vector<double>(mine.begin(), mine.end()));
  } else {
    all.emplace_back(mine.begin(), mine.end());
  }
  int64_t n = 0, ok = 0;
  for (const std::vector<double>& rank : all)
    for (double x : rank) {
      curriculum->Record(x != 0, env_steps);
      ++n;
      ok += x != 0;
    }
  return {n, ok};
}

std::vector<double> PacmanReturns(const std::vector<double>& action_rewards, bool stopped,
                                  bool correct, double success, double gamma, double* total) {
  std::vector<double> r = action_rewards;
  r.push_back(stopped && correct ? success : 0.0);  // at the stop
  *total = 0;
  for (double x : r) *total += x;
  return task::DiscountedReturns(r, gamma);
}

double BenchSubpolicyRl(const eqa::Dataset& data, nn::MultitaskCnn cnn, const RlConfig& cfg,
                        const std::string& init, int updates, dist::Group* group,
                        double* seconds_per_update) {
  RlInputs in;
  in.init = init;
  Trainer tr(data, cnn, RlModel::kSubPolicies, cfg, in, group);
  if (group) group->BroadcastModule(tr.module());
  for (int i = 0; i < 2; ++i) tr.Update();  // warm-up: first-call costs, target fields
  if (group) group->Barrier();
  const auto t0 = Clock::now();
  int64_t steps = 0;
  for (int i = 0; i < updates; ++i) steps += tr.Update();  // every rank's (Update sums them)
  const double s = Since(t0);
  if (seconds_per_update) *seconds_per_update = s / updates;
  return steps / s;
}

}  // namespace nmc::train
