#include "nmc/agent/executor.h"

#include <algorithm>
#include <map>

#include "nmc/agent/registry.h"
#include "nmc/core/check.h"
#include "nmc/core/progress.h"

namespace nmc::agent {

const EnumNames<WarmStart>& WarmStartNames() {
  static const EnumNames<WarmStart> names = {{WarmStart::kNone, "none"},
                                             {WarmStart::kSymmetric, "symmetric"},
                                             {WarmStart::kSubgoalHint, "subgoal-hint"},
                                             {WarmStart::kPreviousStep, "previous-step"}};
  return names;
}
const char* WarmStartName(WarmStart w) { return WarmStartNames().Name(w); }

const FieldTable<ExecutorConfig>& ExecutorConfigFields() {
  using C = ExecutorConfig;
  static const FieldTable<C> t =
      FieldTable<C>("ExecutorConfig", "executor setting")
          .Int("max_actions", &C::max_actions, 1, 100000, "actions per episode (EQA: 100)")
          .Int("subgoal_max_actions", &C::subgoal_max_actions, 1, 100000,
               "a sub-policy's actions before the master decides again")
          .Int("max_master_steps", &C::max_master_steps, 1, 100000, "master decisions per episode")
          .Enum("warm_start", &C::warm_start, WarmStartNames(),
                "how recurrent states are warmed along the expert path before the spawn "
                "(docs/evaluation.md)")
          .Bool("sample", &C::sample, "sample the top-level policy instead of argmax")
          .Bool("sample_subpolicies", &C::sample_subpolicies,
                "sample the sub-policies under NMC's master too")
          .Bool("ideal_subpolicies", &C::ideal_subpolicies,
                "NMC's master on ideal (expert) sub-policies: the paper's perfect sub-policies")
          .Int("batch", &C::batch, 1, 4096, "episodes stepped together")
          .Int("top_answers", &C::top_answers, 1, 100000,
               "answers (with probabilities) kept in a trace")
          .Section("rewards", &C::rewards, task::RewardConfigFields(),
                   "the task layer's rewards recorded in traces")
          .Seed("seed", &C::seed, "random agent and sampling");
  return t;
}
Json ExecutorConfigToJson(const ExecutorConfig& c) { return ExecutorConfigFields().ToJson(c); }
ExecutorConfig ExecutorConfigFromJson(const JsonReader& r) {
  return ExecutorConfigFields().FromJson(r);
}

torch::Tensor Longs(const std::vector<int64_t>& v) { return torch::tensor(v, torch::kLong); }

Rollout::Rollout(const std::vector<const EpisodeSpec*>& specs, int offset,
                 const std::string& agent, FeatureExtractor* features,
                 const ExecutorConfig& config, const DecisionHook& hook)
    : eps_(specs.size()), offset_(offset), fx_(features), cfg_(config), hook_(hook) {
  for (size_t i = 0; i < specs.size(); ++i) {
    Episode& e = eps_[i];
    const EpisodeSpec& s = *specs[i];
    e.spec = &s;
    e.rng = Rng(DeriveSeed(config.seed, static_cast<uint64_t>(offset + i)));
    e.cap = s.subgoal >= 0 ? config.subgoal_max_actions : config.max_actions;
    e.tr.agent = agent;
    e.tr.question_id = s.record->question.id;
    e.tr.house = s.record->question.house;
    e.tr.question = s.record->question.text;
    e.tr.truth = s.record->question.answer;
    e.tr.k = s.k;
    e.tr.spawn_index = s.spawn_index;
    e.tr.subgoal = s.subgoal;
    e.tr.poses.push_back(s.use_spawn_pose ? s.spawn_pose : s.record->path.poses[s.spawn_index]);
    if (s.subgoal >= 0) {
      NMC_CHECK_MSG(s.target, "a sub-policy episode needs its target");
      e.subgoal = s.subgoal;
      e.sub_task = task::SubgoalEpisode(s.target, config.rewards, config.subgoal_max_actions);
      e.sub_task.Reset(e.tr.poses.back());
    } else {
      NMC_CHECK_MSG(s.distance, "an EQA episode needs its target distance");
      e.eqa_task =
          task::EqaEpisode(s.world->nav(), s.distance, config.rewards, config.max_actions);
      e.eqa_task.Reset(e.tr.poses.back());
    }
  }
}

std::vector<std::string> Rollout::QuestionTexts() const {
  std::vector<std::string> out;
  for (const Episode& e : eps_) out.push_back(e.spec->record->question.text);
  return out;
}

std::vector<int> Rollout::Active(const std::function<bool(int)>& pred) const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i)
    if (!eps_[i].done && (!pred || pred(i))) out.push_back(i);
  return out;
}

bool Rollout::Act(int i, int a) {
  Episode& e = eps_[i];
  const bool sub = e.spec->subgoal >= 0;
  const task::TaskStep st = sub ? e.sub_task.Step(a) : e.eqa_task.Step(a);
  if (st.collided) e.tr.collisions.push_back(static_cast<int>(e.tr.actions.size()));
  e.tr.actions.push_back(a);
  e.tr.poses.push_back(sub ? e.sub_task.pose() : e.eqa_task.pose());
  e.tr.rewards.push_back(st.reward);
  return !st.done && static_cast<int>(e.tr.actions.size()) < e.cap;
}

void Rollout::Finish(int i, bool stopped) {
  Episode& e = eps_[i];
  if (e.done) return;
  if (e.subgoal >= 0 && e.spec->subgoal < 0) {
    e.tr.subgoals.push_back({e.subgoal, e.span_start, static_cast<int>(e.tr.actions.size())});
    e.subgoal = -1;
  }
  e.done = true;
  e.tr.stopped = stopped;
  if (e.spec->subgoal >= 0) {
    if (stopped && !e.sub_task.done()) e.tr.rewards.push_back(e.sub_task.Step(sim::kStop).reward);
    e.tr.success = e.sub_task.success();
  }
}

void Rollout::End(int i, bool stopped) {
  if (eps_[i].spec->subgoal >= 0 && eps_[i].subgoal >= 0) {
    CloseSubgoal(i, stopped);
    return;
  }
  Finish(i, stopped);
}

void Rollout::OpenSubgoal(int i, int subgoal) {
  Episode& e = eps_[i];
  e.subgoal = subgoal;
  e.span_start = static_cast<int>(e.tr.actions.size());
}

void Rollout::CloseSubgoal(int i, bool stopped) {
  Episode& e = eps_[i];
  e.tr.subgoals.push_back({e.subgoal, e.span_start, static_cast<int>(e.tr.actions.size())});
  e.subgoal = -1;
  if (e.spec->subgoal >= 0) Finish(i, stopped);
}

torch::Tensor Rollout::Features(const std::vector<int>& rows) {
  std::vector<PoseQuery> q;
  for (int i : rows) q.push_back({eps_[i].spec->world, pose(i)});
  return fx_->Features(q);
}

torch::Tensor Rollout::PathFeatures(int i, const std::vector<int>& pose_index) {
  std::vector<PoseQuery> q;
  for (int k : pose_index) q.push_back({eps_[i].spec->world, eps_[i].spec->record->path.poses[k]});
  return fx_->Features(q);
}

std::vector<int> Rollout::Choose(const std::vector<int>& rows, const torch::Tensor& logits,
                                 const std::function<bool(int)>& sample,
                                 const std::function<bool(int)>& skip) {
  const torch::Tensor lg = logits.contiguous();
  const int C = static_cast<int>(lg.size(1));
  const float* ld = lg.data_ptr<float>();
  torch::Tensor pr;
  const float* pd = nullptr;
  std::vector<int> out(rows.size(), -1);
  for (size_t k = 0; k < rows.size(); ++k) {
    if (skip && skip(static_cast<int>(k))) continue;
    const float* row = ld + k * C;
    if (!sample(static_cast<int>(k))) {
      out[k] = static_cast<int>(std::max_element(row, row + C) - row);
      continue;
    }
    if (!pd) {
      pr = torch::softmax(lg, 1).contiguous();
      pd = pr.data_ptr<float>();
    }
    out[k] = eps_[rows[k]].rng.Categorical(std::vector<double>(pd + k * C, pd + (k + 1) * C));
  }
  return out;
}

void Rollout::Emit(DecisionBatch::Model model, expert::Task task, const std::vector<int>& rows,
                   const torch::Tensor& features, const std::vector<int64_t>& prev,
                   const torch::Tensor& argument, const torch::Tensor& hidden_before,
                   const torch::Tensor& logits, const torch::Tensor& value,
                   const std::vector<int>& choices) {
  if (!hook_) return;
  DecisionBatch b;
  b.model = model;
  b.task = task;
  for (int i : rows) {
    b.episodes.push_back(offset_ + i);
    b.action_index.push_back(static_cast<int>(eps_[i].tr.actions.size()));
  }
  b.features = features;
  b.prev = Longs(prev);
  b.argument = argument;
  b.hidden = hidden_before;
  b.log_probs = torch::log_softmax(logits, 1);
  b.entropy = -(b.log_probs.exp() * b.log_probs).sum(1);
  b.value = value;
  b.choices = choices;
  hook_(b);
}

std::vector<task::Trace> Rollout::TakeTraces() {
  std::vector<task::Trace> out;
  for (Episode& e : eps_) out.push_back(std::move(e.tr));
  return out;
}

std::vector<task::Trace> RunEpisodes(const LoadedAgent& agent,
                                     const std::vector<EpisodeSpec>& specs, VqaBundle* vqa,
                                     FeatureExtractor* features, const ExecutorConfig& cfg,
                                     bool progress, const DecisionHook& hook) {
  torch::NoGradGuard no_grad;
  const AgentEntry& entry = FindAgent(agent.name, "agent");
  // EQA episodes without a target distance share one per question.
  std::map<const eqa::QuestionRecord*, std::shared_ptr<const task::TargetDistance>> dist;
  std::vector<EpisodeSpec> filled;
  std::vector<task::Trace> traces;
  ProgressBar bar("episodes " + agent.name, static_cast<int64_t>(specs.size()), progress);
  for (size_t c0 = 0; c0 < specs.size(); c0 += cfg.batch) {
    const size_t c1 = std::min(specs.size(), c0 + cfg.batch);
    std::vector<EpisodeSpec> chunk(specs.begin() + c0, specs.begin() + c1);
    std::vector<const EpisodeSpec*> ptrs;
    for (EpisodeSpec& s : chunk) {
      NMC_CHECK(s.record && s.world);
      NMC_CHECK(s.spawn_index >= 0 && s.spawn_index < s.record->path.size());
      NMC_CHECK_MSG(!(s.use_spawn_pose && !entry.free_spawns),
                    "agent '" << agent.name << "' follows the expert path; it has no path from "
                              << "a free spawn");
      if (s.subgoal < 0 && !s.distance) {
        auto& d = dist[s.record];
        if (!d) d = std::make_shared<const task::TargetDistance>(s.world->nav(), *s.record);
        s.distance = d;
      }
      ptrs.push_back(&s);
    }
    Rollout r(ptrs, static_cast<int>(c0), agent.name, features, cfg, hook);
    const std::unique_ptr<Agent> a = entry.make(agent, cfg);
    a->Init(r);
    for (std::vector<int> active = r.Active(); !active.empty(); active = r.Active())
      a->Tick(r, active);
    for (task::Trace& t : r.TakeTraces()) traces.push_back(std::move(t));
    bar.Add(static_cast<int64_t>(c1 - c0));
  }
  bar.Finish();
  if (vqa) AnswerEpisodes(specs, *vqa, features, cfg.top_answers, &traces);
  return traces;
}

void AnswerEpisodes(const std::vector<EpisodeSpec>& specs, VqaBundle& vqa,
                    FeatureExtractor* features, int top_answers,
                    std::vector<task::Trace>* traces) {
  NMC_CHECK(specs.size() == traces->size());
  torch::NoGradGuard no_grad;
  vqa.model->eval();
  const int frames = vqa.model->config().frames;
  const int n = static_cast<int>(specs.size());
  if (n == 0) return;
  std::vector<PoseQuery> queries;
  std::vector<std::string> texts;
  for (int i = 0; i < n; ++i) {
    task::Trace& t = (*traces)[i];
    const expert::ExpertPath& path = specs[i].record->path;
    // The expert path before the spawn, then the episode.
    std::vector<sim::Pose> seen(path.poses.begin(), path.poses.begin() + specs[i].spawn_index);
    seen.insert(seen.end(), t.poses.begin(), t.poses.end());
    t.answer_poses.clear();
    for (int k = 0; k < frames; ++k) {
      const int idx = std::max(0, static_cast<int>(seen.size()) - frames + k);
      t.answer_poses.push_back(seen[idx]);
      queries.push_back({specs[i].world, seen[idx]});
    }
    texts.push_back(t.question);
  }
  torch::Tensor tok, len;
  EncodeQuestions(vqa.vocab, texts, &tok, &len);
  const torch::Tensor feats = features->Features(queries).view({n, frames, -1});
  const torch::Tensor probs = torch::softmax(vqa.model->Forward(feats, tok, len).logits, 1);
  const int keep = std::min<int>(top_answers, vqa.answers.size());
  const auto top = probs.topk(keep, 1);
  const torch::Tensor top_p = std::get<0>(top), top_i = std::get<1>(top);
  for (int i = 0; i < n; ++i) {
    task::Trace& t = (*traces)[i];
    t.top_answers.clear();
    for (int k = 0; k < keep; ++k)
      t.top_answers.push_back({vqa.answers.Answer(static_cast<int>(top_i[i][k].item<int64_t>())),
                               top_p[i][k].item<double>()});
    t.answer = t.top_answers.front().first;
    const int truth = vqa.answers.Id(t.truth);
    t.truth_rank = truth < 0 ? 0 : 1 + (probs[i] > probs[i][truth]).sum().item<int64_t>();
  }
}

}  // namespace nmc::agent
