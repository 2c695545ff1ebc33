#include "nmc/train/bc.h"

#include "nmc/train/steps.h"

#include "nmc/dist/config.h"
#include "nmc/dist/episodes.h"
#include "nmc/train/run_record.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>

#include "nmc/core/check.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/nn/adamax.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/checkpoint.h"

namespace nmc::train {

namespace {

constexpr int64_t kIgnore = -100;  // cross-entropy target of padding

}  // namespace

const FieldTable<BcConfig>& BcConfigFields() {
  using C = BcConfig;
  static const FieldTable<C> t =
      FieldTable<C>("BcConfig", "behaviour-cloning setting")
          .Section("policy", &C::policy, nn::PolicyConfigFields(),
                   "the policies' sizes (image_dim and vocabularies follow the data)")
          .Int("epochs", &C::epochs, 0, 100000, "passes over the train split")
          .Int("batch", &C::batch, 1, 4096, "sequences per batch (EQA's PACMAN: 20)")
          .Real("lr", &C::lr, Range::Above(0), "learning rate")
          .String("optimizer", &C::optimizer, {"adam", "adamax"},
                  "adam, or adamax as EQA trains PACMAN (nn/adamax.h)")
          .Real("grad_clip", &C::grad_clip, Range::AtLeast(0),
                "global gradient-norm clip; 0: none")
          .Int("threads", &C::threads, 1, 256, "LibTorch and rendering threads")
          .Int("checkpoint_every", &C::checkpoint_every, 1, 1000000, "epochs between checkpoints")
          .Seed("seed", &C::seed, "shuffling and initialisation")
          .Int("master_mid_step_points", &C::master_mid_step_points, 0, 1000,
               "master: decision points inside each plan step, labelled with its subgoal "
               "(docs/training.md); 0: boundaries only, as the paper")
          .Bool("master_mid_step_branch", &C::master_mid_step_branch,
                "master: compute each mid-step point as a one-step branch of its boundary "
                "sequence instead of replaying its context (faster; dropout draws are shared)");
  return t;
}
Json BcConfigToJson(const BcConfig& c) { return BcConfigFields().ToJson(c); }

BcConfig BcModelDefaults(agent::PolicyKind model, const nn::PolicyConfig& policy) {
  BcConfig c;
  c.policy = policy;
  if (model == BcModel::kPacman) {
    c.batch = 20;
    c.policy.pacman_question_transform = true;
  }
  if (model == BcModel::kMaster) c.policy.image_dropout = 0.5;
  return c;
}
BcConfig BcConfigFromJson(const JsonReader& r) { return BcConfigFields().FromJson(r); }

nn::PolicyConfig SizedForData(nn::PolicyConfig policy, const eqa::Dataset& data,
                              const nn::MultitaskCnn& cnn) {
  policy.image_dim = cnn->feature_dim();
  policy.master_question.vocab_size = data.vocab.size();
  policy.pacman_question.vocab_size = data.vocab.size();
  return policy;
}

PathFeatures ComputePathFeatures(const eqa::Dataset& data, eqa::Split split,
                                 agent::FeatureExtractor* features, const env::Worlds& worlds,
                                 dist::Group* group) {
  PathFeatures pf;
  std::vector<agent::PoseQuery> queries;
  std::vector<std::string> texts;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    pf.records.push_back(&r);
    pf.offset.push_back(static_cast<int64_t>(queries.size()));
    const env::HouseWorld* w = &worlds.Of(r.question.house);
    for (const sim::Pose& p : r.path.poses) queries.push_back({w, p});
    texts.push_back(r.question.text);
  }
  pf.features = dist::FeaturesOver(group, features, queries);
  agent::EncodeQuestions(data.vocab, texts, &pf.tokens, &pf.lengths);
  return pf;
}

std::vector<agent::DecisionSequence> BcSequences(BcModel model, const PathFeatures& pf,
                                                 const nn::PolicyConfig& policy,
                                                 int mid_step_points, uint64_t seed, bool branch) {
  std::vector<agent::DecisionSequence> out;
  for (int i = 0; i < static_cast<int>(pf.records.size()); ++i) {
    const eqa::QuestionRecord& r = *pf.records[i];
    switch (model) {
      case BcModel::kMaster: {
        out.push_back(agent::MasterSequence(r, i));
        if (mid_step_points == 0) break;
        Rng rng(DeriveSeed(seed, 0x3D5000ull + static_cast<uint64_t>(i)));
        std::vector<agent::DecisionSequence> mid =
            agent::MasterMidStepSequences(r, i, mid_step_points, &rng);
        if (branch) {
          agent::AttachMidStepBranches(mid, &out.back());
        } else {
          for (agent::DecisionSequence& s : mid) out.push_back(std::move(s));
        }
        break;
      }
      case BcModel::kSubPolicies:
        for (agent::DecisionSequence& s : agent::SubPolicySequences(r, i)) out.push_back(std::move(s));
        break;
      case BcModel::kPacman:
        out.push_back(agent::PacmanSequence(r, i, policy.pacman_max_repeats));
        break;
    }
  }
  return out;
}

Json BcReport::ToJson() const {
  auto scores = [](const BcScores& s) {
    return Json{{"loss", s.loss}, {"accuracy", s.accuracy}, {"decisions", s.decisions}};
  };
  Json j = {{"epochs", epochs},
            {"train", scores(train)},
            {"val", scores(val)},
            {"decisions_per_s", decisions_per_s},
            {"seconds", seconds},
            {"feature_seconds", feature_seconds},
            {"config", config}};
  for (size_t t = 0; t < val_per_task.size(); ++t)
    j["val_per_task"][expert::TaskName(static_cast<expert::Task>(t))] = scores(val_per_task[t]);
  if (world_size > 0) {
    j["updates"] = updates;
    j["world_size"] = world_size;
  }
  return j;
}

torch::Tensor StatesAt(const torch::Tensor& states, const torch::Tensor& b, const torch::Tensor& t) {
  const int64_t T = states.size(1);
  return states.reshape({-1, states.size(2)}).index_select(0, b * T + t);
}

namespace {

// A padded batch of sequences.
struct Batch {
  torch::Tensor image;    // [B, T, F]
  torch::Tensor prev;     // [B, T]
  torch::Tensor targets;  // [B, T], kIgnore past each end
  torch::Tensor rows;     // [B] record rows (question tokens)
  torch::Tensor argument; // [B]
  // PACMAN controller decisions, flattened over the batch.
  torch::Tensor ctrl_image, ctrl_action, ctrl_b, ctrl_parent, ctrl_target;
  // Master mid-step branches, flattened: sequence, step, image, prev, label.
  torch::Tensor br_b, br_step, br_image, br_prev, br_target;
};

Batch MakeBatch(const PathFeatures& pf, const std::vector<agent::DecisionSequence>& seqs,
                const std::vector<int>& pick) {
  const int64_t b = static_cast<int64_t>(pick.size());
  int64_t t = 1;
  for (int i : pick) t = std::max<int64_t>(t, static_cast<int64_t>(seqs[i].poses.size()));
  std::vector<int64_t> image_rows(b * t, 0), prev(b * t, 0), targets(b * t, kIgnore), rows(b),
      argument(b);
  std::vector<int64_t> c_rows, c_action, c_b, c_parent, c_target;
  std::vector<int64_t> br_rows, br_b, br_step, br_prev, br_target;
  for (int64_t k = 0; k < b; ++k) {
    const agent::DecisionSequence& s = seqs[pick[k]];
    const int64_t base = pf.offset[s.record];
    rows[k] = s.record;
    argument[k] = s.argument;
    for (size_t j = 0; j < s.poses.size(); ++j) {
      image_rows[k * t + j] = base + s.poses[j];
      prev[k * t + j] = s.prev[j];
      targets[k * t + j] = static_cast<int>(j) < s.first_trained ? kIgnore : s.targets[j];
    }
    for (size_t i = 0; i < s.branch_step.size(); ++i) {
      br_rows.push_back(base + s.branch_pose[i]);
      br_b.push_back(k);
      br_step.push_back(s.branch_step[i]);
      br_prev.push_back(s.prev[s.branch_step[i]]);
      br_target.push_back(s.branch_target[i]);
    }
    const agent::PacmanDecisions& d = s.pacman;
    for (size_t j = 0; j < d.ctrl_pose.size(); ++j) {
      c_rows.push_back(base + d.ctrl_pose[j]);
      c_action.push_back(d.ctrl_action[j]);
      c_b.push_back(k);
      c_parent.push_back(d.ctrl_parent[j]);
      c_target.push_back(d.ctrl_target[j]);
    }
  }
  auto tensor = [](const std::vector<int64_t>& v) { return torch::tensor(v, torch::kLong); };
  Batch out;
  out.image = pf.features.index_select(0, tensor(image_rows)).view({b, t, -1});
  out.prev = tensor(prev).view({b, t});
  out.targets = tensor(targets).view({b, t});
  out.rows = tensor(rows);
  out.argument = tensor(argument);
  if (!c_rows.empty()) {
    out.ctrl_image = pf.features.index_select(0, tensor(c_rows));
    out.ctrl_action = tensor(c_action);
    out.ctrl_b = tensor(c_b);
    out.ctrl_parent = tensor(c_parent);
    out.ctrl_target = tensor(c_target);
  }
  if (!br_rows.empty()) {
    out.br_image = pf.features.index_select(0, tensor(br_rows));
    out.br_b = tensor(br_b);
    out.br_step = tensor(br_step);
    out.br_prev = tensor(br_prev);
    out.br_target = tensor(br_target);
  }
  return out;
}

// Cross-entropy summed over decisions, their count and the number right.
struct LossSum {
  torch::Tensor loss;
  int64_t decisions = 0;
  int64_t correct = 0;
  void Add(const LossSum& o) {
    loss = loss + o.loss;
    decisions += o.decisions;
    correct += o.correct;
  }
};

LossSum SumCe(const torch::Tensor& logits, const torch::Tensor& targets) {
  const torch::Tensor flat = logits.reshape({-1, logits.size(-1)});
  const torch::Tensor tgt = targets.reshape({-1});
  LossSum s;
  s.loss = torch::nn::functional::cross_entropy(
      flat, tgt,
      torch::nn::functional::CrossEntropyFuncOptions().ignore_index(kIgnore).reduction(
          torch::kSum));
  const torch::Tensor real = tgt != kIgnore;
  s.decisions = real.sum().item<int64_t>();
  s.correct = ((flat.argmax(1) == tgt) & real).sum().item<int64_t>();
  return s;
}


// The loss of one batch for `model`.
LossSum BatchLoss(BcModel model, torch::nn::Module& module, const PathFeatures& pf,
                  const Batch& b, int task) {
  switch (model) {
    case BcModel::kMaster: {
      auto& m = dynamic_cast<nn::MasterPolicyImpl&>(module);
      const torch::Tensor q =
          m.EncodeQuestion(pf.tokens.index_select(0, b.rows), pf.lengths.index_select(0, b.rows));
      const nn::RecurrentOutput seq = m.Forward(q, b.image, b.prev);
      LossSum s = SumCe(seq.logits, b.targets);
      if (b.br_image.defined()) {
        // The state before decision j is the GRU's output at j - 1 (zeros
        // before the first): one step from it at the branch's pose.
        const torch::Tensor before = StatesAt(seq.states, b.br_b, (b.br_step - 1).clamp_min(0));
        const torch::Tensor h0 =
            torch::where((b.br_step > 0).unsqueeze(1), before, torch::zeros_like(before));
        const nn::RecurrentOutput br = m.Forward(q.index_select(0, b.br_b), b.br_image.unsqueeze(1),
                                                 b.br_prev.unsqueeze(1), h0.unsqueeze(0));
        s.Add(SumCe(br.logits, b.br_target));
      }
      return s;
    }
    case BcModel::kSubPolicies: {
      auto& m = dynamic_cast<nn::SubPoliciesImpl&>(module);
      return SumCe(m.task(task)->Forward(b.image, b.prev, b.argument).logits, b.targets);
    }
    case BcModel::kPacman: {
      auto& m = dynamic_cast<nn::PacmanImpl&>(module);
      const torch::Tensor q =
          m.EncodeQuestion(pf.tokens.index_select(0, b.rows), pf.lengths.index_select(0, b.rows));
      const nn::RecurrentOutput plan = m.Plan(q, b.image, b.prev);
      LossSum s = SumCe(plan.logits, b.targets);
      if (b.ctrl_image.defined()) {
        // The planner state that chose each repeated action.
        const torch::Tensor state = StatesAt(plan.states, b.ctrl_b, b.ctrl_parent);
        s.Add(SumCe(m.Control(b.ctrl_image, b.ctrl_action, state), b.ctrl_target));
      }
      return s;
    }
  }
  NMC_CHECK(false);
  return {};
}

// Batches of sequence indices; sub-policy batches hold one task each.
std::vector<std::pair<int, std::vector<int>>> MakeBatches(const std::vector<agent::DecisionSequence>& seqs,
                                                          int batch, Rng* rng) {
  std::vector<std::vector<int>> by_task(nn::kNumSubTasks);
  // Master and PACMAN sequences (task kAnswer) form one group.
  for (int i = 0; i < static_cast<int>(seqs.size()); ++i)
    by_task[seqs[i].task == expert::Task::kAnswer ? 0 : static_cast<int>(seqs[i].task)].push_back(i);
  std::vector<std::pair<int, std::vector<int>>> out;
  for (int t = 0; t < nn::kNumSubTasks; ++t) {
    if (rng) rng->Shuffle(&by_task[t]);
    for (size_t s = 0; s < by_task[t].size(); s += batch)
      out.push_back({t, std::vector<int>(by_task[t].begin() + s,
                                         by_task[t].begin() + std::min(by_task[t].size(), s + batch))});
  }
  if (rng) rng->Shuffle(&out);
  return out;
}

// Clears gradients to undefined rather than zero (LibTorch 1.13's
// zero_grad zeroes them). Adam skips a parameter without a gradient, so a
// sub-policy batch of one task leaves the other tasks' parameters alone;
// with zeroed gradients their Adam momentum kept moving them, and a
// resumed run, whose parameters start without gradients, diverged from an
// uninterrupted one.
void ClearGradients(torch::nn::Module& m) {
  for (torch::Tensor& p : m.parameters()) p.mutable_grad() = torch::Tensor();
}

void Accumulate(const LossSum& l, BcScores* s) {
  s->loss += l.loss.item<double>();
  s->accuracy += static_cast<double>(l.correct);
  s->decisions += l.decisions;
}

void Finish(BcScores* s) {
  if (s->decisions == 0) return;
  s->loss /= s->decisions;
  s->accuracy /= s->decisions;
}

std::shared_ptr<torch::nn::Module> MakeModule(BcModel model, const nn::PolicyConfig& c) {
  switch (model) {
    case BcModel::kMaster: return nn::MasterPolicy(c).ptr();
    case BcModel::kSubPolicies: return nn::SubPolicies(c).ptr();
    case BcModel::kPacman: return nn::Pacman(c).ptr();
  }
  return nullptr;
}

}  // namespace

BcReport EvaluateBc(BcModel model, torch::nn::Module& module, const PathFeatures& pf,
                    const std::vector<agent::DecisionSequence>& seqs) {
  torch::NoGradGuard no_grad;
  module.eval();
  BcReport rep;
  rep.val_per_task.assign(model == BcModel::kSubPolicies ? nn::kNumSubTasks : 0, BcScores());
  for (const auto& [task, pick] : MakeBatches(seqs, 64, nullptr)) {
    const LossSum l = BatchLoss(model, module, pf, MakeBatch(pf, seqs, pick), task);
    Accumulate(l, &rep.val);
    if (!rep.val_per_task.empty()) Accumulate(l, &rep.val_per_task[task]);
  }
  Finish(&rep.val);
  for (BcScores& s : rep.val_per_task) Finish(&s);
  return rep;
}

BcScores BcEpoch(BcModel model, torch::nn::Module& module, torch::optim::Optimizer* opt,
                 const PathFeatures& pf, const std::vector<agent::DecisionSequence>& seqs,
                 const BcConfig& cfg, int epoch, dist::Group* group, int64_t* updates) {
  module.train();
  // (In a group each rank draws its own dropout masks.)
  torch::manual_seed(DeriveSeed(dist::RankSeed(cfg.seed, group),
                                0xBC0u + static_cast<uint64_t>(epoch)));
  Rng rng(DeriveSeed(cfg.seed, static_cast<uint64_t>(epoch)));
  BcScores tr;
  for (const auto& [task, batch] : MakeBatches(seqs, cfg.batch, &rng)) {
    ClearGradients(module);
    // In a group each rank takes its share of the batch; the gradient is
    // the sum over ranks of their losses over the batch's decisions.
    std::vector<int> pick = batch;
    if (group) {
      const auto [b, e] = dist::ShardRange(static_cast<int64_t>(batch.size()), group->rank(), group->size());
      pick.assign(batch.begin() + b, batch.begin() + e);
    }
    const LossSum l = pick.empty() ? LossSum{torch::zeros({}), 0, 0}
                                   : BatchLoss(model, module, pf, MakeBatch(pf, seqs, pick), task);
    const double total = group ? group->Sum(static_cast<double>(l.decisions)) : l.decisions;
    if (total == 0) continue;
    if (l.decisions > 0) (l.loss / total).backward();
    GradientStep(*opt, module.parameters(), cfg.grad_clip, group);
    Accumulate(l, &tr);
    if (updates) ++*updates;
  }
  if (group) {
    const std::vector<double> s = group->SumDoubles({tr.loss, tr.accuracy, static_cast<double>(tr.decisions)});
    tr.loss = s[0];
    tr.accuracy = s[1];
    tr.decisions = static_cast<int64_t>(s[2]);
  }
  Finish(&tr);
  return tr;
}

BcReport TrainBc(const eqa::Dataset& data, nn::MultitaskCnn cnn, BcModel model,
                 const BcConfig& cfg_in, const std::string& ckpt, bool resume, bool progress,
                 const std::string& cnn_path, dist::Group* group) {
  const bool main = !group || group->main();
  progress = progress && main;
  BcConfig cfg = cfg_in;
  cfg.policy = SizedForData(cfg.policy, data, cnn);
  torch::set_num_threads(cfg.threads);
  torch::manual_seed(cfg.seed);
  const env::Worlds worlds(data.houses, data.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, cfg.threads);
  const auto tf = Clock::now();
  const PathFeatures train = ComputePathFeatures(data, eqa::Split::kTrain, &fx, worlds, group);
  const PathFeatures val = ComputePathFeatures(data, eqa::Split::kVal, &fx, worlds, group);
  fx.ClearCache();
  const double feature_seconds = SecondsSince(tf);
  const std::vector<agent::DecisionSequence> train_seqs =
      BcSequences(model, train, cfg.policy, cfg.master_mid_step_points, cfg.seed,
                  cfg.master_mid_step_branch);
  const std::vector<agent::DecisionSequence> val_seqs =
      BcSequences(model, val, cfg.policy, cfg.master_mid_step_points, cfg.seed + 1,
                  cfg.master_mid_step_branch);
  if (train_seqs.empty()) ThrowInputError("dataset", "train", "has no questions to clone");

  std::shared_ptr<torch::nn::Module> module = MakeModule(model, cfg.policy);
  // Adam by default; Adamax (our own, nn/adamax.h) as EQA trains PACMAN.
  std::unique_ptr<torch::optim::Optimizer> opt;
  if (cfg.optimizer == "adamax")
    opt = std::make_unique<nn::Adamax>(module->parameters(), nn::AdamaxOptions(cfg.lr));
  else
    opt = std::make_unique<torch::optim::Adam>(module->parameters(),
                                               torch::optim::AdamOptions(cfg.lr));
  const std::string kind = agent::PolicyKindName(model);
  const std::string last = ckpt + ".last";
  int epoch = 0;
  double best_loss = std::numeric_limits<double>::infinity();
  Json history = Json::array();
  const Json inputs = RecordInputs(data.checksum, {{"cnn", cnn_path}});
  if (resume && std::filesystem::exists(last)) {
    const nn::Checkpoint c = nn::LoadCheckpoint(last, kind, module.get());
    CheckRunKind(last, c.state, "bc");
    CheckSameRun(last, c.state, "train_config", BcConfigToJson(cfg),
                 {"epochs", "threads", "checkpoint_every"}, inputs);
    nn::DeserializeOptimizer(c.optimizer, opt.get());
    epoch = c.state.value("epoch", 0);
    best_loss = c.state.value("best_val_loss", best_loss);
    history = c.state.value("history", Json::array());
    if (progress) std::fprintf(stderr, "resuming %s at epoch %d\n", last.c_str(), epoch);
  }
  if (group) group->BroadcastModule(*module);  // one start on every rank
  auto save = [&](const std::string& path) {
    if (!main) return;  // rank 0 writes
    nn::Checkpoint c;
    c.kind = kind;
    c.config = {{"policy", nn::PolicyConfigToJson(cfg.policy)}, {"vocab", data.vocab.ToJson()}};
    c.state = {{"epoch", epoch}, {"best_val_loss", best_loss}, {"history", history},
               {"train_config", BcConfigToJson(cfg)}, {"inputs", inputs}};
    c.optimizer = nn::SerializeOptimizer(*opt);
    nn::SaveCheckpoint(path, *module, c);
  };
  const EpochCheckpoints checkpoints(ckpt, cfg.checkpoint_every, cfg.epochs, group, save);

  BcReport rep;
  int64_t decisions = 0, updates = 0;
  const auto t0 = Clock::now();
  ProgressBar bar(std::string("bc ") + kind + " epochs", cfg.epochs, progress);
  bar.Add(epoch);
  while (epoch < cfg.epochs) {
    const BcScores tr = BcEpoch(model, *module, opt.get(), train, train_seqs, cfg, epoch, group, &updates);
    decisions += tr.decisions;
    ++epoch;
    const BcReport v = EvaluateBc(model, *module, val, val_seqs);
    Json h = {{"epoch", epoch}, {"train_loss", tr.loss}, {"train_accuracy", tr.accuracy},
              {"val_loss", v.val.loss}, {"val_accuracy", v.val.accuracy}};
    for (const BcScores& t : v.val_per_task) h["val_loss_per_task"].push_back(t.loss);
    history.push_back(h);
    rep.train = tr;
    // Without validation sequences the last epoch is kept.
    const double score = val_seqs.empty() ? -epoch : v.val.loss;
    const bool improved = score < best_loss;
    if (improved) best_loss = score;
    checkpoints.EndEpoch(epoch, improved);
    bar.Add();
  }
  bar.Finish();
  checkpoints.Finish();
  rep.seconds = SecondsSince(t0);
  rep.decisions_per_s = rep.seconds > 0 ? decisions / rep.seconds : 0;
  // Report the kept (best) epoch on val.
  agent::PolicyBundle best;
  const BcReport v = EvaluateBc(model, *agent::LoadPolicy(ckpt, model, &best), val, val_seqs);
  rep.val = v.val;
  rep.val_per_task = v.val_per_task;
  rep.epochs = epoch;
  rep.config = BcConfigToJson(cfg);
  rep.feature_seconds = feature_seconds;
  if (group) {  // single-process reports stay as they were
    rep.updates = updates;
    rep.world_size = group->size();
  }
  return rep;
}

}  // namespace nmc::train
