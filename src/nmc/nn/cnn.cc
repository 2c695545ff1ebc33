#include "nmc/nn/cnn.h"

namespace nmc::nn {

Json CnnConfigToJson(const CnnConfig& c) {
  return {{"image_size", c.image_size},
          {"num_classes", c.num_classes},
          {"kernel", c.kernel},
          {"padded", c.padded},
          {"channels", c.channels}};
}

CnnConfig CnnConfigFromJson(const JsonReader& r) {
  CnnConfig c;
  c.image_size = static_cast<int>(r.Int("image_size"));
  c.num_classes = static_cast<int>(r.Int("num_classes"));
  c.kernel = static_cast<int>(r.Int("kernel"));
  c.padded = r.Bool("padded");
  const JsonReader ch = r.Field("channels");
  c.channels.clear();
  for (size_t i = 0; i < ch.ArraySize(); ++i) c.channels.push_back(ch.At(i).GetInt());
  if (c.channels.size() != 4) ch.Fail("expected four encoder blocks");
  EncoderSide(c);
  return c;
}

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
  // Decoder: two 3x3 conv layers on the feature map, then 1x1 heads and a
  // bilinear upsample to the input size.
  decoder_ = torch::nn::Sequential(
      torch::nn::Conv2d(torch::nn::Conv2dOptions(in, 32, 3).padding(1)),
      torch::nn::ReLU(),
      torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 32, 3).padding(1)),
      torch::nn::ReLU());
  register_module("decoder", decoder_);
  seg_head_ = register_module("seg_head", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, config.num_classes, 1)));
  depth_head_ = register_module("depth_head", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 1, 1)));
  rgb_head_ = register_module("rgb_head", torch::nn::Conv2d(torch::nn::Conv2dOptions(32, 3, 1)));
}

torch::Tensor MultitaskCnnImpl::EncodeMap(const torch::Tensor& rgb) {
  return encoder_->forward(rgb);
}

torch::Tensor MultitaskCnnImpl::Encode(const torch::Tensor& rgb) {
  return EncodeMap(rgb).flatten(1);
}

CnnOutputs MultitaskCnnImpl::Forward(const torch::Tensor& rgb) {
  const torch::Tensor h = decoder_->forward(EncodeMap(rgb));
  namespace F = torch::nn::functional;
  auto up = [&](const torch::Tensor& t) {
    return F::interpolate(t, F::InterpolateFuncOptions()
                                 .size(std::vector<int64_t>{rgb.size(2), rgb.size(3)})
                                 .mode(torch::kBilinear)
                                 .align_corners(false));
  };
  CnnOutputs out;
  out.seg_logits = up(seg_head_->forward(h));
  out.depth = torch::sigmoid(up(depth_head_->forward(h)));
  out.rgb = torch::sigmoid(up(rgb_head_->forward(h)));
  return out;
}

}  // namespace nmc::nn
