// Training and evaluating the VQA model on the last five frames of expert
// paths (ground-truth navigation), and answering a typed question.
#ifndef NMC_TRAIN_VQA_TRAIN_H_
#define NMC_TRAIN_VQA_TRAIN_H_

#include <map>
#include <string>
#include <vector>

#include "nmc/eqa/dataset.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/vqa.h"
#include "nmc/train/features.h"

namespace nmc::train {

struct VqaTrainConfig {
  int epochs = 60;
  int batch = 64;
  double lr = 3e-4;        // Adam (EQA)
  int frames = 5;          // the last five frames before answering
  int threads = 2;
  int checkpoint_every = 5;  // epochs
  uint64_t seed = 1;
  bool question_transforms = false;  // nn::VqaConfig::question_transforms (EQA's)
};
Json VqaTrainConfigToJson(const VqaTrainConfig& c);
VqaTrainConfig VqaTrainConfigFromJson(const JsonReader& r);

// Tensors for a set of questions: features of their frames, padded tokens.
struct VqaExamples {
  torch::Tensor features;  // [N, frames, F]
  torch::Tensor tokens;    // [N, T] int64, <NULL>-padded
  torch::Tensor lengths;   // [N] int64
  torch::Tensor answers;   // [N] int64 (answer ids)
  std::vector<eqa::QuestionType> types;
  int size() const { return static_cast<int>(answers.size(0)); }
};

// Encodes `text` with `vocab` into a [1, T] token row (and its length);
// unknown words are appended to `unknown`.
void EncodeQuestion(const eqa::Vocabulary& vocab, const std::string& text,
                    torch::Tensor* tokens, torch::Tensor* lengths,
                    std::vector<std::string>* unknown = nullptr);

// Encodes several questions into <NULL>-padded [N, T] tokens and [N]
// lengths (T >= 1).
void EncodeQuestions(const eqa::Vocabulary& vocab, const std::vector<std::string>& texts,
                     torch::Tensor* tokens, torch::Tensor* lengths);

// Examples of the questions of `split`, with the last `frames` poses of
// each expert path encoded by `features`.
VqaExamples MakeVqaExamples(const eqa::Dataset& data, eqa::Split split,
                            int frames, FeatureExtractor* features,
                            const std::vector<std::unique_ptr<env::HouseWorld>>& worlds);

struct VqaScores {
  double accuracy = 0;
  double mrr = 0;  // mean reciprocal rank of the true answer
  int count = 0;
};
struct VqaReport {
  VqaScores overall;
  std::map<std::string, VqaScores> per_type;
  Json ToJson() const;
};
VqaReport EvaluateVqa(nn::VqaModel model, const VqaExamples& ex);

// A VQA checkpoint holds the model and the vocabulary and answers it reads.
struct VqaBundle {
  nn::VqaModel model{nullptr};
  eqa::Vocabulary vocab;
  eqa::AnswerSet answers;
};
VqaBundle LoadVqa(const std::string& checkpoint_path);

// Trains on train, keeps the epoch with the best val accuracy in the
// checkpoint (kind "vqa"); resumes from a periodic checkpoint when `resume`.
VqaReport TrainVqa(const eqa::Dataset& data, nn::MultitaskCnn cnn,
                   const VqaTrainConfig& config, const std::string& checkpoint_path,
                   bool resume, bool progress);

// One House world per dataset house (index as data.houses), at the CNN's
// image size.
std::vector<std::unique_ptr<env::HouseWorld>> MakeWorlds(const eqa::Dataset& data,
                                                         int image_size);
// The world of each house name in `worlds`.
std::map<std::string, const env::HouseWorld*> WorldsByName(
    const std::vector<std::unique_ptr<env::HouseWorld>>& worlds);

}  // namespace nmc::train

#endif  // NMC_TRAIN_VQA_TRAIN_H_
