#include "nmc/train/dagger.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include "nmc/agent/executor.h"
#include "nmc/agent/models.h"
#include "nmc/core/check.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/core/thread_pool.h"
#include "nmc/task/metrics.h"
#include "nmc/nn/adamax.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/train/run_record.h"

namespace nmc::train {

namespace {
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

Json DaggerInputs(const std::string& dataset_checksum, const std::string& cnn_path,
                  const std::string& init, BcModel model, const std::string& subpolicies) {
  std::vector<std::pair<std::string, std::string>> files = {{"cnn", cnn_path}, {"init", init}};
  if (model == BcModel::kMaster) files.push_back({"subpolicies", subpolicies});
  return RecordInputs(dataset_checksum, files);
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
                               const expert::PlannerConfig& planner, const nn::PolicyConfig& policy) {
  NMC_CHECK_MSG(tr.subgoal >= 0, "not a sub-policy episode's trace");
  NMC_CHECK(tr.poses.size() == tr.actions.size() + 1);
  LabelledPath p;
  p.question = question;
  const agent::SubgoalRun run = agent::SubPolicyOf(tr.subgoal);
  p.task = run.task;
  p.argument = run.argument;
  p.poses = tr.poses;
  SubgoalTeacher teacher(c, target, planner);
  const std::set<int> blocked(tr.collisions.begin(), tr.collisions.end());
  for (size_t i = 0; i < tr.poses.size(); ++i) {
    p.prev.push_back(i == 0 ? nn::kStartAction
                            : nn::PrevActionToken(policy, tr.actions[i - 1], blocked.count(i - 1) > 0));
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
      // The action repeated (a blocked forward's token is the forward's).
      const int repeated = d.prev == nn::kBlockedForward ? sim::kForward : d.prev;
      p.ctrl_labels.push_back(a == repeated ? nn::kControllerContinue : nn::kControllerStop);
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

// One DAgger run: the policy, its aggregate of labelled paths and the
// rounds so far. TrainDagger drives it: resume, round 0, then each round's
// rollouts, relabelling, aggregation and retraining.
class DaggerRun {
 public:
  using M = agent::DecisionBatch::Model;

  DaggerRun(const eqa::Dataset& data, nn::MultitaskCnn cnn, const DaggerConfig& cfg_in,
            const std::string& init, const std::string& out, bool progress,
            const std::string& cnn_path, BcModel model, const std::string& subpolicies)
      : data_(data), model_(model), sub_(model == BcModel::kSubPolicies), cfg_(cfg_in),
        progress_(progress), out_(out), last_(out + ".last"), kind_(agent::PolicyKindName(model)),
        worlds_(data.houses, data.config.agent, cnn->config().image_size),
        planner_(data.config.planner), fx_(cnn, cfg_in.bc.threads) {
    cfg_.bc.policy = SizedForData(cfg_.bc.policy, data, cnn);
    torch::set_num_threads(cfg_.bc.threads);
    torch::manual_seed(cfg_.bc.seed);
    LoadModels(init, cnn, subpolicies);
    agg_ = ComputePathFeatures(data, eqa::Split::kTrain, &fx_, worlds_);
    seqs_ = BcSequences(model, agg_, cfg_.bc.policy,
                        model == BcModel::kMaster ? cfg_.bc.master_mid_step_points : 0, cfg_.bc.seed,
                        cfg_.bc.master_mid_step_branch);
    if (seqs_.empty()) ThrowInputError("dataset", "train", "has no expert decisions to clone");
    MeasureAgreement();
    if (sub_) {
      val_expert_ = agent::SubgoalEpisodes(data, eqa::Split::kVal, worlds_, &targets_, task::SpawnMode::kExpert);
      val_suitable_ = agent::SubgoalEpisodes(data, eqa::Split::kVal, worlds_, &targets_,
                                             task::SpawnMode::kSuitableRoom, expert::Task::kAnswer, 1);
    } else {
      val_eqa_ = agent::EqaEpisodes(data, eqa::Split::kVal, worlds_);
    }
    inputs_ = DaggerInputs(data.checksum, cnn_path, init, model, subpolicies);
    same_ = DaggerResumeKey(DaggerConfigToJson(cfg_), model);
    rep_.config = DaggerConfigToJson(cfg_);
    rep_.config["model"] = kind_;
    val_ec_.seed = cfg_.bc.seed;  // greedy, as eval subpolicies and eval eqa
  }

  const std::string& last() const { return last_; }
  bool started() const { return !rounds_.empty(); }

  // Goes on from the run's .last: weights, optimizer, rounds and every
  // round's labelled paths, whose features are computed as that round did.
  void Resume() {
    const nn::Checkpoint c = nn::LoadCheckpoint(last_, kind_, module_);
    CheckRunKind(last_, c.state, "dagger");
    CheckSameRun(last_, c.state, "train_config", same_, {"iterations"}, inputs_);
    nn::DeserializeOptimizer(c.optimizer, opt_.get());
    const JsonReader st(c.state, last_);
    iteration_ = st.Int32("dagger_iteration");
    epoch_ = st.Int32("epoch");
    best_ = st.Double("best_val");
    rep_.kept = st.Int32("kept");
    rounds_ = c.state.at("rounds");
    round_end_ = c.state.at("round_end").get<std::vector<int64_t>>();
    if ((round_end_.empty() ? 0 : round_end_.back()) != static_cast<int64_t>(c.state.at("paths").size()))
      ThrowInputError(last_, "state.round_end", "does not match the labelled paths");
    const Json& pj = c.state.at("paths");
    for (size_t i = 0; i < pj.size(); ++i)
      paths_.push_back(LabelledPath::FromJson(JsonReader(pj[i], last_ + " paths[" + std::to_string(i) + "]")));
    size_t begin = 0;
    for (const int64_t e : round_end_) {
      Append(begin, e);
      begin = e;
    }
    if (progress_) std::fprintf(stderr, "resuming %s after round %d\n", last_.c_str(), iteration_);
  }

  // Round 0: the BC policy itself, validated and saved.
  void RoundZero() {
    DaggerRound r0;
    const auto t0 = Clock::now();
    r0.val = Validate(&best_);
    r0.aggregate = TrainedDecisions(seqs_);
    r0.agreement = ideal_agreement_;
    if (sub_) r0.val["teacher_vs_planner"] = confusion_;  // [planner's action][teacher's]
    r0.seconds = SecondsSince(t0);
    rounds_.push_back(r0.ToJson());
    Save(out_);
    Save(last_);
    if (progress_) std::fprintf(stderr, "dagger round 0 (BC): val score %.1f%%\n", best_);
  }

  bool done() const { return iteration_ >= cfg_.iterations; }

  // One round: rollouts of the current policy with the expert mixed in,
  // every episode relabelled, the aggregate retrained, the best kept.
  void Round() {
    const auto t0 = Clock::now();
    DaggerRound r;
    r.iteration = iteration_ + 1;
    r.beta = DaggerBeta(cfg_, r.iteration);
    const std::vector<agent::EpisodeSpec> specs = RoundSpecs(r.iteration);
    std::vector<std::vector<TakenDecision>> taken(specs.size());
    const std::vector<task::Trace> traces = Rollouts(specs, r, &taken);
    std::vector<LabelledPath> labelled(specs.size());
    const std::vector<char> ok = Relabel(specs, traces, taken, &labelled);
    const size_t begin = paths_.size();
    int64_t agree = 0, choices = 0;
    for (size_t i = 0; i < specs.size(); ++i) {
      r.env_steps += static_cast<int64_t>(traces[i].actions.size()) + (traces[i].stopped ? 1 : 0);
      if (!ok[i]) continue;  // no planner path from one of its states (never seen on small)
      LabelledPath& p = labelled[i];
      CountAgreement(traces[i], taken[i], p, &agree, &choices);
      r.decisions += p.decisions();
      paths_.push_back(std::move(p));
    }
    r.episodes = static_cast<int>(specs.size());
    r.agreement = choices ? static_cast<double>(agree) / choices : 0;
    Append(begin, paths_.size());
    round_end_.push_back(static_cast<int64_t>(paths_.size()));
    r.aggregate = TrainedDecisions(seqs_);
    // Retrain on the aggregate, from the current weights.
    for (int e = 0; e < cfg_.epochs_per_iteration; ++e)
      r.train = BcEpoch(model_, *module_, opt_.get(), agg_, seqs_, cfg_.bc, 0x10000 + epoch_++);
    double score = 0;
    r.val = Validate(&score);
    r.seconds = SecondsSince(t0);
    rounds_.push_back(r.ToJson());
    iteration_ = r.iteration;
    if (score >= best_) {  // ties: the later round, trained on more
      best_ = score;
      rep_.kept = iteration_;
      Save(out_);
    }
    Save(last_);
    if (progress_)
      std::fprintf(stderr,
                   "dagger round %d: beta %.3f, %d episodes, %lld env steps, agreement %.3f, "
                   "aggregate %lld decisions, train loss %.3f, val score %.1f%% (%.0f s)\n",
                   r.iteration, r.beta, r.episodes, static_cast<long long>(r.env_steps), r.agreement,
                   static_cast<long long>(r.aggregate), r.train.loss, score, r.seconds);
  }

  // The report from the rounds' records (a resumed run's earlier rounds too).
  DaggerReport Report(bool trained, double seconds) {
    rep_.trained = trained;
    rep_.rounds.clear();
    for (const Json& j : rounds_) {
      const DaggerRound d = DaggerRound::FromJson(JsonReader(j, last_ + " rounds"));
      rep_.env_steps += d.env_steps;
      rep_.rounds.push_back(d);
    }
    rep_.seconds = seconds;
    return rep_;
  }

 private:
  // The policy to retrain (and the master's sub-policies), checked against
  // the dataset and the CNN, and its optimizer.
  void LoadModels(const std::string& init, const nn::MultitaskCnn& cnn, const std::string& subpolicies) {
    module_ = agent::LoadPolicy(init, model_, &bundle_);
    const nn::PolicyConfig init_policy = sub_                        ? bundle_.subpolicies->config()
                                         : model_ == BcModel::kMaster ? bundle_.master->config()
                                                                      : bundle_.pacman->config();
    // The retraining encodes questions with the dataset's token ids, so a
    // question reader must have been trained on the same vocabulary.
    if (!sub_ && bundle_.vocab.ToJson() != data_.vocab.ToJson())
      ThrowInputError(init, "vocab",
                      "reads a question vocabulary of " + std::to_string(bundle_.vocab.size()) +
                          " tokens that differs from the dataset's (--data, " +
                          std::to_string(data_.vocab.size()) +
                          " tokens): DAgger retrains it on the dataset's token ids, so it needs "
                          "the dataset it was trained on");
    // The retraining's sizes are the init's: they must agree with the data.
    if (init_policy.image_dim != cnn->feature_dim())
      ThrowInputError(init, "image_dim", "the policy reads " + std::to_string(init_policy.image_dim) +
                      " features, the CNN gives " + std::to_string(cnn->feature_dim()));
    cfg_.bc.policy = init_policy;
    max_repeats_ = cfg_.bc.policy.pacman_max_repeats;
    if (model_ == BcModel::kMaster) {
      if (subpolicies.empty())
        ThrowInputError("--subpolicies", "(empty)", "the master's DAgger runs on sub-policies: name them");
      agent::LoadPolicy(subpolicies, BcModel::kSubPolicies, &under_);
    }
    if (cfg_.bc.optimizer == "adamax")
      opt_ = std::make_unique<nn::Adamax>(module_->parameters(), nn::AdamaxOptions(cfg_.bc.lr));
    else
      opt_ = std::make_unique<torch::optim::Adam>(module_->parameters(), torch::optim::AdamOptions(cfg_.bc.lr));
  }

  // How often the relabelling expert agrees with the planner's own labels
  // on the expert paths (round 0's agreement); with relabel_expert_paths
  // (sub-policies) its labels replace the planner's.
  void MeasureAgreement() {
    confusion_.assign(sim::kNumActions, std::vector<int64_t>(sim::kNumActions, 0));
    std::vector<agent::EpisodeSpec> steps;
    if (sub_) steps = agent::SubgoalEpisodes(data_, eqa::Split::kTrain, worlds_, &targets_, task::SpawnMode::kExpert);
    ideal_agreement_ = PathAgreement(model_, cfg_, agg_, seqs_, data_, worlds_, steps, &confusion_);
    if (sub_ && cfg_.relabel_expert_paths)
      for (size_t k = 0; k < steps.size(); ++k) {
        SubgoalTeacher teacher(cfg_, *steps[k].target, planner_);
        agent::DecisionSequence& s = seqs_[k];
        for (size_t i = 0; i < s.poses.size(); ++i)
          s.targets[i] = teacher.Action(steps[k].record->path.poses[s.poses[i]]);
      }
  }

  // The question's goal for the planner teacher (master, PACMAN), built on
  // first use.
  const task::QuestionGoal& GoalOf(const eqa::QuestionRecord* r) {
    auto& g = goals_[r];
    if (!g)
      g = std::make_unique<task::QuestionGoal>(worlds_.Of(r->question.house).nav(), *r,
                                               model_ == BcModel::kPacman);  // see QuestionGoal
    return *g;
  }

  agent::LoadedAgent Loaded() const {
    agent::LoadedAgent a;
    a.name = model_ == BcModel::kPacman ? "pacman" : "nmc";
    a.policies = bundle_;
    if (model_ == BcModel::kMaster) a.policies.subpolicies = under_.subpolicies;
    return a;
  }

  // The features of paths_[begin, end) poses, as the aggregate keeps them.
  torch::Tensor FeaturesOf(size_t begin, size_t end) {
    std::vector<agent::PoseQuery> q;
    for (size_t i = begin; i < end; ++i) {
      const env::HouseWorld* w = &worlds_.Of(data_.questions[paths_[i].question].question.house);
      for (const sim::Pose& p : FeaturePoses(model_, data_, paths_[i], max_repeats_)) q.push_back({w, p});
    }
    fx_.ClearCache();  // the same features on a resume (batches of their own)
    torch::NoGradGuard no_grad;
    return fx_.Features(q);
  }

  void Append(size_t begin, size_t end) {
    std::vector<LabelledPath> chunk(paths_.begin() + begin, paths_.begin() + end);
    AppendLabelledPaths(chunk, FeaturesOf(begin, end), data_, &agg_, &seqs_, model_, max_repeats_);
  }

  Json Validate(double* score) {
    torch::NoGradGuard no_grad;
    module_->eval();
    fx_.ClearCache();
    return sub_ ? ValidateSubpolicies(Loaded(), val_expert_, val_suitable_, data_, &fx_, val_ec_, score)
                : ValidateEqa(Loaded(), val_eqa_, data_, &fx_, val_ec_, score);
  }

  void Save(const std::string& path) {
    nn::Checkpoint c;
    c.kind = kind_;
    c.config = {{"policy", nn::PolicyConfigToJson(cfg_.bc.policy)}, {"vocab", data_.vocab.ToJson()}};
    Json pj = Json::array();
    for (const LabelledPath& p : paths_) pj.push_back(p.ToJson());
    c.state = {{"dagger_iteration", iteration_}, {"epoch", epoch_}, {"best_val", best_},
               {"kept", rep_.kept}, {"rounds", rounds_}, {"round_end", round_end_},
               {"paths", pj}, {"train_config", same_}, {"inputs", inputs_}};
    c.optimizer = nn::SerializeOptimizer(*opt_);
    nn::SaveCheckpoint(path, *module_, c);
  }

  // A round's rollouts: sub-policies from every train sub-policy step (and
  // suitable rooms), the others from every train question's T-k spawns;
  // at most episodes_per_round of them, a seeded draw.
  std::vector<agent::EpisodeSpec> RoundSpecs(int round) {
    std::vector<agent::EpisodeSpec> specs;
    if (sub_) {
      specs = agent::SubgoalEpisodes(data_, eqa::Split::kTrain, worlds_, &targets_, task::SpawnMode::kExpert);
      if (cfg_.suitable_room_spawns) {
        const std::vector<agent::EpisodeSpec> more = agent::SubgoalEpisodes(
            data_, eqa::Split::kTrain, worlds_, &targets_, task::SpawnMode::kSuitableRoom, expert::Task::kAnswer,
            DeriveSeed(cfg_.bc.seed, 0xDA600u + static_cast<uint64_t>(round)));
        specs.insert(specs.end(), more.begin(), more.end());
      }
    } else {
      specs = agent::EqaEpisodes(data_, eqa::Split::kTrain, worlds_);
    }
    if (cfg_.episodes_per_round > 0 && static_cast<int>(specs.size()) > cfg_.episodes_per_round) {
      Rng rng(DeriveSeed(cfg_.bc.seed, 0xDA620u + static_cast<uint64_t>(round)));
      rng.Shuffle(&specs);
      specs.resize(cfg_.episodes_per_round);
    }
    if (!sub_)
      for (const agent::EpisodeSpec& sp : specs) GoalOf(sp.record);
    return specs;
  }

  // The round's rollouts with the expert's choices mixed in (one teacher
  // per episode, so the planner's follow their plans); `taken` gets the
  // trained model's decisions per episode (master, PACMAN).
  std::vector<task::Trace> Rollouts(const std::vector<agent::EpisodeSpec>& specs, const DaggerRound& r,
                                    std::vector<std::vector<TakenDecision>>* taken) {
    std::map<int, SubgoalTeacher> sub_teachers;
    std::map<int, task::PlanFollower> followers;
    agent::ExecutorConfig ec;
    ec.sample = cfg_.sample;
    ec.expert_mix = r.beta;
    ec.seed = DeriveSeed(cfg_.bc.seed, 0xDA610u + static_cast<uint64_t>(r.iteration));
    ec.expert = [&](const agent::ExpertQuery& q) -> int {
      if (q.model == M::kSubPolicy) {
        if (!q.spec->target) return -1;
        auto it = sub_teachers.find(q.episode);
        if (it == sub_teachers.end())
          it = sub_teachers.emplace(q.episode, SubgoalTeacher(cfg_, *q.spec->target, planner_)).first;
        return it->second.Action(q.pose);
      }
      const task::QuestionGoal& g = GoalOf(q.spec->record);
      if (q.model == M::kMaster) return task::MasterExpertSubgoal(g, planner_, q.pose);
      auto it = followers.find(q.episode);
      if (it == followers.end()) it = followers.emplace(q.episode, QuestionFollower(g, planner_)).first;
      const int a = it->second.Action(q.pose);
      if (q.model == M::kPlanner || a < 0) return a;
      return a == q.repeated ? nn::kControllerContinue : nn::kControllerStop;
    };
    agent::DecisionHook hook = nullptr;
    if (!sub_)
      hook = [&](const agent::DecisionBatch& b) {
        const bool ours = model_ == BcModel::kMaster ? b.model == M::kMaster
                                                     : b.model == M::kPlanner || b.model == M::kController;
        if (!ours) return;
        const torch::Tensor prev = b.prev.contiguous();
        const int64_t* pv = prev.data_ptr<int64_t>();
        for (size_t k = 0; k < b.episodes.size(); ++k)
          if (b.choices[k] >= 0)
            (*taken)[b.episodes[k]].push_back({b.model, b.action_index[k], static_cast<int>(pv[k]), b.choices[k]});
      };
    torch::NoGradGuard no_grad;
    module_->eval();
    fx_.ClearCache();
    return agent::RunEpisodes(Loaded(), specs, nullptr, &fx_, ec, progress_, hook);
  }

  // Every episode relabelled (a planner search per state off the current
  // plan: spread over the threads; each episode has its own teacher).
  // Returns which episodes could be.
  std::vector<char> Relabel(const std::vector<agent::EpisodeSpec>& specs, const std::vector<task::Trace>& traces,
                            const std::vector<std::vector<TakenDecision>>& taken,
                            std::vector<LabelledPath>* labelled) {
    std::vector<char> ok(specs.size(), 0);
    ThreadPool pool(cfg_.bc.threads);
    pool.ParallelFor(static_cast<int>(specs.size()), [&](int i, int) {
      const int q = static_cast<int>(specs[i].record - data_.questions.data());
      if (sub_) {
        (*labelled)[i] =
            LabelSubgoalTrace(cfg_, *specs[i].target, traces[i], q, planner_, bundle_.subpolicies->config());
        ok[i] = 1;
      } else {
        ok[i] = LabelEqaEpisode(model_, *goals_.at(specs[i].record), traces[i], taken[i], q,
                                specs[i].spawn_index, max_repeats_, planner_, &(*labelled)[i],
                                cfg_.answer_after_find_object);
      }
    });
    return ok;
  }

  // How many of an episode's choices the expert's labels agree with.
  void CountAgreement(const task::Trace& t, const std::vector<TakenDecision>& taken, const LabelledPath& p,
                      int64_t* agree, int64_t* choices) const {
    if (sub_) {
      for (size_t k = 0; k < t.actions.size(); ++k) *agree += t.actions[k] == p.labels[k];
      *choices += static_cast<int64_t>(t.actions.size());
      if (t.stopped) {  // the stop was an action too
        *agree += p.labels.back() == sim::kStop;
        ++*choices;
      }
      return;
    }
    size_t pl = 0, ct = 0;
    for (const TakenDecision& d : taken) {
      const bool ctrl = d.model == M::kController;
      *agree += d.choice == (ctrl ? p.ctrl_labels[ct++] : p.labels[pl++]);
      ++*choices;
    }
  }

  const eqa::Dataset& data_;
  const BcModel model_;
  const bool sub_;
  DaggerConfig cfg_;
  const bool progress_;
  const std::string out_, last_, kind_;
  const env::Worlds worlds_;
  const expert::PlannerConfig& planner_;
  agent::FeatureExtractor fx_;
  agent::PolicyBundle bundle_, under_;  // under_: the master's sub-policies
  torch::nn::Module* module_ = nullptr;
  std::unique_ptr<torch::optim::Optimizer> opt_;
  int max_repeats_ = 0;
  PathFeatures agg_;
  std::vector<agent::DecisionSequence> seqs_;
  task::TargetCache targets_;
  std::vector<std::vector<int64_t>> confusion_;
  double ideal_agreement_ = 0;
  std::vector<agent::EpisodeSpec> val_expert_, val_suitable_, val_eqa_;
  std::map<const eqa::QuestionRecord*, std::unique_ptr<task::QuestionGoal>> goals_;
  Json inputs_, same_;
  DaggerReport rep_;
  std::vector<LabelledPath> paths_;  // every round's, in order
  std::vector<int64_t> round_end_;   // paths_.size() after each round
  Json rounds_ = Json::array();
  double best_ = -1;
  int iteration_ = 0, epoch_ = 0;
  agent::ExecutorConfig val_ec_;
};

}  // namespace

DaggerReport TrainDagger(const eqa::Dataset& data, nn::MultitaskCnn cnn, const DaggerConfig& cfg_in,
                         const std::string& init, const std::string& out, bool resume,
                         bool progress, const std::string& cnn_path, BcModel model,
                         const std::string& subpolicies) {
  const auto t_start = Clock::now();
  DaggerRun run(data, cnn, cfg_in, init, out, progress, cnn_path, model, subpolicies);
  if (resume && std::filesystem::exists(run.last())) run.Resume();
  if (!run.started()) run.RoundZero();
  const bool trained = !run.done();
  while (!run.done()) run.Round();
  return run.Report(trained, SecondsSince(t_start));
}

}  // namespace nmc::train
