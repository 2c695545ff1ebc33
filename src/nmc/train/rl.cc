// RL's settings, the run loop (resume, checkpoints, evaluations) and the
// benchmark; the trainer itself is in rl_trainer.h and its files.
#include "nmc/train/rl.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "nmc/core/progress.h"
#include "nmc/core/stopwatch.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/task/advantage.h"
#include "nmc/train/rl_trainer.h"
#include "nmc/train/run_record.h"

namespace nmc::train {

const EnumNames<RlRollout>& RlRolloutNames() {
  static const EnumNames<RlRollout> names = {{RlRollout::kEpisodes, "episodes"},
                                             {RlRollout::kNStep, "n-step"},
                                             {RlRollout::kRefill, "refill"}};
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
                "environments, bootstrapped by the critic; refill: complete episodes over "
                "persistent environments, an update every episodes_per_update ended ones, "
                "drained before each checkpoint (sub-policies, master; PACMAN: episodes)")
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

using rl_internal::RunState;
using rl_internal::Trainer;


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
  const std::string kind = agent::PolicyKindName(model);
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
    CheckRunKind(last, c.state, "rl");
    // A run resumed under other settings or inputs would mix two
    // experiments; how long it runs and how it is checkpointed may change.
    CheckSameRun(last, c.state, "rl_config", RlConfigToJson(cfg),
                 {"env_steps", "threads", "checkpoint_every"}, inputs);
    if (c.state.value("model", std::string()) != agent::PolicyKindName(model))
      ThrowInputError(last, "state.model", "holds a '" + c.state.value("model", std::string()) +
                                               "' run, not '" + agent::PolicyKindName(model) + "'");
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
               {"model", agent::PolicyKindName(model)}};
    c.optimizer = nn::SerializeOptimizer(tr.optimizer());
    nn::SaveCheckpoint(path, tr.module(), c);
  };
  auto write_history = [&] {
    if (!main) return;
    SaveJsonFile(out + ".history.json",
                 {{"model", agent::PolicyKindName(model)}, {"task", static_cast<int>(cfg.task)}, {"config", RlConfigToJson(cfg)},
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
  ProgressBar bar(std::string("rl ") + agent::PolicyKindName(model) + " env steps", cfg.env_steps, progress);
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
  rep.seconds = SecondsSince(t0);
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
  const double s = SecondsSince(t0);
  if (seconds_per_update) *seconds_per_update = s / updates;
  return steps / s;
}

}  // namespace nmc::train
