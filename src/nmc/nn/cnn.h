// EQA's multitask perception CNN: a four-block convolutional encoder whose
// flattened output is the image feature, and decoder heads for semantic
// segmentation, depth and RGB reconstruction used only while pretraining.
// Two decoders: "small" (two 3x3 convolutions on the last block, 1x1 heads,
// one bilinear upsample) and "eqa" (EQA's: a classifier block of two
// 512-channel convolutions with BatchNorm and Dropout2d, 1x1 heads, and
// skip scores from the second and third blocks added while upsampling).
#ifndef NMC_NN_CNN_H_
#define NMC_NN_CNN_H_

#include <torch/torch.h>

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"

namespace nmc::nn {

struct CnnConfig {
  int image_size = 64;       // square input side (pixels)
  int num_classes = 54;      // semantic classes (sim/types.h: 4 + 50 objects)
  int kernel = 5;            // EQA: 5x5 convolutions
  // EQA's convolutions are unpadded (224 -> 10x10 after four blocks), which
  // leaves nothing at 64x64; with `padded` each block halves the side
  // (64 -> 4x4, 224 -> 14x14) and keeps EQA's four-block shape.
  bool padded = true;
  std::vector<int64_t> channels = {8, 16, 32, 32};
  // "small" or "eqa" (see above); checkpoints without the field are "small".
  std::string decoder = "small";
  int decoder_channels = 512;  // "eqa": the classifier block's width (EQA: 512)
};
const FieldTable<CnnConfig>& CnnConfigFields();
Json CnnConfigToJson(const CnnConfig& c);
CnnConfig CnnConfigFromJson(const JsonReader& r);

// Side of the encoder's output map for `config`; throws InputError if the
// input is too small for four blocks.
int EncoderSide(const CnnConfig& config);
// Floating-point operations of one frame through the encoder's
// convolutions (two per multiply-add; BatchNorm, ReLU and pooling, which
// the folded path does in one cheap pass, are left out).
int64_t EncoderFlopsPerFrame(const CnnConfig& config);

struct CnnOutputs {
  torch::Tensor seg_logits;  // [B, classes, S, S]
  torch::Tensor depth;       // [B, 1, S, S] in (0, 1): depth / max_depth_m
  torch::Tensor rgb;         // [B, 3, S, S] in (0, 1)
};

class MultitaskCnnImpl : public torch::nn::Module {
 public:
  explicit MultitaskCnnImpl(const CnnConfig& config);
  // rgb: [B, 3, S, S] floats in [0, 1]. Returns [B, feature_dim()].
  // In eval mode with gradients off (NoGradGuard or InferenceMode) this
  // runs the folded encoder (see EncodeMap); otherwise the modules as built.
  torch::Tensor Encode(const torch::Tensor& rgb);
  // The encoder's feature map, [B, C, s, s]. In eval mode with gradients
  // off it runs a frozen inference copy of the encoder: each BatchNorm
  // folded into its convolution's weight and bias, and max-pool and ReLU
  // in one pass (they commute). It equals EncodeMapUnfused up to float
  // rounding (the tests hold it to 1e-4). The copy is rebuilt when an
  // encoder tensor has changed since (a step, a load), so it never goes
  // stale. Thread safe for concurrent callers in eval mode.
  torch::Tensor EncodeMap(const torch::Tensor& rgb);
  // The encoder's modules as built (convolution, BatchNorm, ReLU,
  // max-pool) in the current mode: the reference for the folded path.
  torch::Tensor EncodeMapUnfused(const torch::Tensor& rgb);
  CnnOutputs Forward(const torch::Tensor& rgb);
  int64_t feature_dim() const { return feature_dim_; }
  const CnnConfig& config() const { return config_; }

 private:
  // True iff EncodeMap may take the folded path (eval mode, no autograd).
  bool UseFolded() const;
  // The folded [weight, bias] pairs, rebuilt if an encoder tensor changed.
  std::vector<torch::Tensor> FoldedWeights();

  CnnConfig config_;
  int64_t feature_dim_ = 0;
  torch::nn::Sequential encoder_{nullptr};
  // The encoder's four block outputs, [B, C_i, s_i, s_i] (unfused).
  std::vector<torch::Tensor> EncoderBlocks(const torch::Tensor& rgb);

  torch::nn::Conv2d seg_head_{nullptr}, depth_head_{nullptr}, rgb_head_{nullptr};
  torch::nn::Sequential decoder_{nullptr};
  // "eqa": 1x1 score convolutions on blocks 2 and 3, per head
  // (segmentation, depth, RGB).
  torch::nn::Conv2d skip2_[3] = {nullptr, nullptr, nullptr};
  torch::nn::Conv2d skip3_[3] = {nullptr, nullptr, nullptr};
  // The folded encoder: weight and bias per block, and the (storage,
  // version) of every encoder tensor they were computed from.
  std::mutex folded_mu_;
  std::vector<torch::Tensor> folded_;
  std::vector<std::pair<const void*, int64_t>> folded_from_;
};
TORCH_MODULE(MultitaskCnn);

}  // namespace nmc::nn

#endif  // NMC_NN_CNN_H_
