#include "nmc/train/cnn_train.h"

#include "nmc/dist/config.h"
#include "nmc/train/run_record.h"
#include "nmc/train/steps.h"

#include <filesystem>

#include "nmc/core/check.h"
#include "nmc/core/image.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/render/renderer.h"

namespace nmc::train {

namespace F = torch::nn::functional;

const FieldTable<CnnTrainConfig>& CnnTrainConfigFields() {
  using C = CnnTrainConfig;
  static const FieldTable<C> t =
      FieldTable<C>("CnnTrainConfig", "CNN training setting")
          .Section("cnn", &C::cnn, nn::CnnConfigFields(), "the CNN (image_size follows the dataset)")
          .Int("batch", &C::batch, 1, 4096, "frames per step")
          .Int("steps", &C::steps, 0, 100000000, "training steps")
          .Real("lr", &C::lr, Range::Above(0), "Adam's learning rate (EQA: 1e-3)")
          .Real("rgb_weight", &C::rgb_weight, Range::Any(), "loss = CE + this x RGB (EQA: 10)")
          .Real("depth_weight", &C::depth_weight, Range::Any(), "  + this x depth (EQA: 10)")
          .Real("max_depth_m", &C::max_depth_m, Range::Any(),
                "depth targets are depth / this, clipped, m")
          .Real("path_share", &C::path_share, Range::Any(),
                "share of frames from expert paths (the rest from random poses)")
          .Int("checkpoint_every", &C::checkpoint_every, 1, 100000000, "steps between checkpoints")
          .Int("eval_every", &C::eval_every, 1, 100000000, "steps between validations")
          .Int("eval_batches", &C::eval_batches, 1, 10000, "validation batches of `batch` frames")
          .Int("threads", &C::threads, 1, 256, "LibTorch and rendering threads")
          .Seed("seed", &C::seed, "initialisation and frame sampling");
  return t;
}
Json CnnTrainConfigToJson(const CnnTrainConfig& c) { return CnnTrainConfigFields().ToJson(c); }
CnnTrainConfig CnnTrainConfigFromJson(const JsonReader& r) {
  return CnnTrainConfigFields().FromJson(r);
}

Json CnnMetrics::ToJson() const {
  return {{"loss", loss},
          {"pixel_accuracy", pixel_accuracy},
          {"mean_iou", mean_iou},
          {"depth_error_m", depth_error_m},
          {"rgb_error", rgb_error}};
}

namespace {

torch::Tensor Loss(const nn::CnnOutputs& out, const FrameBatch& b,
                   const CnnTrainConfig& c) {
  return F::cross_entropy(out.seg_logits, b.semantic) +
         c.rgb_weight * F::smooth_l1_loss(out.rgb, b.rgb) +
         c.depth_weight * F::smooth_l1_loss(out.depth, b.depth);
}

}  // namespace

CnnMetrics EvaluateCnn(nn::MultitaskCnn cnn, const FrameSampler& sampler,
                       const CnnTrainConfig& c, uint64_t seed) {
  torch::NoGradGuard no_grad;
  const bool was_training = cnn->is_training();
  cnn->eval();
  const int64_t k = c.cnn.num_classes;
  torch::Tensor inter = torch::zeros({k}, torch::kDouble), uni = torch::zeros({k}, torch::kDouble);
  double loss = 0, correct = 0, pixels = 0, depth_err = 0, rgb_err = 0;
  for (int i = 0; i < c.eval_batches; ++i) {
    const FrameBatch b = sampler.Batch(seed, i, c.batch);
    const nn::CnnOutputs out = cnn->Forward(b.rgb);
    loss += Loss(out, b, c).item<double>();
    const torch::Tensor pred = out.seg_logits.argmax(1);
    correct += (pred == b.semantic).sum().item<double>();
    pixels += b.semantic.numel();
    depth_err += (out.depth - b.depth).abs().mean().item<double>() * c.max_depth_m;
    rgb_err += (out.rgb - b.rgb).abs().mean().item<double>();
    const torch::Tensor p1 = F::one_hot(pred.flatten(), k).sum(0).to(torch::kDouble);
    const torch::Tensor t1 = F::one_hot(b.semantic.flatten(), k).sum(0).to(torch::kDouble);
    const torch::Tensor both = F::one_hot(b.semantic.flatten().masked_select(pred.flatten() == b.semantic.flatten()), k)
                                   .sum(0)
                                   .to(torch::kDouble);
    inter += both;
    uni += p1 + t1 - both;
  }
  CnnMetrics m;
  const int n = std::max(1, c.eval_batches);
  m.loss = loss / n;
  m.pixel_accuracy = correct / std::max(1.0, pixels);
  const torch::Tensor present = uni > 0;
  m.mean_iou = (inter.masked_select(present) / uni.masked_select(present)).mean().item<double>();
  m.depth_error_m = depth_err / n;
  m.rgb_error = rgb_err / n;
  if (was_training) cnn->train();
  return m;
}

CnnMetrics TrainCnn(const eqa::Dataset& data, const CnnTrainConfig& cfg_in,
                    const std::string& ckpt, bool resume, bool progress, dist::Group* group) {
  const bool main = !group || group->main();
  progress = progress && main;
  if (group && cfg_in.batch < group->size())
    ThrowInputError("--set batch", "batch", std::to_string(cfg_in.batch) + " frames cannot be split over " +
                                                std::to_string(group->size()) + " ranks");
  CnnTrainConfig cfg = cfg_in;
  cfg.cnn.image_size = data.config.agent.image_size;
  torch::set_num_threads(cfg.threads);
  torch::manual_seed(static_cast<uint64_t>(cfg.seed));
  ThreadPool pool(cfg.threads);
  const FrameSampler train(data, eqa::Split::kTrain, cfg.cnn.image_size, cfg.path_share, cfg.max_depth_m, &pool);
  const FrameSampler val(data, eqa::Split::kVal, cfg.cnn.image_size, cfg.path_share, cfg.max_depth_m, &pool);
  nn::MultitaskCnn cnn(cfg.cnn);
  torch::optim::Adam opt(cnn->parameters(), torch::optim::AdamOptions(cfg.lr));
  int step = 0;
  double running = 0;  // smoothed training loss, kept across resumes
  Json history = Json::array();
  const Json inputs = RecordInputs(data.checksum, {});
  if (resume && std::filesystem::exists(ckpt)) {
    const nn::Checkpoint c = nn::LoadCheckpoint(ckpt, "cnn", cnn.ptr().get());
    CheckSameRun(ckpt, c.state, "train_config", CnnTrainConfigToJson(cfg),
                 {"steps", "threads", "checkpoint_every"}, inputs);
    nn::DeserializeOptimizer(c.optimizer, &opt);
    step = c.state.value("step", 0);
    history = c.state.value("history", Json::array());
    running = c.state.value("running_loss", 0.0);
    if (progress) std::fprintf(stderr, "resuming %s at step %d\n", ckpt.c_str(), step);
  }
  if (group) group->BroadcastModule(*cnn);  // one start on every rank
  auto save = [&] {
    if (!main) return;  // rank 0 writes
    nn::Checkpoint c;
    c.kind = "cnn";
    c.config = nn::CnnConfigToJson(cfg.cnn);
    c.state = {{"step", step}, {"history", history}, {"running_loss", running},
               {"train_config", CnnTrainConfigToJson(cfg)}, {"inputs", inputs}};
    c.optimizer = nn::SerializeOptimizer(opt);
    nn::SaveCheckpoint(ckpt, *cnn, c);
  };
  cnn->train();
  ProgressBar bar("cnn steps", cfg.steps, progress);
  bar.Add(step);
  while (step < cfg.steps) {
    // In a group each rank renders and runs its share of the batch.
    const auto [b0, b1] = group ? dist::ShardRange(cfg.batch, group->rank(), group->size())
                                : std::pair<int64_t, int64_t>{0, cfg.batch};
    const FrameBatch b = train.Batch(cfg.seed, step, cfg.batch, static_cast<int>(b0), static_cast<int>(b1));
    // Per step, so that a resumed run draws the EQA decoder's Dropout2d
    // masks as an uninterrupted one does (each rank its own masks).
    torch::manual_seed(DeriveSeed(dist::RankSeed(static_cast<uint64_t>(cfg.seed), group),
                                  0xC7Bu + static_cast<uint64_t>(step)));
    opt.zero_grad();
    torch::Tensor loss = Loss(cnn->Forward(b.rgb), b, cfg);
    double loss_v = 0;
    if (!group) {
      loss.backward();
      loss_v = loss.item<double>();
    } else {
      // The batch mean: each rank's mean weighted by its share.
      loss = loss * (static_cast<double>(b1 - b0) / cfg.batch);
      loss.backward();
      loss_v = group->Sum(loss.item<double>());
    }
    GradientStep(opt, cnn->parameters(), 0, group);
    if (group) group->AverageBuffers(*cnn);  // BatchNorm's running statistics: the ranks' mean
    running = step == 0 ? loss_v : 0.98 * running + 0.02 * loss_v;
    ++step;
    bar.Add();
    if (step % cfg.eval_every == 0 || step == cfg.steps) {
      const CnnMetrics m = EvaluateCnn(cnn, val, cfg, cfg.seed ^ 0x7A1u);
      Json row = m.ToJson();
      row["step"] = step;
      row["train_loss"] = running;
      history.push_back(row);
      if (progress)
        std::fprintf(stderr, "\nstep %d: train loss %.3f, val loss %.3f, pixel acc %.3f, mIoU %.3f, depth err %.3f m\n",
                     step, running, m.loss, m.pixel_accuracy, m.mean_iou, m.depth_error_m);
    }
    if (step % cfg.checkpoint_every == 0 || step == cfg.steps) save();
  }
  bar.Finish();
  if (cfg.steps == 0 || history.empty()) save();
  return EvaluateCnn(cnn, val, cfg, cfg.seed ^ 0x7A1u);
}

void WriteCnnPredictions(nn::MultitaskCnn cnn, const FrameSampler& sampler,
                         const CnnTrainConfig& c, int count,
                         const std::string& png_path) {
  torch::NoGradGuard no_grad;
  cnn->eval();
  const FrameBatch b = sampler.Batch(c.seed ^ 0x9E11u, 0, count);
  const nn::CnnOutputs out = cnn->Forward(b.rgb);
  const int s = static_cast<int>(b.rgb.size(2));
  const int scale = s < 128 ? 2 : 1;
  const int cell = s * scale + 4;
  Image sheet(5 * cell, count * cell + 14, {40, 40, 40});
  const char* titles[5] = {"input", "segmentation", "depth", "reconstruction", "true seg"};
  for (int k = 0; k < 5; ++k) DrawText(&sheet, k * cell + 2, 2, titles[k], {230, 230, 230});
  const torch::Tensor pred = out.seg_logits.argmax(1);
  for (int i = 0; i < count; ++i) {
    Image imgs[5] = {Image(s, s), Image(s, s), Image(s, s), Image(s, s), Image(s, s)};
    auto a_rgb = b.rgb[i].permute({1, 2, 0}).contiguous();
    auto a_rec = out.rgb[i].permute({1, 2, 0}).contiguous();
    const float* in = a_rgb.data_ptr<float>();
    const float* rec = a_rec.data_ptr<float>();
    const torch::Tensor pi = pred[i].contiguous(), ti = b.semantic[i].contiguous();
    const torch::Tensor di = out.depth[i][0].contiguous();
    for (int y = 0; y < s; ++y)
      for (int x = 0; x < s; ++x) {
        const int p = y * s + x;
        auto u8 = [](float v) { return static_cast<uint8_t>(std::clamp(v, 0.f, 1.f) * 255); };
        imgs[0].Set(x, y, {u8(in[3 * p]), u8(in[3 * p + 1]), u8(in[3 * p + 2])});
        imgs[1].Set(x, y, render::LabelColor(static_cast<int>(pi.data_ptr<int64_t>()[p])));
        const uint8_t g = u8(1.f - di.data_ptr<float>()[p]);
        imgs[2].Set(x, y, {g, g, g});
        imgs[3].Set(x, y, {u8(rec[3 * p]), u8(rec[3 * p + 1]), u8(rec[3 * p + 2])});
        imgs[4].Set(x, y, render::LabelColor(static_cast<int>(ti.data_ptr<int64_t>()[p])));
      }
    for (int k = 0; k < 5; ++k) Paste(&sheet, Upscale(imgs[k], scale), k * cell + 2, 14 + i * cell);
  }
  SavePng(png_path, sheet);
}

}  // namespace nmc::train
