// nmc train cnn|vqa, nmc eval cnn|vqa, nmc ask, nmc bench features.
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "apps/nmc/commands.h"
#include "apps/nmc/common.h"
#include "nmc/core/file_io.h"
#include "nmc/core/rng.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/stats.h"
#include "nmc/train/cnn_train.h"
#include "nmc/train/features.h"
#include "nmc/train/rl.h"
#include "nmc/train/vqa_train.h"

namespace nmc::app {

namespace {

using Clock = std::chrono::steady_clock;

// The defaults of a training config with --set overrides applied.
Json ApplySets(Json j, const std::vector<std::string>& sets) {
  ApplySetOverrides(&j, sets);
  return j;
}

void PrintReport(const char* split, const train::VqaReport& r) {
  std::printf("%-5s accuracy %5.1f%%  MRR %.3f  (%d questions)\n", split,
              100 * r.overall.accuracy, r.overall.mrr, r.overall.count);
  for (const auto& [t, s] : r.per_type)
    std::printf("      %-12s accuracy %5.1f%%  MRR %.3f  (%d)\n", t.c_str(), 100 * s.accuracy,
                s.mrr, s.count);
}

// Parses "x,z,h; x,z,h; ..." into poses.
std::vector<sim::Pose> ParsePoses(const std::string& text, int num_headings) {
  std::vector<sim::Pose> out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find(';', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    start = end + 1;
    if (item.find_first_not_of(" ") == std::string::npos) continue;
    double x, z;
    int h;
    if (std::sscanf(item.c_str(), " %lf , %lf , %d", &x, &z, &h) != 3 || h < 0 || h >= num_headings)
      ThrowInputError("--poses", item, "expected 'x,z,heading' with heading 0.." +
                                           std::to_string(num_headings - 1));
    out.push_back({x, z, h});
  }
  if (out.empty()) ThrowInputError("--poses", "", "no poses given");
  return out;
}

// Random free poses over `worlds`' houses (drawn before any timing).
std::vector<train::PoseQuery> RandomPosePool(
    const std::vector<std::unique_ptr<env::HouseWorld>>& worlds, size_t n) {
  Rng rng(5);
  std::vector<train::PoseQuery> pool;
  while (pool.size() < n) {
    const auto& w = worlds[rng.UniformInt(0, static_cast<int>(worlds.size()) - 1)];
    const sim::Rect b = w->house().Bounds();
    const sim::Pose p{rng.Uniform(b.x0, b.x1), rng.Uniform(b.z0, b.z1), rng.UniformInt(0, 39)};
    if (w->nav().IsFree(p.x, p.z)) pool.push_back({w.get(), p});
  }
  return pool;
}

// Frames per second of `fx` on batches of `batch` poses from `pool` for
// about `seconds`.
double FeatureFps(train::FeatureExtractor* fx, const std::vector<train::PoseQuery>& pool,
                  int batch, double seconds) {
  int64_t frames = 0;
  size_t next = 0;
  const auto t0 = Clock::now();
  double el = 0;
  while (el < seconds) {
    std::vector<train::PoseQuery> q;
    for (int i = 0; i < batch; ++i) q.push_back(pool[next++ % pool.size()]);
    fx->Features(q);
    frames += batch;
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return frames / el;
}

}  // namespace

void RegisterTrainCommands(CLI::App* app) {
  CLI::App* trn = app->add_subcommand("train", "train models");
  trn->require_subcommand(1);
  CLI::App* evl = app->add_subcommand("eval", "evaluate models");
  evl->require_subcommand(1);
  {
    auto* cmd = trn->add_subcommand("cnn", "pretrain the multitask CNN on rendered frames of the train houses");
    auto data = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>("out/cnn.ckpt");
    auto sets = std::make_shared<std::vector<std::string>>();
    auto fresh = std::make_shared<bool>(false);
    cmd->add_option("--data", *data, "dataset directory")->required();
    cmd->add_option("--out", *out, "checkpoint path")->capture_default_str();
    cmd->add_option("--set", *sets, "override a setting, e.g. --set steps=500")->take_all();
    cmd->add_flag("--fresh", *fresh, "start over even if the checkpoint exists (default: resume)");
    cmd->callback([=] {
      CheckOutPath(*out, "--out");
      const eqa::Dataset d = eqa::LoadDataset(*data);
      const Json cj = ApplySets(train::CnnTrainConfigToJson(train::CnnTrainConfig()), *sets);
      const train::CnnTrainConfig cfg = train::CnnTrainConfigFromJson(JsonReader(cj, "--set flags"));
      const auto t0 = Clock::now();
      const train::CnnMetrics m = train::TrainCnn(d, cfg, *out, !*fresh, true);
      const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
      ThreadPool pool(cfg.threads);
      const train::FrameSampler val(d, eqa::Split::kVal, d.config.agent.image_size, cfg.path_share,
                                    cfg.max_depth_m, &pool);
      train::WriteCnnPredictions(train::LoadCnn(*out), val, cfg, 8, *out + ".predictions.png");
      Json report = {{"validation", m.ToJson()}, {"seconds", secs}, {"config", cj}};
      SaveJsonFile(*out + ".json", report);
      std::printf("%s\nwrote %s, %s.predictions.png, %s.json\n", report["validation"].dump(2).c_str(),
                  out->c_str(), out->c_str(), out->c_str());
    });
  }
  {
    auto* cmd = evl->add_subcommand("cnn", "CNN metrics on validation houses and a PNG of its predictions");
    auto data = std::make_shared<std::string>();
    auto ckpt = std::make_shared<std::string>("out/cnn.ckpt");
    auto png = std::make_shared<std::string>("out/cnn_predictions.png");
    cmd->add_option("--data", *data, "dataset directory")->required();
    cmd->add_option("--checkpoint", *ckpt, "CNN checkpoint")->capture_default_str();
    cmd->add_option("--out", *png, "side-by-side PNG")->capture_default_str();
    cmd->callback([=] {
      const eqa::Dataset d = eqa::LoadDataset(*data);
      train::CnnTrainConfig cfg;
      torch::set_num_threads(cfg.threads);
      nn::MultitaskCnn cnn = train::LoadCnn(*ckpt);
      cfg.cnn = cnn->config();
      ThreadPool pool(cfg.threads);
      const train::FrameSampler val(d, eqa::Split::kVal, cnn->config().image_size, cfg.path_share,
                                    cfg.max_depth_m, &pool);
      const train::CnnMetrics m = train::EvaluateCnn(cnn, val, cfg, cfg.seed ^ 0x7A1u);
      train::WriteCnnPredictions(cnn, val, cfg, 8, *png);
      std::printf("%s\nwrote %s\n", m.ToJson().dump(2).c_str(), png->c_str());
    });
  }
  {
    auto* cmd = trn->add_subcommand("vqa", "train the VQA model on the last 5 frames of train expert paths");
    auto data = std::make_shared<std::string>();
    auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
    auto out = std::make_shared<std::string>("out/vqa.ckpt");
    auto sets = std::make_shared<std::vector<std::string>>();
    auto fresh = std::make_shared<bool>(false);
    cmd->add_option("--data", *data, "dataset directory")->required();
    cmd->add_option("--cnn", *cnn, "CNN checkpoint (frozen feature extractor)")->capture_default_str();
    cmd->add_option("--out", *out, "checkpoint path (best val epoch)")->capture_default_str();
    cmd->add_option("--set", *sets, "override a setting, e.g. --set epochs=20")->take_all();
    cmd->add_flag("--fresh", *fresh, "start over (default: resume from <out>.last)");
    cmd->callback([=] {
      CheckOutPath(*out, "--out");
      const eqa::Dataset d = eqa::LoadDataset(*data);
      const Json cj = ApplySets(train::VqaTrainConfigToJson(train::VqaTrainConfig()), *sets);
      const train::VqaTrainConfig cfg = train::VqaTrainConfigFromJson(JsonReader(cj, "--set flags"));
      const auto t0 = Clock::now();
      const train::VqaReport r = train::TrainVqa(d, train::LoadCnn(*cnn), cfg, *out, !*fresh, true);
      const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
      PrintReport("val", r);
      SaveJsonFile(*out + ".json", {{"validation", r.ToJson()}, {"seconds", secs}, {"config", cj}});
      std::printf("trained in %.0f s; wrote %s and %s.json\n", secs, out->c_str(), out->c_str());
    });
  }
  {
    auto* cmd = evl->add_subcommand("vqa", "VQA accuracy and MRR on val and test with ground-truth navigation, with baselines");
    auto data = std::make_shared<std::string>();
    auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
    auto ckpt = std::make_shared<std::string>("out/vqa.ckpt");
    auto json = std::make_shared<std::string>();
    cmd->add_option("--data", *data, "dataset directory")->required();
    cmd->add_option("--cnn", *cnn, "CNN checkpoint")->capture_default_str();
    cmd->add_option("--checkpoint", *ckpt, "VQA checkpoint")->capture_default_str();
    cmd->add_option("--json", *json, "also write the report as JSON here");
    cmd->callback([=] {
      const eqa::Dataset d = eqa::LoadDataset(*data);
      torch::set_num_threads(2);
      nn::MultitaskCnn c = train::LoadCnn(*cnn);
      train::VqaBundle b = train::LoadVqa(*ckpt);
      if (b.answers.size() != d.answers.size() || b.vocab.size() != d.vocab.size())
        ThrowInputError(*ckpt, "vocab", "was trained on a dataset with another vocabulary");
      const auto worlds = train::MakeWorlds(d, c->config().image_size);
      train::FeatureExtractor fx(c);
      Json out;
      for (eqa::Split s : {eqa::Split::kVal, eqa::Split::kTest}) {
        const train::VqaExamples ex = train::MakeVqaExamples(d, s, b.model->config().frames, &fx, worlds);
        const train::VqaReport r = train::EvaluateVqa(b.model, ex);
        PrintReport(eqa::SplitName(s), r);
        out[eqa::SplitName(s)] = r.ToJson();
        out[eqa::SplitName(s)]["question_only_baseline"] = eqa::QuestionOnlyAccuracy(d, s);
      }
      const eqa::DatasetStats st = eqa::ComputeStats(d);
      out["test"]["answer_prior_baseline"] = st.answer_prior_test_acc;
      std::printf("baselines on test: question-only %.1f%%, answer prior %.1f%%\n",
                  100 * st.question_only_test_acc, 100 * st.answer_prior_test_acc);
      if (!json->empty()) SaveJsonFile(*json, out);
    });
  }
  {
    auto* cmd = app->add_subcommand("ask", "ask the VQA model a question about a pose sequence or an expert path");
    auto data = std::make_shared<std::string>();
    auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
    auto ckpt = std::make_shared<std::string>("out/vqa.ckpt");
    auto question = std::make_shared<std::string>();
    auto qid = std::make_shared<int>(-1);
    auto house = std::make_shared<std::string>();
    auto poses = std::make_shared<std::string>();
    auto top = std::make_shared<int>(5);
    cmd->add_option("--data", *data, "dataset directory")->required();
    cmd->add_option("--cnn", *cnn, "CNN checkpoint")->capture_default_str();
    cmd->add_option("--checkpoint", *ckpt, "VQA checkpoint")->capture_default_str();
    cmd->add_option("--question", *question, "the question (default: the dataset question's own)");
    cmd->add_option("--question-id", *qid, "use this question's house and expert path");
    cmd->add_option("--house", *house, "house name (with --poses)");
    cmd->add_option("--poses", *poses, "'x,z,heading; ...': the frames to look at (the last 5 are used)");
    cmd->add_option("--top", *top, "answers to print")->capture_default_str()->check(CLI::Range(1, 10000));
    cmd->callback([=] {
      const eqa::Dataset d = eqa::LoadDataset(*data);
      torch::set_num_threads(2);
      nn::MultitaskCnn c = train::LoadCnn(*cnn);
      train::VqaBundle b = train::LoadVqa(*ckpt);
      const int frames = b.model->config().frames;
      std::vector<sim::Pose> seq;
      std::string house_name = *house, text = *question;
      if (*qid >= 0) {
        if (*qid >= static_cast<int>(d.questions.size()))
          ThrowInputError("--question-id", "", "no such question");
        const eqa::QuestionRecord& r = d.questions[*qid];
        house_name = r.question.house;
        seq = r.path.poses;
        if (text.empty()) text = r.question.text;
        std::printf("question %d: %s (true answer: %s)\n", *qid, r.question.text.c_str(),
                    r.question.answer.c_str());
      } else {
        if (house_name.empty() || poses->empty())
          ThrowInputError("nmc ask", "", "give --question-id, or --house and --poses");
        seq = ParsePoses(*poses, d.config.agent.num_headings);
      }
      if (text.empty()) ThrowInputError("--question", "", "no question given");
      const sim::House* h = nullptr;
      for (const sim::House& x : d.houses)
        if (x.name == house_name) h = &x;
      if (!h) ThrowInputError("--house", house_name, "no such house in the dataset");
      sim::AgentConfig agent = d.config.agent;
      agent.image_size = c->config().image_size;
      env::HouseWorld world(*h, agent);
      for (const sim::Pose& p : seq)
        if (!world.nav().IsFree(p.x, p.z))
          ThrowInputError("--poses", std::to_string(p.x) + "," + std::to_string(p.z),
                          "pose is inside a wall or an object, or outside the house");
      std::vector<train::PoseQuery> q;
      for (int k = 0; k < frames; ++k)
        q.push_back({&world, seq[std::max<int>(0, static_cast<int>(seq.size()) - frames + k)]});
      train::FeatureExtractor fx(c);
      const torch::Tensor feats = fx.Features(q).unsqueeze(0);
      torch::Tensor tokens, lengths;
      std::vector<std::string> unknown;
      train::EncodeQuestion(b.vocab, text, &tokens, &lengths, &unknown);
      for (const std::string& u : unknown)
        std::printf("note: '%s' is not in the vocabulary; read as <UNK>\n", u.c_str());
      torch::NoGradGuard ng;
      const nn::VqaOutputs o = b.model->Forward(feats, tokens, lengths);
      const torch::Tensor p = torch::softmax(o.logits[0], 0);
      const auto [vals, idx] = p.topk(std::min<int64_t>(*top, p.size(0)));
      std::printf("%s\n", text.c_str());
      for (int64_t i = 0; i < vals.size(0); ++i)
        std::printf("  %-16s %5.1f%%\n", b.answers.Answer(static_cast<int>(idx[i].item<int64_t>())).c_str(),
                    100 * vals[i].item<double>());
      std::printf("attention over the last %d frames:", frames);
      for (int k = 0; k < frames; ++k) std::printf(" %.2f", o.attention[0][k].item<double>());
      std::printf("\n");
    });
  }
}

void RegisterFeatureBench(CLI::App* bench) {
  {
    auto* cmd = bench->add_subcommand(
        "rl", "sub-policy A2C env steps/s with learning, and the feature pipeline in the same run (JSON)");
    auto data = std::make_shared<std::string>();
    auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
    auto updates = std::make_shared<int>(8);
    auto init = std::make_shared<std::string>();
    auto sets = std::make_shared<std::vector<std::string>>();
    cmd->add_option("--data", *data, "dataset directory")->required();
    cmd->add_option("--cnn", *cnn, "CNN checkpoint")->capture_default_str();
    cmd->add_option("--updates", *updates, "timed updates (after one warm-up)")->capture_default_str()->check(CLI::Range(1, 100000));
    cmd->add_option("--init", *init, "sub-policies checkpoint to start from (BC: the BC+A3C workload; "
                                     "default: from scratch, whose episodes are short)");
    cmd->add_option("--set", *sets, "RL settings, e.g. --set task=0 episodes_per_update=128")->take_all();
    cmd->callback([=] {
      if (*updates < 1) ThrowInputError("--updates", "updates", "must be >= 1");
      const eqa::Dataset d = eqa::LoadDataset(*data);
      Json cj = train::RlConfigToJson(train::RlConfig());
      ApplySetOverrides(&cj, *sets);
      const train::RlConfig cfg = train::RlConfigFromJson(JsonReader(cj, "--set flags"));
      nn::MultitaskCnn c = train::LoadCnn(*cnn);
      const double rl = train::BenchSubpolicyRl(d, c, cfg, *init, *updates);
      // The feature pipeline alone (batch 64, uncached) on the same houses.
      const auto worlds = train::MakeWorlds(d, c->config().image_size);
      train::FeatureExtractor fx(c, cfg.threads, 0);
      const double fps = FeatureFps(&fx, RandomPosePool(worlds, 4096), 64, 3.0);
      const char* wait = std::getenv("OMP_WAIT_POLICY");
      const Json out = {{"machine", {{"hardware_threads", HardwareThreads()},
                                     {"torch_threads", cfg.threads},
                                     {"omp_wait_policy", wait ? wait : "(unset)"}}},
                        {"rl", {{"algorithm", "sub-policy A2C + GAE (synchronous, batched), learning included"},
                                {"task", cfg.task},
                                {"init", init->empty() ? "scratch" : *init},
                                {"episodes_per_update", cfg.episodes_per_update},
                                {"image_size", c->config().image_size},
                                {"timed_updates", *updates},
                                {"env_steps_per_s", rl}}},
                        {"features_batch64_frames_per_s", fps},
                        {"rl_over_features", rl / fps}};
      std::printf("%s\n", out.dump(2).c_str());
    });
  }

  auto* cmd = bench->add_subcommand("features", "render+encode throughput at batch 1/16/64, cache hit rate, CNN share (JSON)");
  auto data = std::make_shared<std::string>();
  auto cnn = std::make_shared<std::string>();
  auto seconds = std::make_shared<double>(2.0);
  cmd->add_option("--data", *data, "dataset directory")->required();
  cmd->add_option("--cnn", *cnn, "CNN checkpoint (default: an untrained 64x64 CNN; same cost)");
  cmd->add_option("--seconds", *seconds, "time per measurement")->capture_default_str()->check(CLI::Range(0.01, 3600.0));
  cmd->callback([=] {
    const eqa::Dataset d = eqa::LoadDataset(*data);
    torch::set_num_threads(2);
    nn::CnnConfig cc;
    cc.image_size = d.config.agent.image_size;
    nn::MultitaskCnn c = cnn->empty() ? nn::MultitaskCnn(cc) : train::LoadCnn(*cnn);
    const auto worlds = train::MakeWorlds(d, c->config().image_size);
    Json out;
    const char* wait = std::getenv("OMP_WAIT_POLICY");
    out["machine"] = {{"hardware_threads", HardwareThreads()},
                      {"torch_threads", torch::get_num_threads()},
                      {"omp_wait_policy", wait ? wait : "(unset: libgomp default, active)"}};
    Json rows = Json::array();
    const std::vector<train::PoseQuery> pool_q = RandomPosePool(worlds, 4096);
    for (int batch : {1, 16, 64}) {
      train::FeatureExtractor fx(c, 2, 0);  // cache disabled: every pose rendered
      const double fps = FeatureFps(&fx, pool_q, batch, *seconds);
      const train::FeatureStats& s = fx.stats();
      rows.push_back({{"batch", batch}, {"frames_per_s", fps},
                      {"cnn_share", s.cnn_s / std::max(1e-9, s.cnn_s + s.render_s)}});
    }
    out["uncached"] = rows;
    // Expert-path workload: every question's path walked in batches of 64
    // poses, twice (as a second training epoch would).
    train::FeatureExtractor fx(c, 2);
    const auto by_name = train::WorldsByName(worlds);
    std::vector<train::PoseQuery> all;
    for (const eqa::QuestionRecord& r : d.questions)
      for (const sim::Pose& p : r.path.poses) all.push_back({by_name.at(r.question.house), p});
    const auto t0 = Clock::now();
    for (int epoch = 0; epoch < 2; ++epoch)
      for (size_t s = 0; s < all.size(); s += 64)
        fx.Features(std::vector<train::PoseQuery>(all.begin() + s, all.begin() + std::min(all.size(), s + 64)));
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    out["expert_paths"] = {{"queries", fx.stats().queries}, {"hit_rate", fx.stats().HitRate()},
                           {"queries_per_s", fx.stats().queries / el}};
    std::printf("%s\n", out.dump(2).c_str());
  });
}

}  // namespace nmc::app
