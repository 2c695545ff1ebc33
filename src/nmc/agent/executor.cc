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
          .Bool("expert_master", &C::expert_master,
                "NMC's master replaced by the expert master (DAgger's label: the lifted planner "
                "path from the agent's pose; uses the map: a ceiling)")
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
                 const ExecutorConfig& config, const DecisionHook& hook, int64_t seed_offset)
    : eps_(specs.size()), offset_(offset), fx_(features), cfg_(config), hook_(hook) {
  agent_ = agent;
  const int64_t first_seed = seed_offset >= 0 ? seed_offset : offset;
  for (size_t i = 0; i < specs.size(); ++i)
    Reset(static_cast<int>(i), specs[i], DeriveSeed(config.seed, static_cast<uint64_t>(first_seed) + i));
}

void Rollout::Reset(int i, const EpisodeSpec* spec, uint64_t seed) {
  Episode& e = eps_[i];
  e = Episode();
  const EpisodeSpec& s = *spec;
  e.spec = &s;
  e.rng = Rng(seed);
  e.cap = s.subgoal >= 0 ? cfg_.subgoal_max_actions : cfg_.max_actions;
  e.tr.agent = agent_;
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
    e.sub_task = task::SubgoalEpisode(s.target, cfg_.rewards, cfg_.subgoal_max_actions);
    e.sub_task.Reset(e.tr.poses.back());
  } else {
    NMC_CHECK_MSG(s.distance, "an EQA episode needs its target distance");
    e.eqa_task = task::EqaEpisode(s.world->nav(), s.distance, cfg_.rewards, cfg_.max_actions);
    e.eqa_task.Reset(e.tr.poses.back());
  }
}

Json Rollout::SaveEpisode(int i) const {
  const Episode& e = eps_[i];
  NMC_CHECK_MSG(!e.done, "episode " << i << " is done: only episodes in flight are saved");
  Json spans = Json::array();
  for (const task::SubgoalSpan& sp : e.tr.subgoals) spans.push_back({sp.subgoal, sp.start, sp.end});
  return {{"actions", e.tr.actions}, {"subgoals", spans}, {"rng", e.rng.State()},
          {"subgoal", e.subgoal}, {"span_start", e.span_start}};
}

void Rollout::LoadEpisode(int i, const EpisodeSpec* spec, const Json& saved) {
  const JsonReader r(saved, "persistent rollout episode " + std::to_string(i));
  Reset(i, spec, 0);  // the random stream is restored below
  Episode& e = eps_[i];
  for (int a : r.Field("actions").json().get<std::vector<int>>()) {
    NMC_CHECK_MSG(!(e.spec->subgoal >= 0 ? e.sub_task.done() : e.eqa_task.done()),
                  "a saved episode's actions go past its task's end");
    Act(i, a);
  }
  env_steps_ -= static_cast<int64_t>(e.tr.actions.size());  // replayed, not new
  for (const Json& sp : saved.at("subgoals"))
    e.tr.subgoals.push_back({sp.at(0).get<int>(), sp.at(1).get<int>(), sp.at(2).get<int>()});
  e.rng.SetState(saved.at("rng").get<std::vector<uint64_t>>());
  e.subgoal = r.Int32("subgoal");
  e.span_start = r.Int32("span_start");
}

std::vector<std::string> Rollout::QuestionTexts() const {
  std::vector<std::string> out;
  for (const Episode& e : eps_) out.push_back(e.spec->record->question.text);
  return out;
}

std::vector<int> Rollout::Active(const std::function<bool(int)>& pred) const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i)
    if (!eps_[i].done && !eps_[i].paused && (!pred || pred(i))) out.push_back(i);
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
  ++env_steps_;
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
  env_steps_ += stopped;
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

int Rollout::MixExpert(int i, DecisionBatch::Model model, int choice, int repeated) {
  if (choice < 0 || cfg_.expert_mix <= 0 || !cfg_.expert) return choice;
  if (!eps_[i].rng.Bernoulli(cfg_.expert_mix)) return choice;
  ExpertQuery q;
  q.model = model;
  q.spec = eps_[i].spec;
  q.episode = offset_ + i;
  q.pose = pose(i);
  q.repeated = repeated;
  const int e = cfg_.expert(q);
  return e < 0 ? choice : e;  // no expert choice from here: the policy's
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

task::Trace Rollout::TakeTrace(int i) {
  NMC_CHECK(eps_[i].done);
  return std::move(eps_[i].tr);
}

void Agent::Start(Rollout&, const std::vector<int>&) {
  internal::CheckFailed("Agent::Start", __FILE__, __LINE__, "this agent has no persistent rollouts");
}
Json Agent::SaveEpisode(const Rollout&, int) const {
  internal::CheckFailed("Agent::SaveEpisode", __FILE__, __LINE__, "this agent has no persistent rollouts");
}
void Agent::LoadEpisode(Rollout&, int, const Json&) {
  internal::CheckFailed("Agent::LoadEpisode", __FILE__, __LINE__, "this agent has no persistent rollouts");
}

namespace {

// Checks that `s` can run with the agent and gives an EQA spec its
// question's target distance (one per question in `dist`).
void CheckAndFill(EpisodeSpec* s, const AgentEntry& entry, const std::string& agent,
                  std::map<const eqa::QuestionRecord*, std::shared_ptr<const task::TargetDistance>>* dist) {
  NMC_CHECK(s->record && s->world);
  NMC_CHECK(s->spawn_index >= 0 && s->spawn_index < s->record->path.size());
  NMC_CHECK_MSG(!(s->use_spawn_pose && !entry.free_spawns),
                "agent '" << agent << "' follows the expert path; it has no path from a free spawn");
  if (s->subgoal < 0 && !s->distance) {
    auto& d = (*dist)[s->record];
    if (!d) d = std::make_shared<const task::TargetDistance>(s->world->nav(), *s->record);
    s->distance = d;
  }
}

}  // namespace

std::vector<task::Trace> RunEpisodeRange(const LoadedAgent& agent,
                                         const std::vector<EpisodeSpec>& specs, size_t begin,
                                         size_t end, FeatureExtractor* features,
                                         const ExecutorConfig& cfg, bool progress,
                                         const DecisionHook& hook) {
  NMC_CHECK(begin <= end && end <= specs.size());
  torch::NoGradGuard no_grad;
  const AgentEntry& entry = FindAgent(agent.name, "agent");
  // EQA episodes without a target distance share one per question.
  std::map<const eqa::QuestionRecord*, std::shared_ptr<const task::TargetDistance>> dist;
  std::vector<task::Trace> traces;
  ProgressBar bar("episodes " + agent.name, static_cast<int64_t>(end - begin), progress);
  for (size_t c0 = begin; c0 < end; c0 += cfg.batch) {
    const size_t c1 = std::min(end, c0 + cfg.batch);
    std::vector<EpisodeSpec> chunk(specs.begin() + c0, specs.begin() + c1);
    std::vector<const EpisodeSpec*> ptrs;
    for (EpisodeSpec& s : chunk) {
      CheckAndFill(&s, entry, agent.name, &dist);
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
  return traces;
}

std::vector<task::Trace> RunEpisodes(const LoadedAgent& agent,
                                     const std::vector<EpisodeSpec>& specs, VqaBundle* vqa,
                                     FeatureExtractor* features, const ExecutorConfig& cfg,
                                     bool progress, const DecisionHook& hook) {
  std::vector<task::Trace> traces =
      RunEpisodeRange(agent, specs, 0, specs.size(), features, cfg, progress, hook);
  if (vqa) AnswerEpisodes(specs, *vqa, features, cfg.top_answers, &traces);
  return traces;
}

PersistentRollout::PersistentRollout(const LoadedAgent& agent, int slots,
                                     FeatureExtractor* features, const ExecutorConfig& config,
                                     DecisionBatch::Model counted, expert::Task task,
                                     NextSpec next, DecisionHook hook)
    : agent_(agent), fx_(features), cfg_(config), counted_(counted), task_(task),
      next_(std::move(next)), user_hook_(std::move(hook)), specs_(slots), serial_(slots, -1),
      counts_(slots, 0), empty_(slots, false) {
  NMC_CHECK(slots >= 1);
  hook_ = [this](const DecisionBatch& b) {
    if (b.model == counted_ && (b.model != DecisionBatch::Model::kSubPolicy || b.task == task_))
      for (size_t k = 0; k < b.episodes.size(); ++k)
        if (b.choices[k] >= 0) ++counts_[b.episodes[k]];
    if (user_hook_) user_hook_(b);
  };
}

PersistentRollout::~PersistentRollout() = default;

bool PersistentRollout::in_flight(int slot) const {
  return rollout_ && !empty_[slot] && !rollout_->done(slot);
}
const task::Trace& PersistentRollout::trace(int slot) const { return rollout_->trace(slot); }
torch::Tensor PersistentRollout::Features(const std::vector<int>& slots) {
  return rollout_->Features(slots);
}
int64_t PersistentRollout::env_steps() const { return rollout_ ? rollout_->env_steps() : 0; }

void PersistentRollout::Fill(EpisodeSpec* s) {
  CheckAndFill(s, FindAgent(agent_.name, "agent"), agent_.name, &distances_);
}

void PersistentRollout::Begin(std::vector<EpisodeSpec> specs, int64_t first_serial) {
  const AgentEntry& entry = FindAgent(agent_.name, "agent");
  specs_ = std::move(specs);
  for (EpisodeSpec& s : specs_) Fill(&s);
  std::vector<const EpisodeSpec*> ptrs;
  for (const EpisodeSpec& s : specs_) ptrs.push_back(&s);
  rollout_ = std::make_unique<Rollout>(ptrs, 0, agent_.name, fx_, cfg_, hook_, first_serial);
  impl_ = entry.make(agent_, cfg_);
  impl_->Init(*rollout_);
}

bool PersistentRollout::StartNext(int slot) {
  EpisodeSpec s = next_(slot, next_serial_);
  empty_[slot] = !s.record;
  if (empty_[slot]) return false;
  Fill(&s);
  specs_[slot] = std::move(s);
  serial_[slot] = next_serial_++;
  rollout_->Reset(slot, &specs_[slot], DeriveSeed(cfg_.seed, static_cast<uint64_t>(serial_[slot])));
  return true;
}

bool PersistentRollout::AtDecision(int slot) const {
  return counted_ != DecisionBatch::Model::kMaster || rollout_->subgoal(slot) < 0;
}

std::vector<PersistentRollout::Ended> PersistentRollout::Segment(int decisions, VqaBundle* vqa,
                                                                 int stop_after_ended, bool refill) {
  torch::NoGradGuard no_grad;
  NMC_CHECK(decisions >= 1);
  bool all_empty = rollout_ != nullptr;
  for (int i = 0; i < slots() && all_empty; ++i) all_empty = !in_flight(i);
  if (all_empty) {  // every slot emptied: fill them all again, as a refill does
    std::vector<int> restarted;
    for (int i = 0; i < slots(); ++i)
      if (StartNext(i)) restarted.push_back(i);
    if (!restarted.empty()) impl_->Start(*rollout_, restarted);
  }
  if (!rollout_) {
    const int64_t first_serial = next_serial_;
    std::vector<EpisodeSpec> first;
    for (int i = 0; i < slots(); ++i) {
      first.push_back(next_(i, next_serial_));
      serial_[i] = next_serial_++;
      NMC_CHECK_MSG(first.back().record, "a persistent rollout's first episodes must exist");
    }
    Begin(std::move(first), first_serial);
  }
  Rollout& r = *rollout_;
  std::fill(counts_.begin(), counts_.end(), 0);
  std::vector<Ended> ended;
  for (;;) {
    for (int i = 0; i < slots(); ++i)
      if (in_flight(i)) r.SetPaused(i, counts_[i] >= decisions && AtDecision(i));
    const std::vector<int> active = r.Active();
    if (active.empty()) break;
    impl_->Tick(r, active);
    std::vector<int> restarted;
    for (int i : active) {
      if (!r.done(i)) continue;
      ended.push_back({i, serial_[i], specs_[i], r.TakeTrace(i)});
      if (!refill) {
        empty_[i] = true;
        continue;
      }
      if (StartNext(i)) restarted.push_back(i);
    }
    if (!restarted.empty()) impl_->Start(r, restarted);
    if (stop_after_ended > 0 && static_cast<int>(ended.size()) >= stop_after_ended) break;
  }
  for (int i = 0; i < slots(); ++i) r.SetPaused(i, false);
  if (vqa && !ended.empty()) {
    std::vector<EpisodeSpec> specs;
    std::vector<task::Trace> traces;
    for (Ended& e : ended) {
      specs.push_back(e.spec);
      traces.push_back(std::move(e.trace));
    }
    AnswerEpisodes(specs, *vqa, fx_, cfg_.top_answers, &traces);
    for (size_t k = 0; k < ended.size(); ++k) ended[k].trace = std::move(traces[k]);
  }
  return ended;
}

Json PersistentRollout::Save(const std::function<Json(const EpisodeSpec&)>& save_spec) const {
  Json slots_j = Json::array();
  for (int i = 0; i < slots(); ++i) {
    if (!in_flight(i)) {
      slots_j.push_back({{"empty", true}});
      continue;
    }
    slots_j.push_back({{"serial", serial_[i]},
                       {"spec", save_spec(specs_[i])},
                       {"episode", rollout_->SaveEpisode(i)},
                       {"agent", impl_->SaveEpisode(*rollout_, i)}});
  }
  return {{"next_serial", next_serial_}, {"slots", slots_j}};
}

void PersistentRollout::Load(const Json& saved,
                             const std::function<EpisodeSpec(const Json&)>& load_spec) {
  const JsonReader r(saved, "persistent rollout");
  const Json& sl = saved.at("slots");
  if (static_cast<int>(sl.size()) != slots())
    ThrowInputError("persistent rollout", "slots",
                    "holds " + std::to_string(sl.size()) + " environments, this run has " +
                        std::to_string(slots()));
  next_serial_ = r.Int("next_serial");
  std::vector<EpisodeSpec> specs(slots());
  int filler = -1;
  for (int i = 0; i < slots(); ++i)
    if (!sl[i].value("empty", false)) {
      specs[i] = load_spec(sl[i].at("spec"));
      serial_[i] = sl[i].at("serial").get<int64_t>();
      if (filler < 0) filler = i;
    }
  NMC_CHECK_MSG(filler >= 0, "a saved persistent rollout with every slot empty");
  for (int i = 0; i < slots(); ++i) {
    empty_[i] = sl[i].value("empty", false);
    if (empty_[i]) specs[i] = specs[filler];  // a placeholder, ended below
  }
  Begin(std::move(specs));
  for (int i = 0; i < slots(); ++i) {
    if (empty_[i]) {
      rollout_->Finish(i, false);
      continue;
    }
    rollout_->LoadEpisode(i, &specs_[i], sl[i].at("episode"));
    impl_->LoadEpisode(*rollout_, i, sl[i].at("agent"));
  }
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
