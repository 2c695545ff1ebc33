#include "nmc/train/vqa_train.h"

#include <algorithm>
#include <filesystem>

#include "nmc/core/check.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/nn/checkpoint.h"

namespace nmc::train {

Json VqaTrainConfigToJson(const VqaTrainConfig& c) {
  return {{"epochs", c.epochs}, {"batch", c.batch},   {"lr", c.lr},
          {"frames", c.frames}, {"threads", c.threads}, {"checkpoint_every", c.checkpoint_every},
          {"seed", c.seed}, {"question_transforms", c.question_transforms}};
}

VqaTrainConfig VqaTrainConfigFromJson(const JsonReader& r) {
  VqaTrainConfig c;
  for (auto it = r.json().begin(); it != r.json().end(); ++it) {
    const std::string& k = it.key();
    const JsonReader f = r.Field(k);
    if (k == "epochs") c.epochs = f.GetIntIn(0, 100000);
    else if (k == "batch") c.batch = f.GetIntIn(1, 4096);
    else if (k == "lr") c.lr = f.GetDouble();
    else if (k == "frames") c.frames = f.GetIntIn(1, 64);
    else if (k == "threads") c.threads = f.GetIntIn(1, 256);
    else if (k == "checkpoint_every") c.checkpoint_every = f.GetIntIn(1, 1000000);
    else if (k == "seed") c.seed = f.GetUint64();
    else if (k == "question_transforms") c.question_transforms = f.GetBool();
    else f.Fail("unknown VQA training setting");
  }
  if (c.batch < 1 || c.epochs < 0 || c.frames < 1 || !(c.lr > 0))
    r.Fail("batch >= 1, epochs >= 0, frames >= 1 and lr > 0 are required");
  return c;
}

std::vector<std::unique_ptr<env::HouseWorld>> MakeWorlds(const eqa::Dataset& data,
                                                         int image_size) {
  std::vector<std::unique_ptr<env::HouseWorld>> worlds;
  sim::AgentConfig agent = data.config.agent;
  agent.image_size = image_size;
  for (const sim::House& h : data.houses) worlds.push_back(std::make_unique<env::HouseWorld>(h, agent));
  return worlds;
}

void EncodeQuestion(const eqa::Vocabulary& vocab, const std::string& text,
                    torch::Tensor* tokens, torch::Tensor* lengths,
                    std::vector<std::string>* unknown) {
  const std::vector<int> ids = vocab.Encode(text, unknown);
  *tokens = torch::zeros({1, static_cast<int64_t>(ids.size())}, torch::kLong);
  for (size_t i = 0; i < ids.size(); ++i) (*tokens)[0][i] = ids[i];
  *lengths = torch::full({1}, static_cast<int64_t>(ids.size()), torch::kLong);
}

std::map<std::string, const env::HouseWorld*> WorldsByName(
    const std::vector<std::unique_ptr<env::HouseWorld>>& worlds) {
  std::map<std::string, const env::HouseWorld*> out;
  for (const auto& w : worlds) out[w->house().name] = w.get();
  return out;
}

void EncodeQuestions(const eqa::Vocabulary& vocab, const std::vector<std::string>& texts,
                     torch::Tensor* tokens, torch::Tensor* lengths) {
  std::vector<std::vector<int>> encoded;
  size_t max_len = 1;
  for (const std::string& t : texts) {
    encoded.push_back(vocab.Encode(t));
    max_len = std::max(max_len, encoded.back().size());
  }
  const int64_t n = static_cast<int64_t>(texts.size());
  *tokens = torch::zeros({n, static_cast<int64_t>(max_len)}, torch::kLong);
  *lengths = torch::zeros({n}, torch::kLong);
  auto tok = tokens->accessor<int64_t, 2>();
  auto len = lengths->accessor<int64_t, 1>();
  for (int64_t i = 0; i < n; ++i) {
    for (size_t t = 0; t < encoded[i].size(); ++t) tok[i][t] = encoded[i][t];
    len[i] = static_cast<int64_t>(encoded[i].size());
  }
}

VqaExamples MakeVqaExamples(const eqa::Dataset& data, eqa::Split split, int frames,
                            FeatureExtractor* features,
                            const std::vector<std::unique_ptr<env::HouseWorld>>& worlds) {
  const auto by_name = WorldsByName(worlds);
  std::vector<const eqa::QuestionRecord*> recs;
  for (const eqa::QuestionRecord& r : data.questions)
    if (data.SplitOf(r.question) == split) recs.push_back(&r);
  VqaExamples ex;
  const int n = static_cast<int>(recs.size());
  std::vector<PoseQuery> queries;
  std::vector<std::string> texts;
  for (const eqa::QuestionRecord* r : recs) {
    const env::HouseWorld* w = by_name.at(r->question.house);
    const int len = r->path.size();
    for (int k = 0; k < frames; ++k) {
      const int idx = std::max(0, len - frames + k);
      queries.push_back({w, r->path.poses[idx]});
    }
    texts.push_back(r->question.text);
    ex.types.push_back(r->question.type);
  }
  ex.features = n ? features->Features(queries).view({n, frames, -1})
                  : torch::zeros({0, frames, features->feature_dim()});
  EncodeQuestions(data.vocab, texts, &ex.tokens, &ex.lengths);
  ex.answers = torch::zeros({n}, torch::kLong);
  for (int i = 0; i < n; ++i) ex.answers[i] = data.answers.Id(recs[i]->question.answer);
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

}  // namespace

VqaBundle LoadVqa(const std::string& path) {
  const nn::Checkpoint header = nn::ReadCheckpointHeader(path);
  if (header.kind != "vqa")
    ThrowInputError(path, "kind", "holds a '" + header.kind + "' model, expected 'vqa'");
  const JsonReader r(header.config, path + " config");
  VqaBundle b;
  b.model = nn::VqaModel(nn::VqaConfigFromJson(r));
  b.vocab = eqa::Vocabulary::FromJson(r.Field("vocab"));
  b.answers = eqa::AnswerSet::FromJson(r.Field("answers"));
  nn::LoadCheckpoint(path, "vqa", b.model.ptr().get());
  b.model->eval();
  return b;
}

VqaReport TrainVqa(const eqa::Dataset& data, nn::MultitaskCnn cnn,
                   const VqaTrainConfig& cfg, const std::string& ckpt, bool resume,
                   bool progress) {
  torch::set_num_threads(cfg.threads);
  torch::manual_seed(cfg.seed);
  const auto worlds = MakeWorlds(data, cnn->config().image_size);
  FeatureExtractor fx(cnn, cfg.threads);
  const VqaExamples train = MakeVqaExamples(data, eqa::Split::kTrain, cfg.frames, &fx, worlds);
  const VqaExamples val = MakeVqaExamples(data, eqa::Split::kVal, cfg.frames, &fx, worlds);
  nn::VqaConfig mc;
  mc.question.vocab_size = data.vocab.size();
  mc.image_dim = cnn->feature_dim();
  mc.frames = cfg.frames;
  mc.num_answers = data.answers.size();
  mc.question_transforms = cfg.question_transforms;
  nn::VqaModel model(mc);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(cfg.lr));
  // Periodic (resumable) state lives in <ckpt>.last; the best epoch in ckpt.
  const std::string last = ckpt + ".last";
  int epoch = 0;
  double best_acc = -1;
  Json history = Json::array();
  if (resume && std::filesystem::exists(last)) {
    const nn::Checkpoint c = nn::LoadCheckpoint(last, "vqa", model.ptr().get());
    nn::DeserializeOptimizer(c.optimizer, &opt);
    epoch = c.state.value("epoch", 0);
    best_acc = c.state.value("best_val_accuracy", -1.0);
    history = c.state.value("history", Json::array());
    if (progress) std::fprintf(stderr, "resuming %s at epoch %d\n", last.c_str(), epoch);
  }
  auto save = [&](const std::string& path) {
    nn::Checkpoint c;
    c.kind = "vqa";
    c.config = VqaCheckpointConfig(mc, data);
    c.state = {{"epoch", epoch}, {"best_val_accuracy", best_acc}, {"history", history},
               {"train_config", VqaTrainConfigToJson(cfg)}};
    c.optimizer = nn::SerializeOptimizer(opt);
    nn::SaveCheckpoint(path, *model, c);
  };
  ProgressBar bar("vqa epochs", cfg.epochs, progress);
  bar.Add(epoch);
  const int n = train.size();
  while (epoch < cfg.epochs) {
    model->train();
    // Dropout draws from LibTorch's global generator: seeding it per epoch
    // makes a resumed run repeat an uninterrupted one exactly.
    torch::manual_seed(DeriveSeed(cfg.seed, 0xD50u + static_cast<uint64_t>(epoch)));
    Rng rng(DeriveSeed(cfg.seed, static_cast<uint64_t>(epoch)));
    std::vector<int64_t> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    rng.Shuffle(&order);
    const torch::Tensor perm = torch::tensor(order, torch::kLong);
    double loss_sum = 0;
    int batches = 0;
    for (int s = 0; s < n; s += cfg.batch) {
      const torch::Tensor idx = perm.slice(0, s, std::min(n, s + cfg.batch));
      opt.zero_grad();
      const torch::Tensor logits =
          model->Forward(train.features.index_select(0, idx), train.tokens.index_select(0, idx),
                         train.lengths.index_select(0, idx))
              .logits;
      const torch::Tensor loss =
          torch::nn::functional::cross_entropy(logits, train.answers.index_select(0, idx));
      loss.backward();
      opt.step();
      loss_sum += loss.item<double>();
      ++batches;
    }
    ++epoch;
    const VqaReport v = EvaluateVqa(model, val);
    history.push_back({{"epoch", epoch}, {"train_loss", loss_sum / std::max(1, batches)},
                       {"val_accuracy", v.overall.accuracy}});
    if (v.overall.accuracy > best_acc) {
      best_acc = v.overall.accuracy;
      save(ckpt);
    }
    if (epoch % cfg.checkpoint_every == 0 || epoch == cfg.epochs) save(last);
    bar.Add();
  }
  bar.Finish();
  if (!std::filesystem::exists(ckpt)) save(ckpt);
  VqaBundle best = LoadVqa(ckpt);
  return EvaluateVqa(best.model, val);
}

}  // namespace nmc::train
