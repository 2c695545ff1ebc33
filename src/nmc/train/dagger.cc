#include "nmc/train/dagger.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "nmc/agent/executor.h"
#include "nmc/agent/models.h"
#include "nmc/core/check.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/core/thread_pool.h"
#include "nmc/task/metrics.h"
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
          .String("teacher", &C::teacher, {"greedy", "lookahead", "planner"},
                  "the sub-policies' relabelling expert: greedy (task::IdealAction), lookahead "
                  "(task::LookaheadAction) or planner (A* into the success region; the master "
                  "and PACMAN always use the planner)")
          .Bool("answer_after_find_object", &C::answer_after_find_object,
                "the master's label after a find-object call for the question's object that "
                "stopped in the target's room: answer, whatever its success (else the planner's)");
  return t;
}
Json DaggerConfigToJson(const DaggerConfig& c) { return DaggerConfigFields().ToJson(c); }
DaggerConfig DaggerConfigFromJson(const JsonReader& r) { return DaggerConfigFields().FromJson(r); }

Json DaggerResumeKey(Json config, BcModel model) {
  for (const char* k : {"threads", "checkpoint_every", "epochs", "policy"}) config["bc"].erase(k);
  config["model"] = agent::PolicyKindName(model);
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
  Json j = {{"question", question}, {"task", expert::TaskName(task)}, {"argument", argument},
            {"xz", xz}, {"heading", h}, {"prev", prev}, {"labels", labels}};
  if (spawn_index) j["spawn_index"] = spawn_index;
  if (!at.empty()) j["at"] = at;
  if (!ctrl_at.empty())
    j["controller"] = {{"at", ctrl_at}, {"action", ctrl_action}, {"parent", ctrl_parent},
                       {"labels", ctrl_labels}};
  return j;
}

LabelledPath LabelledPath::FromJson(const JsonReader& r) {
  LabelledPath p;
  p.question = r.Int32("question");
  const auto t = expert::TaskNames().Find(r.String("task"));
  if (!t) r.Field("task").Fail("not a task");
  p.task = *t;
  p.argument = r.Int32("argument");
  const Json& j = r.json();
  const std::vector<double> xz = j.at("xz").get<std::vector<double>>();
  const std::vector<int> h = j.at("heading").get<std::vector<int>>();
  p.prev = j.at("prev").get<std::vector<int>>();
  p.labels = j.at("labels").get<std::vector<int>>();
  if (j.contains("spawn_index")) p.spawn_index = r.Int32("spawn_index");
  if (j.contains("at")) p.at = j.at("at").get<std::vector<int>>();
  if (j.contains("controller")) {
    const Json& c = j.at("controller");
    p.ctrl_at = c.at("at").get<std::vector<int>>();
    p.ctrl_action = c.at("action").get<std::vector<int>>();
    p.ctrl_parent = c.at("parent").get<std::vector<int>>();
    p.ctrl_labels = c.at("labels").get<std::vector<int>>();
  }
  if (xz.size() != 2 * h.size() || h.empty() || p.prev.size() != p.labels.size())
    r.Fail("xz, heading, prev and labels must describe the same non-empty path");
  if (p.at.empty() ? p.labels.size() != h.size() : p.at.size() != p.labels.size())
    r.Fail("a decision at every pose, or one pose index in `at` per decision");
  const size_t nc = p.ctrl_at.size();
  if (p.ctrl_action.size() != nc || p.ctrl_parent.size() != nc || p.ctrl_labels.size() != nc)
    r.Field("controller").Fail("at, action, parent and labels must have one entry per decision");
  for (const std::vector<int>* v : {&p.at, &p.ctrl_at})
    for (int i : *v)
      if (i < 0 || i >= static_cast<int>(h.size())) r.Fail("a decision at a pose the path lacks");
  for (size_t i = 0; i < h.size(); ++i) p.poses.push_back({xz[2 * i], xz[2 * i + 1], h[i]});
  return p;
}

namespace {

// The sub-policy teacher (DaggerConfig::teacher) along one episode's
// poses: the planner follows its plan while the agent does
// (task::PlanFollower), and falls back to greedy where it finds no path.
class SubgoalTeacher {
 public:
  SubgoalTeacher(const DaggerConfig& c, const task::SubgoalTarget& target,
                 const expert::PlannerConfig& planner)
      : c_(c), target_(target), follower_([&target, planner](const sim::Pose& p, expert::ExpertPath* path) {
          return task::PlanToSubgoal(target, planner, p, path);
        }) {}
  int Action(const sim::Pose& pose) {
    if (c_.teacher == "lookahead") return task::LookaheadAction(target_, pose);
    if (c_.teacher == "greedy") return task::IdealAction(target_, pose);
    const int a = follower_.Action(pose);
    return a >= 0 ? a : task::IdealAction(target_, pose);
  }

 private:
  const DaggerConfig& c_;
  const task::SubgoalTarget& target_;
  task::PlanFollower follower_;
};

// The planner teacher of an EQA episode (master, PACMAN) along its poses.
task::PlanFollower QuestionFollower(const task::QuestionGoal& goal, const expert::PlannerConfig& planner) {
  return task::PlanFollower([&goal, planner](const sim::Pose& p, expert::ExpertPath* path) {
    return goal.Plan(p, planner, path);
  });
}

}  // namespace

LabelledPath LabelSubgoalTrace(const DaggerConfig& c, const task::SubgoalTarget& target,
                               const task::Trace& tr, int question,
                               const expert::PlannerConfig& planner) {
  NMC_CHECK_MSG(tr.subgoal >= 0, "not a sub-policy episode's trace");
  NMC_CHECK(tr.poses.size() == tr.actions.size() + 1);
  LabelledPath p;
  p.question = question;
  const agent::SubgoalRun run = agent::SubPolicyOf(tr.subgoal);
  p.task = run.task;
  p.argument = run.argument;
  p.poses = tr.poses;
  SubgoalTeacher teacher(c, target, planner);
  for (size_t i = 0; i < tr.poses.size(); ++i) {
    p.prev.push_back(i == 0 ? nn::kStartAction : tr.actions[i - 1]);
    p.labels.push_back(teacher.Action(tr.poses[i]));
  }
  return p;
}

DaggerContext ContextOf(BcModel model, const eqa::QuestionRecord& r, int s, int max_repeats) {
  DaggerContext c;
  if (s <= 0) return c;
  if (model == BcModel::kMaster) {
    const std::vector<expert::PlanStep>& steps = r.plan.steps;
    int j = static_cast<int>(steps.size()) - 1;  // the step the spawn lies in (as the warm start)
    for (int k = 0; k < static_cast<int>(steps.size()); ++k)
      if (steps[k].start <= s && s < steps[k].end) {
        j = k;
        break;
      }
    for (int k = 0; k < j; ++k) {
      c.path_poses.push_back(steps[k].start);
      c.prev.push_back(k == 0 ? nn::kStartSubgoal : steps[k - 1].subgoal);
      c.targets.push_back(steps[k].subgoal);
    }
  } else if (model == BcModel::kPacman) {
    const agent::PacmanDecisions d = agent::SplitPacman(r.path.actions, max_repeats);
    for (size_t k = 0; k < d.plan_pose.size() && d.plan_pose[k] < s; ++k) {
      c.path_poses.push_back(d.plan_pose[k]);
      c.prev.push_back(k == 0 ? nn::kStartAction : d.plan_action[k - 1]);
      c.targets.push_back(d.plan_action[k]);
    }
  }
  return c;
}

bool LabelEqaEpisode(BcModel model, const task::QuestionGoal& goal, const task::Trace& tr,
                     const std::vector<TakenDecision>& decisions, int question, int spawn_index,
                     int max_repeats, const expert::PlannerConfig& planner, LabelledPath* out,
                     bool answer_after_find_object) {
  NMC_CHECK(model != BcModel::kSubPolicies);
  const sim::House& house = goal.nav().house();
  const eqa::Question& question_rec = goal.record().question;
  const int find_target = expert::FindObjectId(house.objects.at(question_rec.target_object).type);
  LabelledPath p;
  p.question = question;
  p.task = expert::Task::kAnswer;
  p.spawn_index = spawn_index;
  const int context = static_cast<int>(
      ContextOf(model, goal.record(), spawn_index, max_repeats).targets.size());
  task::PlanFollower follower = QuestionFollower(goal, planner);
  int planner_decisions = context;
  int last_at = -1;  // the trace pose of p.poses.back()
  for (const TakenDecision& d : decisions) {
    NMC_CHECK(d.at >= last_at && d.at < static_cast<int>(tr.poses.size()));
    const sim::Pose& pose = tr.poses[d.at];
    if (d.at != last_at) {  // decisions at one trace pose share its row
      p.poses.push_back(pose);
      last_at = d.at;
    }
    const int row = static_cast<int>(p.poses.size()) - 1;
    using M = agent::DecisionBatch::Model;
    if (d.model == M::kMaster) {
      const bool answer = answer_after_find_object && d.prev == find_target &&
                          house.RoomAt(pose.x, pose.z) == question_rec.target_room;
      const int label = answer ? expert::kAnswerId : task::MasterExpertSubgoal(goal, planner, pose);
      if (label < 0) return false;
      p.at.push_back(row);
      p.prev.push_back(d.prev);
      p.labels.push_back(label);
    } else if (d.model == M::kPlanner) {
      const int label = follower.Action(pose);
      if (label < 0) return false;
      p.at.push_back(row);
      p.prev.push_back(d.prev);
      p.labels.push_back(label);
      ++planner_decisions;
    } else if (d.model == M::kController) {
      const int a = follower.Action(pose);
      if (a < 0) return false;
      NMC_CHECK_MSG(planner_decisions > 0, "a controller decision before any planner decision");
      p.ctrl_at.push_back(row);
      p.ctrl_action.push_back(d.prev);
      p.ctrl_parent.push_back(planner_decisions - 1);
      p.ctrl_labels.push_back(a == d.prev ? nn::kControllerContinue : nn::kControllerStop);
    }
  }
  if (p.poses.empty()) return false;
  *out = std::move(p);
  return true;
}

std::vector<sim::Pose> FeaturePoses(BcModel model, const eqa::Dataset& data, const LabelledPath& p,
                                    int max_repeats) {
  std::vector<sim::Pose> out;
  if (model != BcModel::kSubPolicies) {
    const eqa::QuestionRecord& r = data.questions.at(p.question);
    for (int i : ContextOf(model, r, p.spawn_index, max_repeats).path_poses) out.push_back(r.path.poses[i]);
  }
  out.insert(out.end(), p.poses.begin(), p.poses.end());
  return out;
}

void AppendLabelledPaths(const std::vector<LabelledPath>& paths, const torch::Tensor& features,
                         const eqa::Dataset& data, PathFeatures* pf,
                         std::vector<agent::DecisionSequence>* seqs, BcModel model, int max_repeats) {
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
    const DaggerContext c = model == BcModel::kSubPolicies ? DaggerContext()
                                                           : ContextOf(model, *rec, p.spawn_index, max_repeats);
    const int n_context = static_cast<int>(c.path_poses.size());
    for (int i = 0; i < n_context; ++i) {  // replayed, not trained on
      s.poses.push_back(i);
      s.prev.push_back(c.prev[i]);
      s.targets.push_back(c.targets[i]);
    }
    s.first_trained = n_context;
    for (size_t i = 0; i < p.labels.size(); ++i) {
      s.poses.push_back(n_context + (p.at.empty() ? static_cast<int>(i) : p.at[i]));
      s.prev.push_back(p.prev[i]);
      s.targets.push_back(p.labels[i]);
    }
    for (size_t j = 0; j < p.ctrl_at.size(); ++j) {
      s.pacman.ctrl_pose.push_back(n_context + p.ctrl_at[j]);
      s.pacman.ctrl_action.push_back(p.ctrl_action[j]);
      s.pacman.ctrl_parent.push_back(p.ctrl_parent[j]);
      s.pacman.ctrl_target.push_back(p.ctrl_labels[j]);
    }
    seqs->push_back(std::move(s));
    pf->records.push_back(rec);
    pf->offset.push_back(row);
    token_rows.push_back(it->second);
    row += n_context + static_cast<int64_t>(p.poses.size());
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


// Decisions the aggregate trains on (a master or PACMAN path's replayed
// context excluded; PACMAN's controller decisions included).
int64_t TrainedDecisions(const std::vector<agent::DecisionSequence>& seqs) {
  int64_t n = 0;
  for (const agent::DecisionSequence& s : seqs)
    n += static_cast<int64_t>(s.poses.size() - s.first_trained + s.pacman.ctrl_pose.size());
  return n;
}

// Table 1's navigation on val EQA episodes (greedy, from every T-k spawn):
// per T-k the mean dT, %r_T and %stop; the score is the mean %r_T.
Json ValidateEqa(const agent::LoadedAgent& a, const std::vector<agent::EpisodeSpec>& specs,
                 const eqa::Dataset& data, agent::FeatureExtractor* fx,
                 const agent::ExecutorConfig& ec, double* score) {
  const std::vector<task::Trace> traces = agent::RunEpisodes(a, specs, nullptr, fx, ec);
  Json j;
  double sum = 0;
  int n = 0;
  for (const auto& [k, col] : agent::ScoreEqaEpisodes(data, specs, traces)) {
    const task::MetricMeans m = task::Average(col.metrics);
    j["T-" + std::to_string(k)] = {{"dT", m.dT}, {"r_T_pct", m.r_T}, {"stop_pct", m.stop},
                                   {"episodes", m.count}};
    sum += m.r_T;
    ++n;
  }
  *score = n ? sum / n : 0;
  j["mean_r_T_pct"] = *score;
  return j;
}

// How often the teacher agrees with the expert paths' own labels (round
// 0's agreement), on at most `max_records` train records spread evenly.
double PathAgreement(BcModel model, const DaggerConfig& cfg, const PathFeatures& agg,
                     const std::vector<agent::DecisionSequence>& seqs, const eqa::Dataset& data,
                     const env::Worlds& worlds, const std::vector<agent::EpisodeSpec>& sub_steps,
                     std::vector<std::vector<int64_t>>* confusion) {
  const expert::PlannerConfig& planner = data.config.planner;
  int64_t same = 0, all = 0;
  if (model == BcModel::kSubPolicies) {
    NMC_CHECK(sub_steps.size() == seqs.size());
    for (size_t k = 0; k < sub_steps.size(); ++k) {
      const agent::EpisodeSpec& sp = sub_steps[k];
      const agent::DecisionSequence& s = seqs[k];
      NMC_CHECK(agg.records[s.record] == sp.record &&
                s.poses.front() == sp.record->plan.steps[sp.plan_step].start);
      SubgoalTeacher teacher(cfg, *sp.target, planner);
      for (size_t i = 0; i < s.poses.size(); ++i) {
        const int t = teacher.Action(sp.record->path.poses[s.poses[i]]);
        same += t == s.targets[i];
        ++(*confusion)[s.targets[i]][t];
        ++all;
      }
    }
    return all ? static_cast<double>(same) / all : 0;
  }
  constexpr int kMaxRecords = 200;  // a planner search per state: a sample
  const int n = static_cast<int>(agg.records.size());
  const int step = std::max(1, n / kMaxRecords);
  for (int i = 0; i < n; i += step) {
    const eqa::QuestionRecord& r = *agg.records[i];
    const task::QuestionGoal goal(worlds.Of(r.question.house).nav(), r, model == BcModel::kPacman);
    if (model == BcModel::kMaster) {
      for (const expert::PlanStep& st : r.plan.steps) {
        same += task::MasterExpertSubgoal(goal, planner, r.path.poses[st.start]) == st.subgoal;
        ++all;
      }
    } else {
      task::PlanFollower f = QuestionFollower(goal, planner);
      for (size_t k = 0; k < r.path.poses.size(); ++k) {
        same += f.Action(r.path.poses[k]) == r.path.actions[k];
        ++all;
      }
    }
  }
  return all ? static_cast<double>(same) / all : 0;
}

}  // namespace

DaggerReport TrainDagger(const eqa::Dataset& data, nn::MultitaskCnn cnn, const DaggerConfig& cfg_in,
                         const std::string& init, const std::string& out, bool resume,
                         bool progress, const std::string& cnn_path, BcModel model,
                         const std::string& subpolicies) {
  using M = agent::DecisionBatch::Model;
  const bool sub = model == BcModel::kSubPolicies;
  DaggerConfig cfg = cfg_in;
  cfg.bc.policy = SizedForData(cfg.bc.policy, data, cnn);
  torch::set_num_threads(cfg.bc.threads);
  torch::manual_seed(cfg.bc.seed);
  const auto t_start = Clock::now();
  agent::PolicyBundle bundle;
  torch::nn::Module& module = *agent::LoadPolicy(init, model, &bundle);
  const nn::PolicyConfig init_policy = sub ? bundle.subpolicies->config()
                                     : model == BcModel::kMaster ? bundle.master->config()
                                                                 : bundle.pacman->config();
  // The retraining encodes questions with the dataset's token ids, so a
  // question reader must have been trained on the same vocabulary.
  if (!sub && bundle.vocab.ToJson() != data.vocab.ToJson())
    ThrowInputError(init, "vocab",
                    "reads a question vocabulary of " + std::to_string(bundle.vocab.size()) +
                        " tokens that differs from the dataset's (--data, " +
                        std::to_string(data.vocab.size()) +
                        " tokens): DAgger retrains it on the dataset's token ids, so it needs "
                        "the dataset it was trained on");
  // The retraining's sizes are the init's: they must agree with the data.
  if (init_policy.image_dim != cnn->feature_dim())
    ThrowInputError(init, "image_dim", "the policy reads " + std::to_string(init_policy.image_dim) +
                    " features, the CNN gives " + std::to_string(cnn->feature_dim()));
  cfg.bc.policy = init_policy;
  const int max_repeats = cfg.bc.policy.pacman_max_repeats;
  agent::PolicyBundle under;  // the master's sub-policies
  if (model == BcModel::kMaster) {
    if (subpolicies.empty())
      ThrowInputError("--subpolicies", "(empty)", "the master's DAgger runs on sub-policies: name them");
    agent::LoadPolicy(subpolicies, BcModel::kSubPolicies, &under);
  }
  std::unique_ptr<torch::optim::Optimizer> opt;
  if (cfg.bc.optimizer == "adamax")
    opt = std::make_unique<nn::Adamax>(module.parameters(), nn::AdamaxOptions(cfg.bc.lr));
  else
    opt = std::make_unique<torch::optim::Adam>(module.parameters(), torch::optim::AdamOptions(cfg.bc.lr));

  const env::Worlds worlds(data.houses, data.config.agent, cnn->config().image_size);
  const expert::PlannerConfig& planner = data.config.planner;
  agent::FeatureExtractor fx(cnn, cfg.bc.threads);
  PathFeatures agg = ComputePathFeatures(data, eqa::Split::kTrain, &fx, worlds);
  std::vector<agent::DecisionSequence> seqs =
      BcSequences(model, agg, cfg.bc.policy, model == BcModel::kMaster ? cfg.bc.master_mid_step_points : 0,
                  cfg.bc.seed, cfg.bc.master_mid_step_branch);
  if (seqs.empty()) ThrowInputError("dataset", "train", "has no expert decisions to clone");
  task::TargetCache targets;
  // How often the relabelling expert agrees with the planner's own labels
  // on the expert paths (round 0's agreement); with relabel_expert_paths
  // (sub-policies) its labels replace the planner's.
  std::vector<std::vector<int64_t>> confusion(sim::kNumActions, std::vector<int64_t>(sim::kNumActions, 0));
  double ideal_agreement = 0;
  {
    std::vector<agent::EpisodeSpec> steps;
    if (sub) steps = agent::SubgoalEpisodes(data, eqa::Split::kTrain, worlds, &targets, task::SpawnMode::kExpert);
    ideal_agreement = PathAgreement(model, cfg, agg, seqs, data, worlds, steps, &confusion);
    if (sub && cfg.relabel_expert_paths)
      for (size_t k = 0; k < steps.size(); ++k) {
        SubgoalTeacher teacher(cfg, *steps[k].target, planner);
        agent::DecisionSequence& s = seqs[k];
        for (size_t i = 0; i < s.poses.size(); ++i)
          s.targets[i] = teacher.Action(steps[k].record->path.poses[s.poses[i]]);
      }
  }
  std::vector<agent::EpisodeSpec> val_expert, val_suitable, val_eqa;
  if (sub) {
    val_expert = agent::SubgoalEpisodes(data, eqa::Split::kVal, worlds, &targets, task::SpawnMode::kExpert);
    val_suitable = agent::SubgoalEpisodes(data, eqa::Split::kVal, worlds, &targets,
                                          task::SpawnMode::kSuitableRoom, expert::Task::kAnswer, 1);
  } else {
    val_eqa = agent::EqaEpisodes(data, eqa::Split::kVal, worlds);
  }
  // The questions' goals for the planner teacher (master, PACMAN), built
  // on first use.
  std::map<const eqa::QuestionRecord*, std::unique_ptr<task::QuestionGoal>> goals;
  auto goal_of = [&](const eqa::QuestionRecord* r) -> const task::QuestionGoal& {
    auto& g = goals[r];
    if (!g)
      g = std::make_unique<task::QuestionGoal>(worlds.Of(r->question.house).nav(), *r,
                                               model == BcModel::kPacman);  // see QuestionGoal
    return *g;
  };

  const std::string kind = agent::PolicyKindName(model);
  const std::string last = out + ".last";
  std::vector<std::pair<std::string, std::string>> input_files = {{"cnn", cnn_path}, {"init", init}};
  if (model == BcModel::kMaster) input_files.push_back({"subpolicies", subpolicies});
  const Json inputs = RecordInputs(data.checksum, input_files);
  const Json same = DaggerResumeKey(DaggerConfigToJson(cfg), model);
  DaggerReport rep;
  rep.config = DaggerConfigToJson(cfg);
  rep.config["model"] = kind;
  std::vector<LabelledPath> paths;  // every round's, in order
  std::vector<int64_t> round_end;   // paths.size() after each round
  Json rounds = Json::array();
  double best = -1;
  int iteration = 0, epoch = 0;
  agent::ExecutorConfig val_ec;  // greedy, as eval subpolicies and eval eqa
  val_ec.seed = cfg.bc.seed;
  auto loaded = [&] {
    agent::LoadedAgent a;
    a.name = model == BcModel::kPacman ? "pacman" : "nmc";
    a.policies = bundle;
    if (model == BcModel::kMaster) a.policies.subpolicies = under.subpolicies;
    return a;
  };
  auto features_of = [&](size_t begin, size_t end) {
    std::vector<agent::PoseQuery> q;
    for (size_t i = begin; i < end; ++i) {
      const env::HouseWorld* w = &worlds.Of(data.questions[paths[i].question].question.house);
      for (const sim::Pose& p : FeaturePoses(model, data, paths[i], max_repeats)) q.push_back({w, p});
    }
    fx.ClearCache();  // the same features on a resume (batches of their own)
    torch::NoGradGuard no_grad;
    return fx.Features(q);
  };
  auto validate = [&](double* score) {
    torch::NoGradGuard no_grad;
    module.eval();
    fx.ClearCache();
    return sub ? ValidateSubpolicies(loaded(), val_expert, val_suitable, data, &fx, val_ec, score)
               : ValidateEqa(loaded(), val_eqa, data, &fx, val_ec, score);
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
    nn::SaveCheckpoint(path, module, c);
  };
  auto append = [&](size_t begin, size_t end) {
    std::vector<LabelledPath> chunk(paths.begin() + begin, paths.begin() + end);
    AppendLabelledPaths(chunk, features_of(begin, end), data, &agg, &seqs, model, max_repeats);
  };

  if (resume && std::filesystem::exists(last)) {
    const nn::Checkpoint c = nn::LoadCheckpoint(last, kind, &module);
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
      append(begin, e);
      begin = e;
    }
    if (progress) std::fprintf(stderr, "resuming %s after round %d\n", last.c_str(), iteration);
  }
  if (rounds.empty()) {  // round 0: the BC policy itself
    DaggerRound r0;
    const auto t0 = Clock::now();
    r0.val = validate(&best);
    r0.aggregate = TrainedDecisions(seqs);
    r0.agreement = ideal_agreement;
    if (sub) r0.val["teacher_vs_planner"] = confusion;  // [planner's action][teacher's]
    r0.seconds = Since(t0);
    rounds.push_back(r0.ToJson());
    save(out);
    save(last);
    if (progress) std::fprintf(stderr, "dagger round 0 (BC): val score %.1f%%\n", best);
  }
  rep.trained = iteration < cfg.iterations;
  while (iteration < cfg.iterations) {
    const auto t0 = Clock::now();
    DaggerRound r;
    r.iteration = iteration + 1;
    r.beta = DaggerBeta(cfg, r.iteration);
    // Rollouts of the current policy: sub-policies from every train
    // sub-policy step (and suitable rooms), the others from every train
    // question's T-k spawns.
    std::vector<agent::EpisodeSpec> specs;
    if (sub) {
      specs = agent::SubgoalEpisodes(data, eqa::Split::kTrain, worlds, &targets, task::SpawnMode::kExpert);
      if (cfg.suitable_room_spawns) {
        const std::vector<agent::EpisodeSpec> more = agent::SubgoalEpisodes(
            data, eqa::Split::kTrain, worlds, &targets, task::SpawnMode::kSuitableRoom, expert::Task::kAnswer,
            DeriveSeed(cfg.bc.seed, 0xDA600u + static_cast<uint64_t>(r.iteration)));
        specs.insert(specs.end(), more.begin(), more.end());
      }
    } else {
      specs = agent::EqaEpisodes(data, eqa::Split::kTrain, worlds);
    }
    if (cfg.episodes_per_round > 0 && static_cast<int>(specs.size()) > cfg.episodes_per_round) {
      Rng rng(DeriveSeed(cfg.bc.seed, 0xDA620u + static_cast<uint64_t>(r.iteration)));
      rng.Shuffle(&specs);
      specs.resize(cfg.episodes_per_round);
    }
    if (!sub)
      for (const agent::EpisodeSpec& sp : specs) goal_of(sp.record);
    // The expert's choices mixed into the rollouts: one teacher per
    // episode, so the planner's follow their plans.
    std::map<int, SubgoalTeacher> sub_teachers;
    std::map<int, task::PlanFollower> followers;
    agent::ExecutorConfig ec;
    ec.sample = cfg.sample;
    ec.expert_mix = r.beta;
    ec.seed = DeriveSeed(cfg.bc.seed, 0xDA610u + static_cast<uint64_t>(r.iteration));
    ec.expert = [&](const agent::ExpertQuery& q) -> int {
      if (q.model == M::kSubPolicy) {
        if (!q.spec->target) return -1;
        auto it = sub_teachers.find(q.episode);
        if (it == sub_teachers.end())
          it = sub_teachers.emplace(q.episode, SubgoalTeacher(cfg, *q.spec->target, planner)).first;
        return it->second.Action(q.pose);
      }
      const task::QuestionGoal& g = goal_of(q.spec->record);
      if (q.model == M::kMaster) return task::MasterExpertSubgoal(g, planner, q.pose);
      auto it = followers.find(q.episode);
      if (it == followers.end()) it = followers.emplace(q.episode, QuestionFollower(g, planner)).first;
      const int a = it->second.Action(q.pose);
      if (q.model == M::kPlanner || a < 0) return a;
      return a == q.repeated ? nn::kControllerContinue : nn::kControllerStop;
    };
    // The decisions of the trained model, per episode (master, PACMAN).
    std::vector<std::vector<TakenDecision>> taken(specs.size());
    agent::DecisionHook hook = nullptr;
    if (!sub)
      hook = [&](const agent::DecisionBatch& b) {
        const bool ours = model == BcModel::kMaster ? b.model == M::kMaster
                                                    : b.model == M::kPlanner || b.model == M::kController;
        if (!ours) return;
        const torch::Tensor prev = b.prev.contiguous();
        const int64_t* pv = prev.data_ptr<int64_t>();
        for (size_t k = 0; k < b.episodes.size(); ++k)
          if (b.choices[k] >= 0)
            taken[b.episodes[k]].push_back({b.model, b.action_index[k], static_cast<int>(pv[k]), b.choices[k]});
      };
    std::vector<task::Trace> traces;
    {
      torch::NoGradGuard no_grad;
      module.eval();
      fx.ClearCache();
      traces = agent::RunEpisodes(loaded(), specs, nullptr, &fx, ec, progress, hook);
    }
    sub_teachers.clear();
    followers.clear();
    // Relabel every episode (a planner search per state off the current
    // plan: spread over the threads; each episode has its own teacher).
    std::vector<LabelledPath> labelled(specs.size());
    std::vector<char> ok(specs.size(), 0);
    {
      ThreadPool pool(cfg.bc.threads);
      pool.ParallelFor(static_cast<int>(specs.size()), [&](int i, int) {
        const int q = static_cast<int>(specs[i].record - data.questions.data());
        if (sub) {
          labelled[i] = LabelSubgoalTrace(cfg, *specs[i].target, traces[i], q, planner);
          ok[i] = 1;
        } else {
          ok[i] = LabelEqaEpisode(model, *goals.at(specs[i].record), traces[i], taken[i], q,
                                  specs[i].spawn_index, max_repeats, planner, &labelled[i],
                                  cfg.answer_after_find_object);
        }
      });
    }
    const size_t begin = paths.size();
    int64_t agree = 0, choices = 0;
    for (size_t i = 0; i < specs.size(); ++i) {
      r.env_steps += static_cast<int64_t>(traces[i].actions.size()) + (traces[i].stopped ? 1 : 0);
      if (!ok[i]) continue;  // no planner path from one of its states (never seen on small)
      LabelledPath& p = labelled[i];
      if (sub) {
        for (size_t k = 0; k < traces[i].actions.size(); ++k) agree += traces[i].actions[k] == p.labels[k];
        choices += static_cast<int64_t>(traces[i].actions.size());
        if (traces[i].stopped) {  // the stop was an action too
          agree += p.labels.back() == sim::kStop;
          ++choices;
        }
      } else {
        size_t pl = 0, ct = 0;
        for (const TakenDecision& d : taken[i]) {
          const bool ctrl = d.model == M::kController;
          agree += d.choice == (ctrl ? p.ctrl_labels[ct++] : p.labels[pl++]);
          ++choices;
        }
      }
      r.decisions += p.decisions();
      paths.push_back(std::move(p));
    }
    r.episodes = static_cast<int>(specs.size());
    r.agreement = choices ? static_cast<double>(agree) / choices : 0;
    append(begin, paths.size());
    round_end.push_back(static_cast<int64_t>(paths.size()));
    r.aggregate = TrainedDecisions(seqs);
    // Retrain on the aggregate, from the current weights.
    for (int e = 0; e < cfg.epochs_per_iteration; ++e)
      r.train = BcEpoch(model, module, opt.get(), agg, seqs, cfg.bc, 0x10000 + epoch++);
    double score = 0;
    r.val = validate(&score);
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
                   "aggregate %lld decisions, train loss %.3f, val score %.1f%% (%.0f s)\n",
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
