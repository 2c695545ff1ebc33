#include "nmc/train/dagger.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "nmc/agent/executor.h"
#include "nmc/agent/models.h"
#include "nmc/core/check.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/nn/adamax.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/train/run_record.h"

namespace nmc::train {

namespace {
using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

const FieldTable<DaggerConfig>& DaggerConfigFields() {
  using C = DaggerConfig;
  static const FieldTable<C> t =
      FieldTable<C>("DaggerConfig", "DAgger setting")
          .Section("bc", &C::bc, BcConfigFields(),
                   "the retraining (batch, lr, optimizer, threads, seed; epochs unused)")
          .Int("iterations", &C::iterations, 0, 1000, "rollout, relabel and retrain rounds after BC")
          .Int("epochs_per_iteration", &C::epochs_per_iteration, 1, 1000,
               "passes over the aggregate after each round's rollouts")
          .Real("beta", &C::beta, Range::Closed(0, 1),
                "round 1's expert mix: probability that an action is the expert's")
          .Real("beta_decay", &C::beta_decay, Range::Closed(0, 1),
                "round i mixes beta * beta_decay^(i-1)")
          .Bool("sample", &C::sample, "sample the policy's actions in the rollouts (else argmax)")
          .Bool("suitable_room_spawns", &C::suitable_room_spawns,
                "also roll out from random poses in the subgoal's room, not only the expert's step")
          .Int("episodes_per_round", &C::episodes_per_round, 0, 100000000,
               "rollouts a round, drawn at random from those spawns; 0: all")
          .Bool("relabel_expert_paths", &C::relabel_expert_paths,
                "label the expert paths' states with the relabelling expert too (one teacher)")
          .String("teacher", &C::teacher, {"greedy", "lookahead"},
                  "the relabelling expert: greedy (task::IdealAction) or lookahead "
                  "(task::LookaheadAction)");
  return t;
}
Json DaggerConfigToJson(const DaggerConfig& c) { return DaggerConfigFields().ToJson(c); }
DaggerConfig DaggerConfigFromJson(const JsonReader& r) { return DaggerConfigFields().FromJson(r); }

Json DaggerResumeKey(Json config) {
  for (const char* k : {"threads", "checkpoint_every", "epochs", "policy"}) config["bc"].erase(k);
  return config;
}

double DaggerBeta(const DaggerConfig& c, int iteration) {
  NMC_CHECK(iteration >= 0);
  return iteration == 0 ? 1.0 : c.beta * std::pow(c.beta_decay, iteration - 1);
}

Json LabelledPath::ToJson() const {
  std::vector<double> xz;
  std::vector<int> h;
  for (const sim::Pose& p : poses) {
    xz.push_back(p.x);
    xz.push_back(p.z);
    h.push_back(p.heading);
  }
  return {{"question", question}, {"task", expert::TaskName(task)}, {"argument", argument},
          {"xz", xz}, {"heading", h}, {"prev", prev}, {"labels", labels}};
}

LabelledPath LabelledPath::FromJson(const JsonReader& r) {
  LabelledPath p;
  p.question = r.Int32("question");
  const auto t = expert::TaskNames().Find(r.String("task"));
  if (!t || *t == expert::Task::kAnswer) r.Field("task").Fail("not a sub-policy task");
  p.task = *t;
  p.argument = r.Int32("argument");
  const std::vector<double> xz = r.json().at("xz").get<std::vector<double>>();
  const std::vector<int> h = r.json().at("heading").get<std::vector<int>>();
  p.prev = r.json().at("prev").get<std::vector<int>>();
  p.labels = r.json().at("labels").get<std::vector<int>>();
  if (xz.size() != 2 * h.size() || p.prev.size() != h.size() || p.labels.size() != h.size() ||
      h.empty())
    r.Fail("xz, heading, prev and labels must describe the same non-empty path");
  for (size_t i = 0; i < h.size(); ++i) p.poses.push_back({xz[2 * i], xz[2 * i + 1], h[i]});
  return p;
}

int TeacherAction(const DaggerConfig& c, const task::SubgoalTarget& target, const sim::Pose& pose) {
  return c.teacher == "lookahead" ? task::LookaheadAction(target, pose) : task::IdealAction(target, pose);
}

LabelledPath LabelSubgoalTrace(const DaggerConfig& c, const task::SubgoalTarget& target,
                               const task::Trace& tr, int question) {
  NMC_CHECK_MSG(tr.subgoal >= 0, "not a sub-policy episode's trace");
  NMC_CHECK(tr.poses.size() == tr.actions.size() + 1);
  LabelledPath p;
  p.question = question;
  const agent::SubgoalRun run = agent::SubPolicyOf(tr.subgoal);
  p.task = run.task;
  p.argument = run.argument;
  p.poses = tr.poses;
  for (size_t i = 0; i < tr.poses.size(); ++i) {
    p.prev.push_back(i == 0 ? nn::kStartAction : tr.actions[i - 1]);
    p.labels.push_back(TeacherAction(c, target, tr.poses[i]));
  }
  return p;
}

void AppendLabelledPaths(const std::vector<LabelledPath>& paths, const torch::Tensor& features,
                         const eqa::Dataset& data, PathFeatures* pf,
                         std::vector<agent::DecisionSequence>* seqs) {
  if (paths.empty()) return;
  // Each question's token row in `pf` (a labelled path reads its question's).
  std::map<const eqa::QuestionRecord*, int64_t> row_of;
  for (size_t i = 0; i < pf->records.size(); ++i) row_of.emplace(pf->records[i], i);
  std::vector<int64_t> token_rows;
  int64_t row = pf->features.defined() ? pf->features.size(0) : 0;
  for (const LabelledPath& p : paths) {
    const eqa::QuestionRecord* rec = &data.questions.at(p.question);
    const auto it = row_of.find(rec);
    NMC_CHECK_MSG(it != row_of.end(), "a labelled path of a question outside the aggregate's split");
    agent::DecisionSequence s;
    s.record = static_cast<int>(pf->records.size());
    s.task = p.task;
    s.argument = p.argument;
    for (size_t i = 0; i < p.poses.size(); ++i) {
      s.poses.push_back(static_cast<int>(i));
      s.prev.push_back(p.prev[i]);
      s.targets.push_back(p.labels[i]);
    }
    seqs->push_back(std::move(s));
    pf->records.push_back(rec);
    pf->offset.push_back(row);
    token_rows.push_back(it->second);
    row += static_cast<int64_t>(p.poses.size());
  }
  NMC_CHECK(features.size(0) == row - (pf->features.defined() ? pf->features.size(0) : 0));
  pf->features = pf->features.defined() ? torch::cat({pf->features, features}) : features;
  const torch::Tensor idx = torch::tensor(token_rows, torch::kLong);
  pf->tokens = torch::cat({pf->tokens, pf->tokens.index_select(0, idx)});
  pf->lengths = torch::cat({pf->lengths, pf->lengths.index_select(0, idx)});
}

Json DaggerRound::ToJson() const {
  return {{"iteration", iteration}, {"beta", beta}, {"episodes", episodes},
          {"env_steps", env_steps}, {"decisions", decisions}, {"agreement", agreement},
          {"aggregate", aggregate}, {"train_loss", train.loss}, {"train_accuracy", train.accuracy},
          {"val", val}, {"seconds", seconds}};
}

DaggerRound DaggerRound::FromJson(const JsonReader& r) {
  DaggerRound d;
  d.iteration = r.Int32("iteration");
  d.beta = r.Double("beta");
  d.episodes = r.Int32("episodes");
  d.env_steps = r.Int("env_steps");
  d.decisions = r.Int("decisions");
  d.agreement = r.Double("agreement");
  d.aggregate = r.Int("aggregate");
  d.train.loss = r.Double("train_loss");
  d.train.accuracy = r.Double("train_accuracy");
  d.val = r.json().at("val");
  d.seconds = r.Double("seconds");
  return d;
}

Json DaggerReport::ToJson() const {
  Json r = Json::array();
  for (const DaggerRound& d : rounds) r.push_back(d.ToJson());
  return {{"rounds", r}, {"kept", kept}, {"env_steps", env_steps}, {"seconds", seconds},
          {"config", config}};
}

namespace {

// Greedy success of the sub-policies on every val sub-policy episode, per
// spawn mode and task (the measure of `eval subpolicies`), and its mean
// over both: the score the kept round is chosen by.
Json ValidateSubpolicies(const agent::LoadedAgent& a, const std::vector<agent::EpisodeSpec>& expert,
                         const std::vector<agent::EpisodeSpec>& suitable, const eqa::Dataset& data,
                         agent::FeatureExtractor* fx, const agent::ExecutorConfig& ec, double* score) {
  Json j;
  double sum = 0;
  int n = 0;
  for (const auto& [mode, specs] : {std::pair{"expert-step", &expert}, std::pair{"suitable-room", &suitable}}) {
    const std::vector<task::Trace> traces = agent::RunEpisodes(a, *specs, nullptr, fx, ec);
    const std::vector<agent::TaskSuccess> s = agent::ScoreSubgoals(data, *specs, traces);
    std::vector<int> wrong(nn::kNumSubTasks, 0);
    for (size_t i = 0; i < specs->size(); ++i)
      wrong[static_cast<int>(agent::SubPolicyOf((*specs)[i].subgoal).task)] +=
          traces[i].stopped && !traces[i].success;
    for (int t = 0; t < nn::kNumSubTasks; ++t) {
      const int e = s[t].episodes;
      j[mode][expert::TaskName(static_cast<expert::Task>(t))] = {
          {"success_pct", s[t].Rate()},
          {"stop_elsewhere_pct", e ? 100.0 * wrong[t] / e : 0},
          {"cap_pct", e ? 100.0 * (e - s[t].stopped) / e : 0},
          {"episodes", e}};
      if (e) {
        sum += s[t].Rate();
        ++n;
      }
    }
  }
  *score = n ? sum / n : 0;
  j["mean_success_pct"] = *score;
  return j;
}

}  // namespace

DaggerReport TrainDagger(const eqa::Dataset& data, nn::MultitaskCnn cnn, const DaggerConfig& cfg_in,
                         const std::string& init, const std::string& out, bool resume,
                         bool progress, const std::string& cnn_path) {
  DaggerConfig cfg = cfg_in;
  cfg.bc.policy = SizedForData(cfg.bc.policy, data, cnn);
  torch::set_num_threads(cfg.bc.threads);
  torch::manual_seed(cfg.bc.seed);
  const auto t_start = Clock::now();
  agent::PolicyBundle bundle;
  agent::LoadPolicy(init, agent::PolicyKind::kSubPolicies, &bundle);
  nn::SubPolicies module = bundle.subpolicies;
  // The retraining's sizes are the init's: they must agree with the data.
  if (module->config().image_dim != cnn->feature_dim())
    ThrowInputError(init, "image_dim", "the sub-policies read " +
                    std::to_string(module->config().image_dim) + " features, the CNN gives " +
                    std::to_string(cnn->feature_dim()));
  cfg.bc.policy = module->config();
  std::unique_ptr<torch::optim::Optimizer> opt;
  if (cfg.bc.optimizer == "adamax")
    opt = std::make_unique<nn::Adamax>(module->parameters(), nn::AdamaxOptions(cfg.bc.lr));
  else
    opt = std::make_unique<torch::optim::Adam>(module->parameters(), torch::optim::AdamOptions(cfg.bc.lr));

  const env::Worlds worlds(data.houses, data.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, cfg.bc.threads);
  PathFeatures agg = ComputePathFeatures(data, eqa::Split::kTrain, &fx, worlds);
  std::vector<agent::DecisionSequence> seqs = BcSequences(BcModel::kSubPolicies, agg, cfg.bc.policy);
  if (seqs.empty()) ThrowInputError("dataset", "train", "has no sub-policy steps to clone");
  task::TargetCache targets;
  // How often the relabelling expert (IdealAction) agrees with the
  // planner's own actions on the expert paths (round 0's agreement); with
  // relabel_expert_paths its labels replace the planner's.
  double ideal_agreement = 0;
  std::vector<std::vector<int64_t>> confusion(sim::kNumActions, std::vector<int64_t>(sim::kNumActions, 0));
  {
    const std::vector<agent::EpisodeSpec> steps =
        agent::SubgoalEpisodes(data, eqa::Split::kTrain, worlds, &targets, task::SpawnMode::kExpert);
    NMC_CHECK(steps.size() == seqs.size());
    int64_t same = 0, all = 0;
    for (size_t k = 0; k < steps.size(); ++k) {
      const agent::EpisodeSpec& sp = steps[k];
      agent::DecisionSequence& s = seqs[k];
      NMC_CHECK(agg.records[s.record] == sp.record &&
                s.poses.front() == sp.record->plan.steps[sp.plan_step].start);
      for (size_t i = 0; i < s.poses.size(); ++i) {
        const int ideal = TeacherAction(cfg, *sp.target, sp.record->path.poses[s.poses[i]]);
        same += ideal == s.targets[i];
        ++confusion[s.targets[i]][ideal];
        ++all;
        if (cfg.relabel_expert_paths) s.targets[i] = ideal;
      }
    }
    ideal_agreement = all ? static_cast<double>(same) / all : 0;
  }
  const std::vector<agent::EpisodeSpec> val_expert =
      agent::SubgoalEpisodes(data, eqa::Split::kVal, worlds, &targets, task::SpawnMode::kExpert);
  const std::vector<agent::EpisodeSpec> val_suitable = agent::SubgoalEpisodes(
      data, eqa::Split::kVal, worlds, &targets, task::SpawnMode::kSuitableRoom, expert::Task::kAnswer, 1);

  const std::string kind = agent::PolicyKindName(agent::PolicyKind::kSubPolicies);
  const std::string last = out + ".last";
  const Json inputs = RecordInputs(data.checksum, {{"cnn", cnn_path}, {"init", init}});
  const Json same = DaggerResumeKey(DaggerConfigToJson(cfg));
  DaggerReport rep;
  rep.config = DaggerConfigToJson(cfg);
  std::vector<LabelledPath> paths;  // every round's, in order
  std::vector<int64_t> round_end;   // paths.size() after each round
  Json rounds = Json::array();
  double best = -1;
  int iteration = 0, epoch = 0;
  agent::ExecutorConfig val_ec;  // greedy, as eval subpolicies
  val_ec.seed = cfg.bc.seed;
  auto loaded = [&] {
    agent::LoadedAgent a;
    a.name = "nmc";
    a.policies.subpolicies = module;
    return a;
  };
  auto features_of = [&](size_t begin, size_t end) {
    std::vector<agent::PoseQuery> q;
    for (size_t i = begin; i < end; ++i)
      for (const sim::Pose& p : paths[i].poses) q.push_back({&worlds.Of(data.questions[paths[i].question].question.house), p});
    fx.ClearCache();  // the same features on a resume (batches of their own)
    torch::NoGradGuard no_grad;
    return fx.Features(q);
  };
  auto save = [&](const std::string& path) {
    nn::Checkpoint c;
    c.kind = kind;
    c.config = {{"policy", nn::PolicyConfigToJson(cfg.bc.policy)}, {"vocab", data.vocab.ToJson()}};
    Json pj = Json::array();
    for (const LabelledPath& p : paths) pj.push_back(p.ToJson());
    c.state = {{"dagger_iteration", iteration}, {"epoch", epoch}, {"best_val", best},
               {"kept", rep.kept}, {"rounds", rounds}, {"round_end", round_end},
               {"paths", pj}, {"train_config", same}, {"inputs", inputs}};
    c.optimizer = nn::SerializeOptimizer(*opt);
    nn::SaveCheckpoint(path, *module, c);
  };

  if (resume && std::filesystem::exists(last)) {
    const nn::Checkpoint c = nn::LoadCheckpoint(last, kind, module.ptr().get());
    CheckSameRun(last, c.state, "train_config", same, {"iterations"}, inputs);
    nn::DeserializeOptimizer(c.optimizer, opt.get());
    const JsonReader st(c.state, last);
    iteration = st.Int32("dagger_iteration");
    epoch = st.Int32("epoch");
    best = st.Double("best_val");
    rep.kept = st.Int32("kept");
    rounds = c.state.at("rounds");
    round_end = c.state.at("round_end").get<std::vector<int64_t>>();
    if ((round_end.empty() ? 0 : round_end.back()) != static_cast<int64_t>(c.state.at("paths").size()))
      ThrowInputError(last, "state.round_end", "does not match the labelled paths");
    const Json& pj = c.state.at("paths");
    for (size_t i = 0; i < pj.size(); ++i)
      paths.push_back(LabelledPath::FromJson(JsonReader(pj[i], last + " paths[" + std::to_string(i) + "]")));
    size_t begin = 0;
    for (const int64_t e : round_end) {  // each round's features as that round computed them
      std::vector<LabelledPath> chunk(paths.begin() + begin, paths.begin() + e);
      AppendLabelledPaths(chunk, features_of(begin, e), data, &agg, &seqs);
      begin = e;
    }
    if (progress) std::fprintf(stderr, "resuming %s after round %d\n", last.c_str(), iteration);
  }
  if (rounds.empty()) {  // round 0: the BC policy itself
    DaggerRound r0;
    const auto t0 = Clock::now();
    torch::NoGradGuard no_grad;
    module->eval();
    fx.ClearCache();
    r0.val = ValidateSubpolicies(loaded(), val_expert, val_suitable, data, &fx, val_ec, &best);
    r0.aggregate = 0;
    for (const agent::DecisionSequence& s : seqs) r0.aggregate += static_cast<int64_t>(s.poses.size());
    r0.agreement = ideal_agreement;
    r0.val["teacher_vs_planner"] = confusion;  // [planner's action][teacher's]
    r0.seconds = Since(t0);
    rounds.push_back(r0.ToJson());
    save(out);
    save(last);
    if (progress) std::fprintf(stderr, "dagger round 0 (BC): val mean success %.1f%%\n", best);
  }
  rep.trained = iteration < cfg.iterations;
  while (iteration < cfg.iterations) {
    const auto t0 = Clock::now();
    DaggerRound r;
    r.iteration = iteration + 1;
    r.beta = DaggerBeta(cfg, r.iteration);
    // Rollouts of the current policy from every train sub-policy step.
    std::vector<agent::EpisodeSpec> specs =
        agent::SubgoalEpisodes(data, eqa::Split::kTrain, worlds, &targets, task::SpawnMode::kExpert);
    if (cfg.suitable_room_spawns) {
      const std::vector<agent::EpisodeSpec> more = agent::SubgoalEpisodes(
          data, eqa::Split::kTrain, worlds, &targets, task::SpawnMode::kSuitableRoom, expert::Task::kAnswer,
          DeriveSeed(cfg.bc.seed, 0xDA600u + static_cast<uint64_t>(r.iteration)));
      specs.insert(specs.end(), more.begin(), more.end());
    }
    if (cfg.episodes_per_round > 0 && static_cast<int>(specs.size()) > cfg.episodes_per_round) {
      Rng rng(DeriveSeed(cfg.bc.seed, 0xDA620u + static_cast<uint64_t>(r.iteration)));
      rng.Shuffle(&specs);
      specs.resize(cfg.episodes_per_round);
    }
    agent::ExecutorConfig ec;
    ec.sample = cfg.sample;
    ec.expert_mix = r.beta;
    ec.expert_mix_greedy = cfg.teacher != "lookahead";
    ec.seed = DeriveSeed(cfg.bc.seed, 0xDA610u + static_cast<uint64_t>(r.iteration));
    std::vector<task::Trace> traces;
    {
      torch::NoGradGuard no_grad;
      module->eval();
      fx.ClearCache();
      traces = agent::RunEpisodes(loaded(), specs, nullptr, &fx, ec, progress);
    }
    const size_t begin = paths.size();
    int64_t agree = 0, taken = 0;
    for (size_t i = 0; i < specs.size(); ++i) {
      const int q = static_cast<int>(specs[i].record - data.questions.data());
      LabelledPath p = LabelSubgoalTrace(cfg, *specs[i].target, traces[i], q);
      for (size_t k = 0; k < traces[i].actions.size(); ++k) agree += traces[i].actions[k] == p.labels[k];
      taken += static_cast<int64_t>(traces[i].actions.size());
      if (traces[i].stopped) {  // the stop was an action too
        agree += p.labels.back() == sim::kStop;
        ++taken;
      }
      r.env_steps += static_cast<int64_t>(traces[i].actions.size()) + (traces[i].stopped ? 1 : 0);
      r.decisions += static_cast<int64_t>(p.poses.size());
      paths.push_back(std::move(p));
    }
    r.episodes = static_cast<int>(specs.size());
    r.agreement = taken ? static_cast<double>(agree) / taken : 0;
    {
      std::vector<LabelledPath> chunk(paths.begin() + begin, paths.end());
      AppendLabelledPaths(chunk, features_of(begin, paths.size()), data, &agg, &seqs);
    }
    round_end.push_back(static_cast<int64_t>(paths.size()));
    for (const agent::DecisionSequence& s : seqs) r.aggregate += static_cast<int64_t>(s.poses.size());
    // Retrain on the aggregate, from the current weights.
    for (int e = 0; e < cfg.epochs_per_iteration; ++e)
      r.train = BcEpoch(BcModel::kSubPolicies, *module, opt.get(), agg, seqs, cfg.bc,
                        0x10000 + epoch++);
    double score = 0;
    {
      torch::NoGradGuard no_grad;
      module->eval();
      fx.ClearCache();
      r.val = ValidateSubpolicies(loaded(), val_expert, val_suitable, data, &fx, val_ec, &score);
    }
    r.seconds = Since(t0);
    rounds.push_back(r.ToJson());
    iteration = r.iteration;
    if (score >= best) {  // ties: the later round, trained on more
      best = score;
      rep.kept = iteration;
      save(out);
    }
    save(last);
    if (progress)
      std::fprintf(stderr,
                   "dagger round %d: beta %.3f, %d episodes, %lld env steps, agreement %.3f, "
                   "aggregate %lld decisions, train loss %.3f, val mean success %.1f%% (%.0f s)\n",
                   r.iteration, r.beta, r.episodes, static_cast<long long>(r.env_steps), r.agreement,
                   static_cast<long long>(r.aggregate), r.train.loss, score, r.seconds);
  }
  // The report from the rounds' records (a resumed run's earlier rounds too).
  rep.rounds.clear();
  for (const Json& j : rounds) {
    const DaggerRound d = DaggerRound::FromJson(JsonReader(j, last + " rounds"));
    rep.env_steps += d.env_steps;
    rep.rounds.push_back(d);
  }
  rep.seconds = Since(t_start);
  return rep;
}

}  // namespace nmc::train
