// The RL trainer: its model, one update's rollout, evaluation on val.
#include "nmc/core/stopwatch.h"
#include "nmc/train/rl_trainer.h"

#include <cmath>

#include "nmc/dist/config.h"
#include "nmc/dist/episodes.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/train/bc.h"

namespace nmc::train::rl_internal {

namespace {

std::vector<torch::Tensor> ValueParameters(torch::nn::Module& m) {
  std::vector<torch::Tensor> out;
  for (const auto& kv : m.named_parameters())
    if (kv.key().rfind("value.", 0) == 0) out.push_back(kv.value());
  return out;
}

}  // namespace

Trainer::Trainer(const eqa::Dataset& data, nn::MultitaskCnn cnn, RlModel model, const RlConfig& cfg,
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

int64_t Trainer::Update() {
  if (NStep()) return UpdateNStep();
  if (Refill()) return UpdateRefill();
  const uint64_t u = static_cast<uint64_t>(state_.updates);
  Rng rng(DeriveSeed(seed_, kSpawnStream + u));
  torch::manual_seed(DeriveSeed(seed_, kTorchStream + u));
  const auto ts = Clock::now();
  const std::vector<agent::EpisodeSpec> specs = TrainSpecs(&rng);
  const double spawn_s = SecondsSince(ts);  // target fields built for new goals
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
  const double rollout_s = SecondsSince(t0);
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
                   {{"total", SecondsSince(ts)}, {"spawns", spawn_s}, {"rollout", rollout_s},
                    {"features", feature_s}, {"learn", SecondsSince(t1)}});
}

int64_t Trainer::EndUpdate(Json h, int64_t taken, Json seconds) {
  state_.env_steps += taken;
  ++state_.updates;
  h["seconds"] = std::move(seconds);
  h["update"] = state_.updates;
  h["env_steps"] = state_.env_steps;
  state_.history.push_back(std::move(h));
  return taken;
}

Json Trainer::Evaluate() {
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

std::vector<task::Trace> Trainer::Run(const std::vector<agent::EpisodeSpec>& specs, const agent::ExecutorConfig& ec,
                                      bool answer) {
  if (!group_) return agent::RunEpisodes(Agent(), specs, answer ? Vqa() : nullptr, &fx_, ec);
  std::vector<task::Trace> traces = dist::RunEpisodesSharded(*group_, Agent(), specs, &fx_, ec);
  if (answer && main()) agent::AnswerEpisodes(specs, *Vqa(), &fx_, ec.top_answers, &traces);
  return traces;
}

Json Trainer::CheckpointConfig() const {
  const nn::PolicyConfig& pc = model_ == RlModel::kSubPolicies ? bundle_.subpolicies->config()
                               : model_ == RlModel::kMaster    ? bundle_.master->config()
                                                               : bundle_.pacman->config();
  return {{"policy", nn::PolicyConfigToJson(pc)}, {"vocab", bundle_.vocab.ToJson()}};
}

agent::ExecutorConfig Trainer::Executor(bool sample) const {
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

agent::DecisionBatch::Model Trainer::Kind() const {
  return model_ == RlModel::kSubPolicies ? agent::DecisionBatch::Model::kSubPolicy
         : model_ == RlModel::kMaster    ? agent::DecisionBatch::Model::kMaster
                                         : agent::DecisionBatch::Model::kPlanner;
}

void Trainer::SaveRollout() {
  if (!persistent_) return;
  // Refill rollouts are drained before a checkpoint: only the serials go on.
  const Json mine = Refill() ? Json{{"next_serial", persistent_->next_serial()}}
                             : persistent_->Save([this](const agent::EpisodeSpec& sp) { return SpecToJson(sp); });
  if (!group_) {
    state_.rollout = mine;
    return;
  }
  Json ranks = Json::array();
  for (const std::string& part : group_->GatherToMain(mine.dump())) ranks.push_back(Json::parse(part));
  if (main()) state_.rollout = {{"ranks", ranks}};
}

Json Trainer::RankRollout() const {
  const int world = group_ ? group_->size() : 1;
  const bool grouped = state_.rollout.is_object() && state_.rollout.contains("ranks");
  const int saved = grouped ? static_cast<int>(state_.rollout["ranks"].size()) : 1;
  if (saved != world)
    ThrowInputError("RL checkpoint", "state.rl.rollout",
                    "holds the environments of " + std::to_string(saved) + " rank(s); resume it with " +
                        std::to_string(saved) + " (this run has " + std::to_string(world) + ")");
  return grouped ? state_.rollout["ranks"][group_ ? group_->rank() : 0] : state_.rollout;
}

}  // namespace nmc::train::rl_internal
