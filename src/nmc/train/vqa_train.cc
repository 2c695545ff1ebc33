#include "nmc/train/vqa_train.h"

#include "nmc/dist/config.h"
#include "nmc/dist/episodes.h"
#include "nmc/train/run_record.h"
#include "nmc/train/steps.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <tuple>

#include "nmc/core/binary_io.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/nn/checkpoint.h"

namespace nmc::train {

const FieldTable<VqaTrainConfig>& VqaTrainConfigFields() {
  using C = VqaTrainConfig;
  static const FieldTable<C> t =
      FieldTable<C>("VqaTrainConfig", "VQA training setting")
          .Int("epochs", &C::epochs, 0, 100000, "passes over the train split")
          .Int("batch", &C::batch, 1, 4096, "questions per batch")
          .Real("lr", &C::lr, Range::Above(0), "Adam's learning rate (EQA: 3e-4)")
          .Int("frames", &C::frames, 1, 64, "the last frames before answering (EQA: 5)")
          .Int("threads", &C::threads, 1, 256, "LibTorch and rendering threads")
          .Int("checkpoint_every", &C::checkpoint_every, 1, 1000000, "epochs between checkpoints")
          .Seed("seed", &C::seed, "initialisation and shuffling")
          .Bool("question_transforms", &C::question_transforms,
                "EQA's question and image transforms (nn::VqaConfig)")
          .Bool("question_only", &C::question_only,
                "train the learned question-only baseline (nn::VqaConfig::question_only: frames replaced by zeros)")
          .Int("held_out_train_houses", &C::held_out_train_houses, 0, 1000000,
               "> 0: the last N train houses pick the best epoch instead of val (kept out of "
               "training; val stays unseen for the best row's selection); 0: val");
  return t;
}
Json VqaTrainConfigToJson(const VqaTrainConfig& c) { return VqaTrainConfigFields().ToJson(c); }
VqaTrainConfig VqaTrainConfigFromJson(const JsonReader& r) {
  return VqaTrainConfigFields().FromJson(r);
}

VqaExamples MakeVqaExamples(const eqa::Dataset& data, eqa::Split split, int frames,
                            agent::FeatureExtractor* features, const env::Worlds& worlds,
                            dist::Group* group, const agent::VqaBundle* words) {
  const eqa::Vocabulary& vocab = words ? words->vocab : data.vocab;
  const eqa::AnswerSet& answer_set = words ? words->answers : data.answers;
  std::vector<const eqa::QuestionRecord*> recs;
  for (const eqa::QuestionRecord& r : data.questions)
    if (data.SplitOf(r.question) == split) recs.push_back(&r);
  VqaExamples ex;
  const int n = static_cast<int>(recs.size());
  std::vector<agent::PoseQuery> queries;
  std::vector<std::string> texts;
  for (const eqa::QuestionRecord* r : recs) {
    const env::HouseWorld* w = &worlds.Of(r->question.house);
    const int len = r->path.size();
    for (int k = 0; k < frames; ++k) {
      const int idx = std::max(0, len - frames + k);
      queries.push_back({w, r->path.poses[idx]});
    }
    texts.push_back(r->question.text);
    ex.types.push_back(r->question.type);
    ex.houses.push_back(r->question.house);
  }
  ex.features = n ? dist::FeaturesOver(group, features, queries).view({n, frames, -1})
                  : torch::zeros({0, frames, features->feature_dim()});
  agent::EncodeQuestions(vocab, texts, &ex.tokens, &ex.lengths);
  ex.answers = torch::zeros({n}, torch::kLong);
  for (int i = 0; i < n; ++i) {
    const int id = answer_set.Id(recs[i]->question.answer);
    NMC_CHECK_MSG(id >= 0, "answer '" << recs[i]->question.answer << "' outside the answer set");
    ex.answers[i] = id;
  }
  return ex;
}

VqaExamples AgentViewExamples(const eqa::Dataset& data, const std::vector<task::Trace>& traces,
                              eqa::Split split, int frames, agent::FeatureExtractor* features,
                              const env::Worlds& worlds, const std::string& source) {
  std::map<int, const eqa::QuestionRecord*> by_id;
  for (const eqa::QuestionRecord& r : data.questions) by_id[r.question.id] = &r;
  VqaExamples ex;
  std::vector<agent::PoseQuery> queries;
  std::vector<std::string> texts;
  std::vector<int64_t> answers;
  for (size_t i = 0; i < traces.size(); ++i) {
    const task::Trace& t = traces[i];
    const auto it = by_id.find(t.question_id);
    const std::string at = "traces[" + std::to_string(i) + "]";
    if (it == by_id.end() || it->second->question.house != t.house)
      ThrowInputError(source, at + ".question_id",
                      "question " + std::to_string(t.question_id) + " of house '" + t.house +
                          "' is not in the dataset");
    const eqa::QuestionRecord& r = *it->second;
    if (data.SplitOf(r.question) != split) continue;
    if (t.answer_poses.empty())
      ThrowInputError(source, at + ".answer_poses", "is empty: write the traces with a VQA model (eval eqa)");
    const env::HouseWorld* w = &worlds.Of(r.question.house);
    const int len = static_cast<int>(t.answer_poses.size());
    for (int k = 0; k < frames; ++k) queries.push_back({w, t.answer_poses[std::max(0, len - frames + k)]});
    texts.push_back(r.question.text);
    ex.types.push_back(r.question.type);
    ex.houses.push_back(r.question.house);
    answers.push_back(data.answers.Id(r.question.answer));
  }
  const int64_t n = static_cast<int64_t>(answers.size());
  ex.features = n ? features->Features(queries).view({n, frames, -1})
                  : torch::zeros({0, frames, features->feature_dim()});
  agent::EncodeQuestions(data.vocab, texts, &ex.tokens, &ex.lengths);
  ex.answers = torch::tensor(answers, torch::kLong);
  return ex;
}

VqaExamples SubsetExamples(const VqaExamples& ex, const std::vector<int64_t>& rows) {
  const torch::Tensor idx = torch::tensor(rows, torch::kLong);
  VqaExamples out;
  out.features = ex.features.index_select(0, idx);
  out.tokens = ex.tokens.index_select(0, idx);
  out.lengths = ex.lengths.index_select(0, idx);
  out.answers = ex.answers.index_select(0, idx);
  for (int64_t r : rows) {
    out.types.push_back(ex.types[r]);
    out.houses.push_back(ex.houses[r]);
  }
  return out;
}

VqaExamples ConcatExamples(const VqaExamples& a, const VqaExamples& b) {
  if (b.size() == 0) return a;
  if (a.size() == 0) return b;
  VqaExamples ex;
  ex.features = torch::cat({a.features, b.features});
  // Pad the shorter token rows with <NULL> (id 0) to the longer width.
  const int64_t t = std::max(a.tokens.size(1), b.tokens.size(1));
  auto pad = [t](const torch::Tensor& x) {
    return x.size(1) == t ? x : torch::cat({x, torch::zeros({x.size(0), t - x.size(1)}, x.options())}, 1);
  };
  ex.tokens = torch::cat({pad(a.tokens), pad(b.tokens)});
  ex.lengths = torch::cat({a.lengths, b.lengths});
  ex.answers = torch::cat({a.answers, b.answers});
  ex.types = a.types;
  ex.types.insert(ex.types.end(), b.types.begin(), b.types.end());
  ex.houses = a.houses;
  ex.houses.insert(ex.houses.end(), b.houses.begin(), b.houses.end());
  return ex;
}

Json VqaReport::ToJson() const {
  Json j = {{"accuracy", overall.accuracy}, {"mrr", overall.mrr}, {"count", overall.count}};
  for (const auto& [t, s] : per_type)
    j["per_type"][t] = {{"accuracy", s.accuracy}, {"mrr", s.mrr}, {"count", s.count}};
  return j;
}

VqaReport EvaluateVqa(nn::VqaModel model, const VqaExamples& ex) {
  torch::NoGradGuard no_grad;
  model->eval();
  VqaReport rep;
  if (ex.size() == 0) return rep;
  const torch::Tensor logits = model->Forward(ex.features, ex.tokens, ex.lengths).logits;
  const torch::Tensor truth = logits.gather(1, ex.answers.view({-1, 1}));
  const torch::Tensor rank = (logits > truth).sum(1) + 1;  // 1 = best
  const torch::Tensor correct = logits.argmax(1) == ex.answers;
  for (int i = 0; i < ex.size(); ++i) {
    const double acc = correct[i].item<bool>() ? 1 : 0;
    const double rr = 1.0 / rank[i].item<int64_t>();
    for (VqaScores* s : {&rep.overall, &rep.per_type[eqa::QuestionTypeName(ex.types[i])]}) {
      s->accuracy += acc;
      s->mrr += rr;
      ++s->count;
    }
  }
  rep.overall.accuracy /= rep.overall.count;
  rep.overall.mrr /= rep.overall.count;
  for (auto& [t, s] : rep.per_type) {
    s.accuracy /= s.count;
    s.mrr /= s.count;
  }
  return rep;
}

namespace {

Json VqaCheckpointConfig(const nn::VqaConfig& c, const eqa::Dataset& d) {
  Json j = nn::VqaConfigToJson(c);
  j["vocab"] = d.vocab.ToJson();
  j["answers"] = d.answers.ToJson();
  return j;
}

// One epoch's batches in the order `perm` (a step per batch); in a group
// each rank takes its share of every batch. Returns the mean batch loss.
double VqaEpochLoss(nn::VqaModel& model, torch::optim::Adam& opt, const VqaExamples& train,
                    const torch::Tensor& perm, int batch, dist::Group* group) {
  const int n = train.size();
  auto logits_of = [&](const torch::Tensor& idx) {
    return model->Forward(train.features.index_select(0, idx), train.tokens.index_select(0, idx),
                          train.lengths.index_select(0, idx))
        .logits;
  };
  double loss_sum = 0;
  int batches = 0;
  for (int s = 0; s < n; s += batch) {
    const int e = std::min(n, s + batch);
    opt.zero_grad();
    if (!group) {
      const torch::Tensor idx = perm.slice(0, s, e);
      const torch::Tensor loss =
          torch::nn::functional::cross_entropy(logits_of(idx), train.answers.index_select(0, idx));
      loss.backward();
      loss_sum += loss.item<double>();
    } else {
      // Each rank its share of the batch; the loss is the batch's mean.
      const auto [r0, r1] = dist::ShardRange(e - s, group->rank(), group->size());
      double part = 0;
      if (r1 > r0) {
        const torch::Tensor idx = perm.slice(0, s + r0, s + r1);
        const torch::Tensor loss =
            torch::nn::functional::cross_entropy(logits_of(idx), train.answers.index_select(0, idx),
                                                 torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kSum)) /
            static_cast<double>(e - s);
        loss.backward();
        part = loss.item<double>();
      }
      loss_sum += group->Sum(part);
    }
    GradientStep(opt, model->parameters(), 0, group);
    ++batches;
  }
  return loss_sum / std::max(1, batches);
}

}  // namespace

std::set<std::string> HeldOutTrainHouses(const eqa::Dataset& data, int n) {
  std::vector<std::string> train;
  for (const sim::House& h : data.houses)
    if (data.split_of.at(h.name) == eqa::Split::kTrain) train.push_back(h.name);
  if (n > 0 && n >= static_cast<int>(train.size()))
    ThrowInputError("VQA training settings", "held_out_train_houses",
                    std::to_string(n) + " would leave no train house: the dataset has " +
                        std::to_string(train.size()));
  return {train.end() - std::min<size_t>(n, train.size()), train.end()};
}

std::pair<VqaExamples, VqaExamples> PartitionByHouse(const VqaExamples& ex, const std::set<std::string>& houses) {
  std::vector<int64_t> out, in;
  for (int i = 0; i < ex.size(); ++i) (houses.count(ex.houses[i]) ? in : out).push_back(i);
  auto subset = [&ex](const std::vector<int64_t>& rows) { return rows.empty() ? VqaExamples() : SubsetExamples(ex, rows); };
  return {subset(out), subset(in)};
}

Json VqaInputs(const std::string& dataset_checksum, const std::string& cnn_path,
               const std::vector<std::string>& agent_traces, double agent_view_ratio) {
  Json inputs = RecordInputs(dataset_checksum, {{"cnn", cnn_path}});
  for (size_t i = 0; i < agent_traces.size(); ++i)
    inputs["files"]["agent_traces_" + std::to_string(i)] = {
        {"path", agent_traces[i]}, {"kind", "nmc-traces"}, {"fnv1a64", HexChecksum(ReadFile(agent_traces[i]))}};
  // The ratio is kept as a pseudo-file, so that a resume under another one
  // is refused by the same comparison.
  if (!agent_traces.empty())
    inputs["files"]["agent_view_ratio"] = {{"path", std::to_string(agent_view_ratio)}, {"kind", "setting"},
                                           {"fnv1a64", std::to_string(agent_view_ratio)}};
  return inputs;
}

VqaReport TrainVqa(const eqa::Dataset& data, nn::MultitaskCnn cnn,
                   const VqaTrainConfig& cfg, const std::string& ckpt, bool resume,
                   bool progress, const std::string& cnn_path, dist::Group* group,
                   const std::vector<std::string>& agent_traces, double agent_view_ratio) {
  const bool main = !group || group->main();
  progress = progress && main;
  torch::set_num_threads(cfg.threads);
  torch::manual_seed(cfg.seed);
  const env::Worlds worlds(data.houses, data.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, cfg.threads);
  const std::set<std::string> held_out = HeldOutTrainHouses(data, cfg.held_out_train_houses);
  VqaExamples train = MakeVqaExamples(data, eqa::Split::kTrain, cfg.frames, &fx, worlds, group);
  VqaExamples val;
  if (held_out.empty())
    val = MakeVqaExamples(data, eqa::Split::kVal, cfg.frames, &fx, worlds, group);
  else
    std::tie(train, val) = PartitionByHouse(train, held_out);
  VqaExamples agent_train, agent_val;
  for (size_t i = 0; i < agent_traces.size(); ++i) {
    const std::string& path = agent_traces[i];
    std::string dataset;
    const std::vector<task::Trace> traces = task::LoadTraces(path, &dataset);
    if (!dataset.empty() && dataset != data.checksum)
      ThrowInputError(path, "dataset", "the traces ran on dataset " + dataset + ", not this one (" +
                                           data.checksum + ")");
    // The answering model must not see the test houses.
    if (AgentViewExamples(data, traces, eqa::Split::kTest, cfg.frames, &fx, worlds, path).size() > 0)
      ThrowInputError(path, "traces", "holds episodes of test questions: give traces of the train "
                                      "and val splits only (eval eqa --split train|val)");
    const VqaExamples on_val = AgentViewExamples(data, traces, eqa::Split::kVal, cfg.frames, &fx, worlds, path);
    if (!held_out.empty() && on_val.size() > 0)
      ThrowInputError(path, "traces",
                      "holds episodes of val questions, which held_out_train_houses keeps for the "
                      "selection of the best row: give traces of the train split only (eval eqa --split train)");
    VqaExamples on_train = AgentViewExamples(data, traces, eqa::Split::kTrain, cfg.frames, &fx, worlds, path);
    VqaExamples on_held_out;
    if (!held_out.empty()) std::tie(on_train, on_held_out) = PartitionByHouse(on_train, held_out);
    agent_train = ConcatExamples(agent_train, on_train);
    agent_val = ConcatExamples(agent_val, held_out.empty() ? on_val : on_held_out);
  }
  // At most agent_view_ratio agent-view examples per expert one (a draw
  // from the seed); 0: all of them.
  auto cap = [&](const VqaExamples& agent, int experts, uint64_t salt) {
    const int keep = static_cast<int>(agent_view_ratio * experts);
    if (agent_view_ratio <= 0 || agent.size() <= keep) return agent;
    std::vector<int64_t> idx(agent.size());
    for (int64_t i = 0; i < agent.size(); ++i) idx[i] = i;
    Rng rng(DeriveSeed(cfg.seed, salt));
    rng.Shuffle(&idx);
    idx.resize(keep);
    std::sort(idx.begin(), idx.end());
    return SubsetExamples(agent, idx);
  };
  if (!agent_traces.empty()) {
    train = ConcatExamples(train, cap(agent_train, train.size(), 0xA6E17u));
    val = ConcatExamples(val, cap(agent_val, val.size(), 0xA6E18u));
  }
  if (progress && !agent_traces.empty())
    std::fprintf(stderr, "vqa: %d train and %d val examples with the agents' views\n", train.size(), val.size());
  nn::VqaConfig mc;
  mc.question.vocab_size = data.vocab.size();
  mc.image_dim = cnn->feature_dim();
  mc.frames = cfg.frames;
  mc.num_answers = data.answers.size();
  mc.question_transforms = cfg.question_transforms;
  mc.question_only = cfg.question_only;
  nn::VqaModel model(mc);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.lr));
  // Periodic (resumable) state lives in <ckpt>.last; the best epoch in ckpt.
  const std::string last = ckpt + ".last";
  int epoch = 0;
  double best_acc = -1;
  Json history = Json::array();
  const Json inputs = VqaInputs(data.checksum, cnn_path, agent_traces, agent_view_ratio);
  if (resume && std::filesystem::exists(last)) {
    const nn::Checkpoint c = nn::LoadCheckpoint(last, "vqa", model.ptr().get());
    CheckSameRun(last, c.state, "train_config", VqaTrainConfigToJson(cfg),
                 {"epochs", "threads", "checkpoint_every"}, inputs);
    nn::DeserializeOptimizer(c.optimizer, &opt);
    epoch = c.state.value("epoch", 0);
    best_acc = c.state.value("best_val_accuracy", -1.0);
    history = c.state.value("history", Json::array());
    if (progress) std::fprintf(stderr, "resuming %s at epoch %d\n", last.c_str(), epoch);
  }
  if (group) group->BroadcastModule(*model);  // one start on every rank
  auto save = [&](const std::string& path) {
    if (!main) return;  // rank 0 writes
    nn::Checkpoint c;
    c.kind = "vqa";
    c.config = VqaCheckpointConfig(mc, data);
    c.state = {{"epoch", epoch}, {"best_val_accuracy", best_acc}, {"history", history},
               {"train_config", VqaTrainConfigToJson(cfg)}, {"inputs", inputs}};
    c.optimizer = nn::SerializeOptimizer(opt);
    nn::SaveCheckpoint(path, *model, c);
  };
  const EpochCheckpoints checkpoints(ckpt, cfg.checkpoint_every, cfg.epochs, group, save);
  ProgressBar bar("vqa epochs", cfg.epochs, progress);
  bar.Add(epoch);
  const int n = train.size();
  while (epoch < cfg.epochs) {
    model->train();
    // Dropout draws from LibTorch's global generator: seeding it per epoch
    // makes a resumed run repeat an uninterrupted one exactly.
    // (In a group each rank draws its own masks.)
    torch::manual_seed(DeriveSeed(dist::RankSeed(cfg.seed, group),
                                  0xD50u + static_cast<uint64_t>(epoch)));
    Rng rng(DeriveSeed(cfg.seed, static_cast<uint64_t>(epoch)));
    std::vector<int64_t> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    rng.Shuffle(&order);
    const torch::Tensor perm = torch::tensor(order, torch::kLong);
    const double train_loss = VqaEpochLoss(model, opt, train, perm, cfg.batch, group);
    ++epoch;
    const VqaReport v = EvaluateVqa(model, val);
    history.push_back({{"epoch", epoch}, {"train_loss", train_loss},
                       {"val_accuracy", v.overall.accuracy}});
    const bool improved = v.overall.accuracy > best_acc;
    if (improved) best_acc = v.overall.accuracy;
    checkpoints.EndEpoch(epoch, improved);
    bar.Add();
  }
  bar.Finish();
  checkpoints.Finish();
  agent::VqaBundle best = agent::LoadVqa(ckpt);
  return EvaluateVqa(best.model, val);
}

}  // namespace nmc::train
