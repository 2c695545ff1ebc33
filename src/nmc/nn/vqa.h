// EQA's question encoder and VQA model: an LSTM over the question, a
// learned attention over the last five frames' image features, and an MLP
// over their product that scores every answer.
#ifndef NMC_NN_VQA_H_
#define NMC_NN_VQA_H_

#include <torch/torch.h>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"

namespace nmc::nn {

// Bounds on model sizes read from configs and checkpoints, so that a
// damaged or hostile header cannot ask for terabytes: widths (hidden,
// embedding, image feature sizes) and vocabulary / answer counts.
inline constexpr int kMaxWidth = 16384;
inline constexpr int kMaxVocab = 1 << 20;

struct QuestionEncoderConfig {
  int vocab_size = 100;
  int embed_dim = 64;
  int hidden = 64;
  int layers = 2;
};

// Embedding -> LSTM; the output is the hidden state at each question's last
// real token (ids padded with 0 = <NULL> after it).
class QuestionEncoderImpl : public torch::nn::Module {
 public:
  explicit QuestionEncoderImpl(const QuestionEncoderConfig& c);
  // tokens: [B, T] int64; lengths: [B] int64 (>= 1). Returns [B, hidden].
  torch::Tensor Forward(const torch::Tensor& tokens, const torch::Tensor& lengths);

 private:
  torch::nn::Embedding embed_{nullptr};
  torch::nn::LSTM lstm_{nullptr};
};
TORCH_MODULE(QuestionEncoder);

struct VqaConfig {
  QuestionEncoderConfig question;
  int64_t image_dim = 512;  // CNN feature size
  int frames = 5;           // EQA: the last five frames
  int hidden = 64;
  int num_answers = 30;
  double dropout = 0.5;
  // EQA's transforms: question and image each through Linear + dropout
  // before the attention, dropout after its tanh, and dropout on the answer
  // MLP's input. Off in checkpoints without the field.
  bool question_transforms = false;
  // The learned question-only baseline: the frames are replaced by zeros,
  // in training and when answering, so the answer depends on the question
  // alone (the same model otherwise). Off in checkpoints without the field.
  bool question_only = false;
};
const FieldTable<QuestionEncoderConfig>& QuestionEncoderConfigFields();
const FieldTable<VqaConfig>& VqaConfigFields();
Json VqaConfigToJson(const VqaConfig& c);
VqaConfig VqaConfigFromJson(const JsonReader& r);

struct VqaOutputs {
  torch::Tensor logits;     // [B, answers]
  torch::Tensor attention;  // [B, frames], rows sum to one
};

class VqaModelImpl : public torch::nn::Module {
 public:
  explicit VqaModelImpl(const VqaConfig& c);
  // features: [B, frames, image_dim]; tokens/lengths as QuestionEncoder.
  VqaOutputs Forward(const torch::Tensor& features, const torch::Tensor& tokens,
                     const torch::Tensor& lengths);
  const VqaConfig& config() const { return config_; }

 private:
  VqaConfig config_;
  QuestionEncoder question_{nullptr};
  torch::nn::Linear image_fc_{nullptr}, attend_{nullptr}, hidden_fc_{nullptr}, out_fc_{nullptr};
  torch::nn::Dropout image_drop_{nullptr}, hidden_drop_{nullptr};
  torch::nn::Linear question_tr_{nullptr}, image_tr_{nullptr};  // question_transforms
};
TORCH_MODULE(VqaModel);

}  // namespace nmc::nn

#endif  // NMC_NN_VQA_H_
