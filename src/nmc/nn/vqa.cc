#include "nmc/nn/vqa.h"

#include "nmc/core/check.h"

namespace nmc::nn {

QuestionEncoderImpl::QuestionEncoderImpl(const QuestionEncoderConfig& c) {
  embed_ = register_module("embed", torch::nn::Embedding(c.vocab_size, c.embed_dim));
  lstm_ = register_module(
      "lstm", torch::nn::LSTM(torch::nn::LSTMOptions(c.embed_dim, c.hidden)
                                  .num_layers(c.layers)
                                  .batch_first(true)));
}

torch::Tensor QuestionEncoderImpl::Forward(const torch::Tensor& tokens,
                                           const torch::Tensor& lengths) {
  const torch::Tensor out = std::get<0>(lstm_->forward(embed_->forward(tokens)));
  // Gather the output at position length - 1 of each row.
  const torch::Tensor idx =
      (lengths - 1).clamp_min(0).view({-1, 1, 1}).expand({out.size(0), 1, out.size(2)});
  return out.gather(1, idx).squeeze(1);
}

const FieldTable<VqaConfig>& VqaConfigFields() {
  using C = VqaConfig;
  static const FieldTable<C> t =
      FieldTable<C>("VqaConfig", "VQA model setting")
          .IntAt("vocab_size", [](C& c) -> int& { return c.question.vocab_size; }, 1, kMaxVocab,
                 "words (follows the dataset)")
          .Required()
          .IntAt("embed_dim", [](C& c) -> int& { return c.question.embed_dim; }, 1, kMaxWidth,
                 "word embedding size")
          .Required()
          .IntAt("question_hidden", [](C& c) -> int& { return c.question.hidden; }, 1, kMaxWidth,
                 "question LSTM hidden size (= hidden)")
          .Required()
          .IntAt("question_layers", [](C& c) -> int& { return c.question.layers; }, 1, 8,
                 "question LSTM layers")
          .Required()
          .Int("image_dim", &C::image_dim, 1, kMaxWidth, "CNN feature size")
          .Required()
          .Int("frames", &C::frames, 1, 64, "frames before answering (EQA: 5)")
          .Required()
          .Int("hidden", &C::hidden, 1, kMaxWidth, "attention and answer MLP size")
          .Required()
          .Int("num_answers", &C::num_answers, 1, kMaxVocab, "answers (follows the dataset)")
          .Required()
          .Real("dropout", &C::dropout, Range::ClosedOpen(0, 1), "dropout on the image and MLP")
          .Required()
          .Bool("question_transforms", &C::question_transforms,
                "EQA's question and image transforms (off in older checkpoints)")
          .Bool("question_only", &C::question_only,
                "the learned question-only baseline: frames replaced by zeros (off in older checkpoints)")
          // A checkpoint's config holds the VQA's vocabulary and answers too.
          .Ignore("vocab")
          .Ignore("answers")
          .Check([](const C& c, const FieldTable<C>::FailFn& fail) {
            if (c.question.hidden != c.hidden)
              fail("hidden", "must equal question_hidden (the answer MLP multiplies them)");
          });
  return t;
}
Json VqaConfigToJson(const VqaConfig& c) { return VqaConfigFields().ToJson(c); }
VqaConfig VqaConfigFromJson(const JsonReader& r) { return VqaConfigFields().FromJson(r); }

VqaModelImpl::VqaModelImpl(const VqaConfig& c) : config_(c) {
  NMC_CHECK(c.question.hidden == c.hidden);
  question_ = register_module("question", QuestionEncoder(c.question));
  image_fc_ = register_module("image_fc", torch::nn::Linear(c.image_dim, c.hidden));
  image_drop_ = register_module("image_drop", torch::nn::Dropout(c.dropout));
  attend_ = register_module("attend", torch::nn::Linear(2 * c.hidden, 1));
  hidden_fc_ = register_module("hidden_fc", torch::nn::Linear(c.hidden, c.hidden));
  hidden_drop_ = register_module("hidden_drop", torch::nn::Dropout(c.dropout));
  out_fc_ = register_module("out_fc", torch::nn::Linear(c.hidden, c.num_answers));
  if (c.question_transforms) {
    question_tr_ = register_module("question_tr", torch::nn::Linear(c.hidden, c.hidden));
    image_tr_ = register_module("image_tr", torch::nn::Linear(c.hidden, c.hidden));
  }
}

VqaOutputs VqaModelImpl::Forward(const torch::Tensor& features,
                                 const torch::Tensor& tokens,
                                 const torch::Tensor& lengths) {
  const torch::Tensor q = question_->Forward(tokens, lengths);            // [B, H]
  const torch::Tensor seen = config_.question_only ? torch::zeros_like(features) : features;
  const torch::Tensor img = image_drop_->forward(torch::relu(image_fc_->forward(seen)));  // [B, K, H]
  const bool tr = config_.question_transforms;
  const double p = config_.dropout;
  const bool training = is_training();
  // EQA: the attention reads the transformed question and frames; the
  // answer MLP the untransformed ones.
  const torch::Tensor qa = tr ? torch::dropout(question_tr_->forward(q), p, training) : q;
  const torch::Tensor ia = tr ? torch::dropout(image_tr_->forward(img), p, training) : img;
  torch::Tensor joint = torch::tanh(torch::cat({qa.unsqueeze(1).expand_as(ia), ia}, 2));
  if (tr) joint = torch::dropout(joint, p, training);
  const torch::Tensor scores = attend_->forward(joint).squeeze(2);
  VqaOutputs out;
  out.attention = torch::softmax(scores, 1);                              // [B, K]
  const torch::Tensor attended = (out.attention.unsqueeze(2) * img).sum(1);  // [B, H]
  torch::Tensor mul = q * attended;
  if (tr) mul = torch::dropout(mul, p, training);
  const torch::Tensor h = hidden_drop_->forward(torch::relu(hidden_fc_->forward(mul)));
  out.logits = out_fc_->forward(h);
  return out;
}

}  // namespace nmc::nn
