// Training and evaluating the VQA model on the last five frames of expert
// paths (ground-truth navigation), and answering a typed question.
#ifndef NMC_TRAIN_VQA_TRAIN_H_
#define NMC_TRAIN_VQA_TRAIN_H_

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "nmc/eqa/dataset.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/vqa.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/core/settings.h"
#include "nmc/dist/group.h"
#include "nmc/env/worlds.h"
#include "nmc/task/trace.h"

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
  bool question_only = false;        // nn::VqaConfig::question_only (the learned baseline)
  // > 0: the last this many train houses (in the dataset's order) are held
  // out of training and pick the best epoch instead of the val split, so
  // that val stays unseen for the selection of a table's best row; agent
  // traces must then come from the train split only. 0: val (EQA's).
  int held_out_train_houses = 0;
};
const FieldTable<VqaTrainConfig>& VqaTrainConfigFields();
Json VqaTrainConfigToJson(const VqaTrainConfig& c);
VqaTrainConfig VqaTrainConfigFromJson(const JsonReader& r);

// Tensors for a set of questions: features of their frames, padded tokens.
struct VqaExamples {
  torch::Tensor features;  // [N, frames, F]
  torch::Tensor tokens;    // [N, T] int64, <NULL>-padded
  torch::Tensor lengths;   // [N] int64
  torch::Tensor answers;   // [N] int64 (answer ids)
  std::vector<eqa::QuestionType> types;
  std::vector<std::string> houses;  // each example's house
  int size() const { return answers.defined() ? static_cast<int>(answers.size(0)) : 0; }
};

// Examples of the questions of `split`, with the last `frames` poses of
// each expert path encoded by `features` (in a group each rank encodes its
// share of the frames and every rank gets all of them). Questions and
// answers are encoded with `words` (a model's own, to evaluate it on
// another dataset; agent::CheckWords first), the dataset's when null.
VqaExamples MakeVqaExamples(const eqa::Dataset& data, eqa::Split split,
                            int frames, agent::FeatureExtractor* features,
                            const env::Worlds& worlds,
                            dist::Group* group = nullptr,
                            const agent::VqaBundle* words = nullptr);

// Agent-view examples (beyond the paper; docs/training.md, "Answering from
// the agent's own view"): the frames the VQA model saw at the end of
// agents' own episodes (Trace::answer_poses, the last `frames`, the first
// repeated when there are fewer), labelled with the question's true
// answer, for the traces whose question is in `split`. `source` names the
// traces in errors (a trace of a question not in the dataset, one without
// answer frames).
VqaExamples AgentViewExamples(const eqa::Dataset& data, const std::vector<task::Trace>& traces,
                              eqa::Split split, int frames, agent::FeatureExtractor* features,
                              const env::Worlds& worlds, const std::string& source);
// The examples `rows` of `ex`, in that order.
VqaExamples SubsetExamples(const VqaExamples& ex, const std::vector<int64_t>& rows);
// a's examples followed by b's (same frames and feature size).
VqaExamples ConcatExamples(const VqaExamples& a, const VqaExamples& b);
// The last `n` train houses of `data` in its order (none for n = 0); n
// that would leave no train house throws InputError naming
// held_out_train_houses.
std::set<std::string> HeldOutTrainHouses(const eqa::Dataset& data, int n);
// `ex` split into the examples outside `houses` and those inside.
std::pair<VqaExamples, VqaExamples> PartitionByHouse(const VqaExamples& ex, const std::set<std::string>& houses);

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

// Trains on train, keeps the epoch with the best val accuracy in the
// checkpoint (kind "vqa"); resumes from a periodic checkpoint when `resume`.
// What a VQA run records of its inputs (train/run_record.h): the dataset,
// `cnn_path` and each of `agent_traces` by checksum, as "cnn" and
// "agent_traces_<i>", and with traces `agent_view_ratio`.
Json VqaInputs(const std::string& dataset_checksum, const std::string& cnn_path,
               const std::vector<std::string>& agent_traces, double agent_view_ratio);

// `agent_traces` (trace files of `eval eqa` on the train and val splits)
// add agent-view examples to train and to val (the kept epoch is then the
// best over both); a trace of a test question is refused, naming its file.
// `agent_view_ratio` > 0 keeps at most that many agent-view examples per
// expert example in each split (a draw from config.seed).
// The run records its inputs (the dataset; `cnn_path`, when given, by
// checksum) and settings, and refuses to resume under others
// (train/run_record.h).
VqaReport TrainVqa(const eqa::Dataset& data, nn::MultitaskCnn cnn,
                   const VqaTrainConfig& config, const std::string& checkpoint_path,
                   bool resume, bool progress, const std::string& cnn_path = "",
                   dist::Group* group = nullptr,
                   const std::vector<std::string>& agent_traces = {},
                   double agent_view_ratio = 0);

}  // namespace nmc::train

#endif  // NMC_TRAIN_VQA_TRAIN_H_
