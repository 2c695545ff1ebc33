#include "nmc/nn/cnn.h"

#include <ATen/Parallel.h>

#include <algorithm>

#include "nmc/core/check.h"

namespace nmc::nn {

const FieldTable<CnnConfig>& CnnConfigFields() {
  using C = CnnConfig;
  static const FieldTable<C> t =
      FieldTable<C>("CnnConfig", "CNN setting")
          .Int("image_size", &C::image_size, 8, 1024, "square input side, pixels (follows the dataset)")
          .Required()
          .Int("num_classes", &C::num_classes, 1, 1024, "semantic classes (4 + 50 objects)")
          .Required()
          .Int("kernel", &C::kernel, 1, 15, "convolution size (EQA: 5)")
          .Required()
          .Bool("padded", &C::padded, "padded convolutions: each block halves the side")
          .Required()
          .IntList("channels", &C::channels, 4, 1, 4096, "the four encoder blocks' widths")
          .Required()
          .String("decoder", &C::decoder, {"small", "eqa"},
                  "small, or EQA's (classifier block with skips); older checkpoints: small")
          .Int("decoder_channels", &C::decoder_channels, 1, 4096,
               "eqa decoder: the classifier block's width (EQA: 512)")
          .Check([](const C& c, const FieldTable<C>::FailFn&) { EncoderSide(c); });
  return t;
}
Json CnnConfigToJson(const CnnConfig& c) { return CnnConfigFields().ToJson(c); }
CnnConfig CnnConfigFromJson(const JsonReader& r) { return CnnConfigFields().FromJson(r); }

int EncoderSide(const CnnConfig& c) {
  int s = c.image_size;
  for (size_t b = 0; b < c.channels.size(); ++b) {
    if (!c.padded) s -= c.kernel - 1;
    s /= 2;
    if (s < 1)
      ThrowInputError("cnn config", "image_size",
                      std::to_string(c.image_size) + " is too small for four blocks" +
                          (c.padded ? "" : " of unpadded convolutions (use padded)"));
  }
  return s;
}

int64_t EncoderFlopsPerFrame(const CnnConfig& c) {
  EncoderSide(c);
  int64_t flops = 0, in = 3, side = c.image_size;
  for (int64_t out : c.channels) {
    const int64_t conv_side = c.padded ? side : side - (c.kernel - 1);
    flops += 2 * in * out * c.kernel * c.kernel * conv_side * conv_side;
    side = conv_side / 2;
    in = out;
  }
  return flops;
}

MultitaskCnnImpl::MultitaskCnnImpl(const CnnConfig& config) : config_(config) {
  const int side = EncoderSide(config);
  encoder_ = torch::nn::Sequential();
  int64_t in = 3;
  const int pad = config.padded ? config.kernel / 2 : 0;
  for (int64_t out : config.channels) {
    encoder_->push_back(torch::nn::Conv2d(
        torch::nn::Conv2dOptions(in, out, config.kernel).padding(pad)));
    encoder_->push_back(torch::nn::BatchNorm2d(out));
    encoder_->push_back(torch::nn::ReLU());
    encoder_->push_back(torch::nn::MaxPool2d(2));
    in = out;
  }
  feature_dim_ = in * side * side;
  register_module("encoder", encoder_);
  using torch::nn::Conv2d;
  using torch::nn::Conv2dOptions;
  int64_t width = 32;
  if (config.decoder == "eqa") {
    // EQA's classifier block: conv k x k -> 512, BN, ReLU, Dropout2d,
    // conv 1x1 512 -> 512, BN, ReLU, Dropout2d. EQA's first conv is
    // unpadded (10x10 -> 6x6 at 224); padded here like the encoder, so a
    // 4x4 map at 64 keeps its side.
    width = config.decoder_channels;
    decoder_ = torch::nn::Sequential(
        Conv2d(Conv2dOptions(in, width, config.kernel).padding(pad)), torch::nn::BatchNorm2d(width),
        torch::nn::ReLU(), torch::nn::Dropout2d(),
        Conv2d(Conv2dOptions(width, width, 1)), torch::nn::BatchNorm2d(width), torch::nn::ReLU(),
        torch::nn::Dropout2d());
    const int64_t outs[3] = {config.num_classes, 1, 3};
    const char* names[3] = {"seg", "depth", "rgb"};
    for (int h = 0; h < 3; ++h) {
      skip2_[h] = register_module(std::string("skip2_") + names[h],
                                  Conv2d(Conv2dOptions(config.channels[1], outs[h], 1)));
      skip3_[h] = register_module(std::string("skip3_") + names[h],
                                  Conv2d(Conv2dOptions(config.channels[2], outs[h], 1)));
    }
  } else {
    // Two 3x3 conv layers on the feature map, then 1x1 heads and a
    // bilinear upsample to the input size.
    decoder_ = torch::nn::Sequential(Conv2d(Conv2dOptions(in, 32, 3).padding(1)), torch::nn::ReLU(),
                                     Conv2d(Conv2dOptions(32, 32, 3).padding(1)), torch::nn::ReLU());
  }
  register_module("decoder", decoder_);
  seg_head_ = register_module("seg_head", Conv2d(Conv2dOptions(width, config.num_classes, 1)));
  depth_head_ = register_module("depth_head", Conv2d(Conv2dOptions(width, 1, 1)));
  rgb_head_ = register_module("rgb_head", Conv2d(Conv2dOptions(width, 3, 1)));
}

std::vector<torch::Tensor> MultitaskCnnImpl::EncoderBlocks(const torch::Tensor& rgb) {
  std::vector<torch::Tensor> blocks;
  torch::Tensor x = rgb;
  size_t i = 0;
  for (auto& m : *encoder_) {
    x = m.forward(x);
    if (++i % 4 == 0) blocks.push_back(x);
  }
  return blocks;
}

torch::Tensor MultitaskCnnImpl::EncodeMapUnfused(const torch::Tensor& rgb) {
  return encoder_->forward(rgb);
}

namespace {

// relu(max_pool2d(x, 2)), which equals max_pool2d(relu(x), 2) since ReLU is
// monotone. On a channels-last float map it is one pass over x: bitwise
// equal to LibTorch 1.13's max_pool2d + relu_ and about 3x faster at 8
// channels on one thread (2.7 vs 7.7 ms for 64 maps of 64x64). Anything
// else goes through LibTorch. Odd sides drop the last row or column, as
// max_pool2d does; unlike it, a NaN is not propagated.
torch::Tensor PoolRelu(const torch::Tensor& x) {
  if (x.dim() != 4 || x.scalar_type() != torch::kFloat ||
      !x.is_contiguous(at::MemoryFormat::ChannelsLast))
    return torch::max_pool2d(x, 2).relu_();
  const int64_t n = x.size(0), c = x.size(1), h = x.size(2), w = x.size(3);
  const int64_t oh = h / 2, ow = w / 2;
  torch::Tensor out =
      torch::empty({n, c, oh, ow}, x.options().memory_format(at::MemoryFormat::ChannelsLast));
  const float* in = x.data_ptr<float>();
  float* o = out.data_ptr<float>();
  const int64_t row = w * c;  // floats per input row
  // Output rows per task: enough work to pay for a thread's wake-up.
  const int64_t grain = std::max<int64_t>(1, 16384 / std::max<int64_t>(1, ow * c));
  at::parallel_for(0, n * oh, grain, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t b = r / oh, y = r % oh;
      const float* top = in + (b * h + 2 * y) * row;
      const float* bot = top + row;
      float* dst = o + r * ow * c;
      for (int64_t xo = 0; xo < ow; ++xo) {
        const float* t = top + 2 * xo * c;
        const float* u = bot + 2 * xo * c;
        float* d = dst + xo * c;
        for (int64_t k = 0; k < c; ++k)
          d[k] = std::max(std::max(std::max(t[k], t[k + c]), std::max(u[k], u[k + c])), 0.f);
      }
    }
  });
  return out;
}

}  // namespace

bool MultitaskCnnImpl::UseFolded() const {
  return !is_training() && !torch::GradMode::is_enabled();
}

std::vector<torch::Tensor> MultitaskCnnImpl::FoldedWeights() {
  // Every tensor the fold reads, in a fixed order: per block the conv's
  // weight and bias and the BatchNorm's weight, bias, mean and variance.
  std::vector<torch::Tensor> src;
  for (const auto& t : encoder_->parameters()) src.push_back(t);
  for (const auto& t : encoder_->buffers()) src.push_back(t);
  std::vector<std::pair<const void*, int64_t>> from;
  from.reserve(src.size());
  for (const torch::Tensor& t : src) from.emplace_back(t.data_ptr(), t._version());
  std::lock_guard<std::mutex> lock(folded_mu_);
  if (from == folded_from_) return folded_;
  // Normal (not inference) tensors, so that the copy serves both modes.
  c10::InferenceMode normal(false);
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> folded;
  for (size_t i = 0; i + 3 < encoder_->size(); i += 4) {
    const auto* conv = encoder_->ptr(i)->as<torch::nn::Conv2d>();
    const auto* bn = encoder_->ptr(i + 1)->as<torch::nn::BatchNorm2d>();
    NMC_CHECK_MSG(conv && bn, "encoder block " << i / 4 << " is not conv, batchnorm, relu, maxpool");
    // y = gamma * (conv(x) + b - mean) / sqrt(var + eps) + beta, folded in
    // double so the only rounding is the final cast.
    const torch::Tensor scale =
        bn->weight.to(torch::kDouble) /
        (bn->running_var.to(torch::kDouble) + bn->options.eps()).sqrt();
    const torch::Tensor w = conv->weight.to(torch::kDouble) * scale.view({-1, 1, 1, 1});
    const torch::Tensor b = (conv->bias.to(torch::kDouble) - bn->running_mean.to(torch::kDouble)) * scale +
                            bn->bias.to(torch::kDouble);
    folded.push_back(w.to(torch::kFloat).contiguous());
    folded.push_back(b.to(torch::kFloat).contiguous());
  }
  folded_ = std::move(folded);
  folded_from_ = std::move(from);
  return folded_;
}

torch::Tensor MultitaskCnnImpl::EncodeMap(const torch::Tensor& rgb) {
  if (!UseFolded()) return EncodeMapUnfused(rgb);
  const std::vector<torch::Tensor> wb = FoldedWeights();
  const int64_t pad = config_.padded ? config_.kernel / 2 : 0;
  torch::Tensor x = rgb;
  for (size_t i = 0; i < wb.size(); i += 2)
    x = PoolRelu(torch::conv2d(x, wb[i], wb[i + 1], /*stride=*/1, pad));
  return x;
}

torch::Tensor MultitaskCnnImpl::Encode(const torch::Tensor& rgb) {
  return EncodeMap(rgb).flatten(1);
}

CnnOutputs MultitaskCnnImpl::Forward(const torch::Tensor& rgb) {
  namespace F = torch::nn::functional;
  auto up = [](const torch::Tensor& t, const torch::Tensor& like) {
    return F::interpolate(t, F::InterpolateFuncOptions()
                                 .size(std::vector<int64_t>{like.size(2), like.size(3)})
                                 .mode(torch::kBilinear)
                                 .align_corners(false));
  };
  CnnOutputs out;
  if (config_.decoder != "eqa") {
    const torch::Tensor h = decoder_->forward(EncodeMap(rgb));
    out.seg_logits = up(seg_head_->forward(h), rgb);
    out.depth = torch::sigmoid(up(depth_head_->forward(h), rgb));
    out.rgb = torch::sigmoid(up(rgb_head_->forward(h), rgb));
    return out;
  }
  // EQA: score = up(head(classifier(block 4)), block 3) + skip3(block 3),
  // then up(score, block 2) + skip2(block 2), then up to the input.
  const std::vector<torch::Tensor> b = EncoderBlocks(rgb);
  const torch::Tensor h = decoder_->forward(b[3]);
  torch::nn::Conv2d* heads[3] = {&seg_head_, &depth_head_, &rgb_head_};
  torch::Tensor score[3];
  for (int k = 0; k < 3; ++k) {
    torch::Tensor s = up((*heads[k])->forward(h), b[2]) + skip3_[k]->forward(b[2]);
    s = up(s, b[1]) + skip2_[k]->forward(b[1]);
    score[k] = up(s, rgb);
  }
  out.seg_logits = score[0];
  out.depth = torch::sigmoid(score[1]);
  out.rgb = torch::sigmoid(score[2]);
  return out;
}

}  // namespace nmc::nn
