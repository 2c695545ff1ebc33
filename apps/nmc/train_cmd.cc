// nmc train cnn|vqa, nmc eval cnn|vqa, nmc ask, nmc bench features.
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>

#include "apps/nmc/commands.h"
#include "apps/nmc/common.h"
#include "apps/nmc/dist_flags.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/core/file_io.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/rng.h"
#include "nmc/core/thread_pool.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/stats.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/train/cnn_train.h"
#include "nmc/train/rl.h"
#include "nmc/train/run_record.h"
#include "nmc/train/vqa_train.h"

namespace nmc::app {

namespace {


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


// Random free poses over `worlds`' houses (drawn before any timing).
std::vector<agent::PoseQuery> RandomPosePool(const env::Worlds& worlds, size_t n) {
  Rng rng(5);
  std::vector<agent::PoseQuery> pool;
  while (pool.size() < n) {
    const auto& w = worlds.all()[rng.UniformInt(0, worlds.size() - 1)];
    const sim::Rect b = w->house().Bounds();
    const sim::Pose p{rng.Uniform(b.x0, b.x1), rng.Uniform(b.z0, b.z1), rng.UniformInt(0, 39)};
    if (w->nav().IsFree(p.x, p.z)) pool.push_back({w.get(), p});
  }
  return pool;
}

// Poses per second of `step` on batches of `batch` poses from `pool` for
// about `seconds`.
double PoseRate(const std::vector<agent::PoseQuery>& pool, int batch, double seconds,
                const std::function<void(const std::vector<agent::PoseQuery>&)>& step) {
  int64_t frames = 0;
  size_t next = 0;
  const auto t0 = Clock::now();
  double el = 0;
  while (el < seconds) {
    std::vector<agent::PoseQuery> q;
    for (int i = 0; i < batch; ++i) q.push_back(pool[next++ % pool.size()]);
    step(q);
    frames += batch;
    el = SecondsSince(t0);
  }
  return frames / el;
}

// Frames per second of `fx` on batches of `batch` poses from `pool`.
double FeatureFps(agent::FeatureExtractor* fx, const std::vector<agent::PoseQuery>& pool,
                  int batch, double seconds) {
  return PoseRate(pool, batch, seconds, [fx](const std::vector<agent::PoseQuery>& q) { fx->Features(q); });
}

// Frames per second of the renderer alone (agent::RenderBatch: render and
// convert to floats) over `threads` threads, batches of 64 from `pool`.
double RenderFps(const std::vector<agent::PoseQuery>& pool, int image_size, int threads, double seconds) {
  ThreadPool tp(threads);
  return PoseRate(pool, 64, seconds,
                  [&](const std::vector<agent::PoseQuery>& q) { agent::RenderBatch(q, image_size, &tp); });
}

// The folded encoder alone on 64 random channels-last frames (as the
// extractor feeds it), against a 1024^3 sgemm on the same threads: how
// close the CNN runs to what this CPU does in float32, and the most the
// pipeline could reach over the renderer (`render_fps`) with the encoder at
// that rate.
Json EncoderRoofline(nn::MultitaskCnn c, double seconds, double render_fps) {
  c->eval();
  torch::InferenceMode guard;
  const int64_t side = c->config().image_size;
  const torch::Tensor nchw = torch::rand({64, 3, side, side});
  c->Encode(nchw);  // the NCHW pass first at a new batch size (features.cc)
  const torch::Tensor x = nchw.contiguous(at::MemoryFormat::ChannelsLast);
  auto rate = [&](const std::function<void()>& f) {
    f();
    int64_t n = 0;
    const auto t0 = Clock::now();
    do {
      f();
      ++n;
    } while (SecondsSince(t0) < seconds);
    return n / SecondsSince(t0);
  };
  const double enc_fps = 64 * rate([&] { c->Encode(x); });
  const torch::Tensor a = torch::rand({1024, 1024}), b = torch::rand({1024, 1024});
  const double gemm_gflops = 2.0 * 1024 * 1024 * 1024 * rate([&] { torch::mm(a, b); }) / 1e9;
  const double flops = static_cast<double>(nn::EncoderFlopsPerFrame(c->config()));
  return {{"batch", 64},
          {"frames_per_s", enc_fps},
          {"flop_per_frame", flops},
          {"gflop_per_s", enc_fps * flops / 1e9},
          {"sgemm_1024_gflop_per_s", gemm_gflops},
          {"over_sgemm", enc_fps * flops / 1e9 / gemm_gflops},
          // render and encode in turn on the same threads: 1 / (1/r + 1/e)
          {"pipeline_bound_over_renderer", enc_fps / (enc_fps + render_fps)}};
}

void RegisterTrainCnn(CLI::App* trn) {
  auto* cmd = trn->add_subcommand("cnn", "pretrain the multitask CNN on rendered frames of the train houses");
  auto data = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("out/cnn.ckpt");
  AddDataFlag(cmd, data.get());
  cmd->add_option("--out", *out, "checkpoint path")->capture_default_str();
  const auto tf = AddTrainFlags(cmd, "override a setting, e.g. --set steps=500 (nmc settings show CnnTrainConfig)",
                                "start over even if the checkpoint exists (default: resume)");
  cmd->callback([=] {
    // Settings are checked before the (slow) dataset load.
    Json cj = ApplySets(train::CnnTrainConfigToJson(train::CnnTrainConfig()), tf->sets);
    const train::CnnTrainConfig cfg = train::CnnTrainConfigFromJson(JsonReader(cj, "--set flags"));
    if (PrintConfig(tf->print, train::CnnTrainConfigToJson(cfg))) return;
    const dist::DistConfig dc = ResolveDist(tf->dist);
    const auto locks = ClaimOutputsOnRankZero(dc, {{"--data", *data}}, {{"--out", *out}});
    const eqa::Dataset d = eqa::LoadDataset(*data);
    cj["cnn"]["image_size"] = d.config.agent.image_size;  // what TrainCnn uses (the report says so)
    const bool finished = !tf->fresh && nn::CheckpointReached(*out, "step", cfg.steps);
    if (finished)  // a re-run under other settings or data is refused, not kept
      train::CheckFinishedRun(*out, "train_config", cj, {"steps", "threads", "checkpoint_every"},
                              train::RecordInputs(d.checksum, {}));
    if (KeepFinishedReportOnRanks(dc, *out, finished)) return;
    const std::unique_ptr<dist::Group> group = JoinGroup(dc);
    const auto t0 = Clock::now();
    const train::CnnMetrics m = train::TrainCnn(d, cfg, *out, !tf->fresh, true, group.get());
    if (dc.rank != 0) return;
    const double secs = SecondsSince(t0);
    ThreadPool pool(cfg.threads);
    const train::FrameSampler val(d, eqa::Split::kVal, d.config.agent.image_size, cfg.path_share,
                                  cfg.max_depth_m, &pool);
    train::WriteCnnPredictions(agent::LoadCnn(*out), val, cfg, 8, *out + ".predictions.png");
    Json report = {{"validation", m.ToJson()}, {"seconds", secs}, {"config", cj}};
    SaveJsonFile(*out + ".json", report);
    std::printf("%s\nwrote %s, %s.predictions.png, %s.json\n", report["validation"].dump(2).c_str(),
                out->c_str(), out->c_str(), out->c_str());
  });
}

void RegisterEvalCnn(CLI::App* evl) {
  auto* cmd = evl->add_subcommand("cnn", "CNN metrics on validation houses and a PNG of its predictions");
  auto data = std::make_shared<std::string>();
  auto ckpt = std::make_shared<std::string>("out/cnn.ckpt");
  auto png = std::make_shared<std::string>("out/cnn_predictions.png");
  AddDataFlag(cmd, data.get());
  cmd->add_option("--checkpoint", *ckpt, "CNN checkpoint")->capture_default_str();
  cmd->add_option("--out", *png, "side-by-side PNG")->capture_default_str();
  cmd->callback([=] {
    const auto locks = ClaimOutputs({{"--data", *data}, {"--checkpoint", *ckpt}}, {{"--out", *png}});
    const eqa::Dataset d = eqa::LoadDataset(*data);
    train::CnnTrainConfig cfg;
    torch::set_num_threads(cfg.threads);
    nn::MultitaskCnn cnn = agent::LoadCnn(*ckpt);
    cfg.cnn = cnn->config();
    ThreadPool pool(cfg.threads);
    const train::FrameSampler val(d, eqa::Split::kVal, cnn->config().image_size, cfg.path_share,
                                  cfg.max_depth_m, &pool);
    const train::CnnMetrics m = train::EvaluateCnn(cnn, val, cfg, cfg.seed ^ 0x7A1u);
    train::WriteCnnPredictions(cnn, val, cfg, 8, *png);
    std::printf("%s\nwrote %s\n", m.ToJson().dump(2).c_str(), png->c_str());
  });
}

void RegisterTrainVqa(CLI::App* trn) {
  auto* cmd = trn->add_subcommand("vqa", "train the VQA model on the last 5 frames of train expert paths");
  auto data = std::make_shared<std::string>();
  auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
  auto out = std::make_shared<std::string>("out/vqa.ckpt");
  AddDataFlag(cmd, data.get());
  AddCnnFlag(cmd, cnn.get());
  cmd->add_option("--out", *out, "checkpoint path (best val epoch)")->capture_default_str();
  const auto tf = AddTrainFlags(cmd, "override a setting, e.g. --set epochs=20 (nmc settings show VqaTrainConfig)",
                                "start over (default: resume from <out>.last)");
  auto traces = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--agent-traces", *traces,
                  "trace files of agents' own episodes on train/val questions (eval eqa --split "
                  "train|val): their last frames join the training and validation examples "
                  "(agent-view VQA, beyond the paper)")
      ->take_all();
  auto ratio = std::make_shared<double>(0);
  cmd->add_option("--agent-view-ratio", *ratio,
                  "at most this many agent-view examples per expert example in each split "
                  "(a seeded draw); 0: all")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cmd->callback([=] {
    if (*ratio > 0 && traces->empty())
      ThrowInputError("--agent-view-ratio", std::to_string(*ratio), "needs --agent-traces");
    const Json cj = ApplySets(train::VqaTrainConfigToJson(train::VqaTrainConfig()), tf->sets);
    const train::VqaTrainConfig cfg = train::VqaTrainConfigFromJson(JsonReader(cj, "--set flags"));
    if (PrintConfig(tf->print, train::VqaTrainConfigToJson(cfg))) return;
    const dist::DistConfig dc = ResolveDist(tf->dist);
    std::vector<FileFlag> ins = {{"--data", *data}, {"--cnn", *cnn}};
    for (const std::string& t : *traces) ins.push_back({"--agent-traces", t});
    const auto locks = ClaimOutputsOnRankZero(dc, ins, {{"--out", *out}});
    const eqa::Dataset d = eqa::LoadDataset(*data);
    RefuseLostResumeState(*out, *out + ".last", tf->fresh);
    const bool resuming = !tf->fresh && std::filesystem::exists(*out + ".last");
    const bool finished = resuming && std::filesystem::exists(*out) &&
                          nn::CheckpointReached(*out + ".last", "epoch", cfg.epochs);
    if (resuming)  // a re-run or resume under other settings or data is refused before any feature work
      train::CheckFinishedRun(*out + ".last", "train_config", cj,
                              {"epochs", "threads", "checkpoint_every"},
                              train::VqaInputs(d.checksum, *cnn, *traces, *ratio));
    if (KeepFinishedReportOnRanks(dc, *out, finished)) return;
    const std::unique_ptr<dist::Group> group = JoinGroup(dc);
    const auto t0 = Clock::now();
    const train::VqaReport r =
        train::TrainVqa(d, agent::LoadCnn(*cnn), cfg, *out, !tf->fresh, true, *cnn, group.get(), *traces,
                        *ratio);
    if (dc.rank != 0) return;
    const double secs = SecondsSince(t0);
    PrintReport("val", r);
    Json rep = {{"validation", r.ToJson()}, {"seconds", secs}, {"config", cj}};
    if (!traces->empty()) {
      rep["agent_traces"] = *traces;
      rep["agent_view_ratio"] = *ratio;
    }
    SaveJsonFile(*out + ".json", rep);
    std::printf("trained in %.0f s; wrote %s and %s.json\n", secs, out->c_str(), out->c_str());
  });
}

void RegisterEvalVqa(CLI::App* evl) {
  auto* cmd = evl->add_subcommand("vqa", "VQA accuracy and MRR on val and test with ground-truth navigation, with baselines");
  auto data = std::make_shared<std::string>();
  auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
  auto ckpt = std::make_shared<std::string>("out/vqa.ckpt");
  auto json = std::make_shared<std::string>();
  AddDataFlag(cmd, data.get());
  AddCnnFlag(cmd, cnn.get(), "CNN checkpoint");
  cmd->add_option("--checkpoint", *ckpt, "VQA checkpoint")->capture_default_str();
  cmd->add_option("--json", *json, "also write the report as JSON here");
  cmd->callback([=] {
    const auto locks =
        ClaimOutputs({{"--data", *data}, {"--cnn", *cnn}, {"--checkpoint", *ckpt}}, {{"--json", *json}});
    const eqa::Dataset d = eqa::LoadDataset(*data);
    torch::set_num_threads(2);
    nn::MultitaskCnn c = agent::LoadCnn(*cnn);
    agent::VqaBundle b = agent::LoadVqa(*ckpt, agent::WordsOf(d, *data + "/dataset.json"));
    const env::Worlds worlds(d.houses, d.config.agent, c->config().image_size);
    agent::FeatureExtractor fx(c);
    Json out;
    for (eqa::Split s : {eqa::Split::kVal, eqa::Split::kTest}) {
      const train::VqaExamples ex = train::MakeVqaExamples(d, s, b.model->config().frames, &fx, worlds, nullptr, &b);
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

}  // namespace

void RegisterTrainCommands(CLI::App* app) {
  CLI::App* trn = app->add_subcommand("train", "train models");
  trn->require_subcommand(1);
  CLI::App* evl = app->add_subcommand("eval", "evaluate models");
  evl->require_subcommand(1);
  RegisterTrainCnn(trn);
  RegisterEvalCnn(evl);
  RegisterTrainVqa(trn);
  RegisterEvalVqa(evl);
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
    AddDataFlag(cmd, data.get());
    AddCnnFlag(cmd, cnn.get(), "CNN checkpoint");
    cmd->add_option("--updates", *updates, "timed updates (after one warm-up)")->capture_default_str()->check(CLI::Range(1, 100000));
    cmd->add_option("--init", *init, "sub-policies checkpoint to start from (BC: the BC+A3C workload; "
                                     "default: from scratch, whose episodes are short)");
    cmd->add_option("--set", *sets, "RL settings, e.g. --set task=0 episodes_per_update=128")->take_all();
    auto df = std::make_shared<DistFlags>();
    AddDistFlags(cmd, df.get());
    cmd->callback([=] {
      if (*updates < 1) ThrowInputError("--updates", "updates", "must be >= 1");
      // Under nmc launch: every rank steps its own environments, the
      // updates are synchronous; rank 0 prints every rank's steps/s.
      const std::unique_ptr<dist::Group> group = JoinGroup(ResolveDist(*df));
      const eqa::Dataset d = eqa::LoadDataset(*data);
      Json cj = train::RlConfigToJson(train::RlConfig());
      ApplySetOverrides(&cj, *sets);
      const train::RlConfig cfg = train::RlConfigFromJson(JsonReader(cj, "--set flags"));
      nn::MultitaskCnn c = agent::LoadCnn(*cnn);
      double per_update = 0;
      const double rl = train::BenchSubpolicyRl(d, c, cfg, *init, *updates, group.get(), &per_update);
      if (group && !group->main()) return;
      // The feature pipeline alone (batch 64, uncached) on the same houses.
      const env::Worlds worlds(d.houses, d.config.agent, c->config().image_size);
      agent::FeatureExtractor fx(c, cfg.threads, 0);
      const double fps = FeatureFps(&fx, RandomPosePool(worlds, 4096), 64, 3.0);
      const char* wait = std::getenv("OMP_WAIT_POLICY");
      const Json out = {{"machine", {{"hardware_threads", HardwareThreads()},
                                     {"torch_threads", cfg.threads},
                                     {"omp_wait_policy", wait ? wait : "(unset)"}}},
                        {"rl", {{"algorithm", "sub-policy A2C + GAE (synchronous, batched; complete episodes or n-step segments), learning included"},
                                {"task", static_cast<int>(cfg.task)},
                                {"init", init->empty() ? "scratch" : *init},
                                {"episodes_per_update", cfg.episodes_per_update},
                                {"rollout", train::RlRolloutNames().Name(cfg.rollout)},
                                {"rollout_decisions", cfg.rollout_decisions},
                                {"image_size", c->config().image_size},
                                {"timed_updates", *updates},
                                {"ranks", group ? group->size() : 1},
                                {"seconds_per_update", per_update},
                                {"env_steps_per_s", rl}}},
                        {"features_batch64_frames_per_s", fps},
                        {"rl_over_features", rl / fps}};
      std::printf("%s\n", out.dump(2).c_str());
    });
  }

  auto* cmd = bench->add_subcommand("features", "render+encode throughput at batch 1/16/64/256, cache hit rate, CNN share, the encoder against sgemm (JSON)");
  auto data = std::make_shared<std::string>();
  auto cnn = std::make_shared<std::string>();
  auto seconds = std::make_shared<double>(2.0);
  AddDataFlag(cmd, data.get());
  cmd->add_option("--cnn", *cnn, "CNN checkpoint (default: an untrained 64x64 CNN; same cost)");
  cmd->add_option("--seconds", *seconds, "time per measurement")->capture_default_str()->check(CLI::Range(0.01, 3600.0));
  cmd->callback([=] {
    const eqa::Dataset d = eqa::LoadDataset(*data);
    torch::set_num_threads(2);
    nn::CnnConfig cc;
    cc.image_size = d.config.agent.image_size;
    nn::MultitaskCnn c = cnn->empty() ? nn::MultitaskCnn(cc) : agent::LoadCnn(*cnn);
    const env::Worlds worlds(d.houses, d.config.agent, c->config().image_size);
    Json out;
    const char* wait = std::getenv("OMP_WAIT_POLICY");
    out["machine"] = {{"hardware_threads", HardwareThreads()},
                      {"torch_threads", torch::get_num_threads()},
                      {"omp_wait_policy", wait ? wait : "(unset: libgomp default, active)"}};
    Json rows = Json::array();
    const std::vector<agent::PoseQuery> pool_q = RandomPosePool(worlds, 4096);
    // The renderer alone on the same poses and threads (render and convert
    // to floats, as the pipeline does): what the pipeline is compared with.
    const double render_fps = RenderFps(pool_q, c->config().image_size, 2, *seconds);
    for (int batch : {1, 16, 64, 256}) {
      agent::FeatureExtractor fx(c, 2, 0);  // cache disabled: every pose rendered
      const double fps = FeatureFps(&fx, pool_q, batch, *seconds);
      const agent::FeatureStats& s = fx.stats();
      rows.push_back({{"batch", batch}, {"frames_per_s", fps},
                      {"cnn_share", s.cnn_s / std::max(1e-9, s.cnn_s + s.render_s)},
                      {"over_renderer", fps / render_fps}});
    }
    out["renderer_two_threads_frames_per_s"] = render_fps;
    out["uncached"] = rows;
    out["encoder"] = EncoderRoofline(c, *seconds, render_fps);
    // Expert-path workload: every question's path walked in batches of 64
    // poses, twice (as a second training epoch would).
    agent::FeatureExtractor fx(c, 2);
    std::vector<agent::PoseQuery> all;
    for (const eqa::QuestionRecord& r : d.questions)
      for (const sim::Pose& p : r.path.poses) all.push_back({&worlds.Of(r.question.house), p});
    const auto t0 = Clock::now();
    for (int epoch = 0; epoch < 2; ++epoch)
      for (size_t s = 0; s < all.size(); s += 64)
        fx.Features(std::vector<agent::PoseQuery>(all.begin() + s, all.begin() + std::min(all.size(), s + 64)));
    const double el = SecondsSince(t0);
    out["expert_paths"] = {{"queries", fx.stats().queries}, {"hit_rate", fx.stats().HitRate()},
                           {"queries_per_s", fx.stats().queries / el}};
    std::printf("%s\n", out.dump(2).c_str());
  });
}

}  // namespace nmc::app
