// Hierarchical behaviour cloning (paper eq. 2a, 2b) of NMC's master and
// sub-policies on the lifted expert trajectories, and of PACMAN on the flat
// expert actions split into planner and controller decisions.
#ifndef NMC_TRAIN_BC_H_
#define NMC_TRAIN_BC_H_

#include <string>
#include <vector>

#include "nmc/eqa/dataset.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/policy.h"
#include "nmc/agent/decompose.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/core/settings.h"
#include "nmc/env/worlds.h"
#include "nmc/dist/group.h"

namespace nmc::train {

// The model behaviour cloning trains: a policy kind (agent/models.h).
using BcModel = agent::PolicyKind;

struct BcConfig {
  nn::PolicyConfig policy;    // image_dim and vocab sizes follow the data
  int epochs = 15;            // small preset: val loss bottoms out near 13
  int batch = 32;             // sequences per batch (EQA's PACMAN: 20)
  double lr = 1e-3;
  std::string optimizer = "adam";  // "adam" | "adamax" (nn/adamax.h; EQA's PACMAN)
  double grad_clip = 5.0;     // global gradient-norm clip; 0: none
  int threads = 2;            // LibTorch and rendering threads
  int checkpoint_every = 1;   // epochs
  uint64_t seed = 1;
  // Master: extra decision points inside each plan step (labelled with the
  // step's own subgoal; agent::MasterMidStepSequences) for the previous-step
  // warm start (the default protocol; docs/evaluation.md); 0: boundaries
  // only, as the paper.
  int master_mid_step_points = 2;
  // Mid-step points as one-step branches of their boundary sequence (the
  // same decisions from the same states, without replaying the context;
  // opt-in: dropout then shares the context's draw across the branches).
  bool master_mid_step_branch = false;
};
const FieldTable<BcConfig>& BcConfigFields();
// BcConfig's defaults for `model` on `policy` (nn::PolicyPreset), from the
// small-preset ablation (docs/training.md, "Model choices from the
// ablation"): EQA's batch (20) and question transform for PACMAN, EQA's
// image dropout (0.5) for the master; not for the sub-policies or PACMAN,
// where it did not help.
BcConfig BcModelDefaults(agent::PolicyKind model, const nn::PolicyConfig& policy);
Json BcConfigToJson(const BcConfig& c);

// `policy` with the sizes that follow the data: the CNN's feature size and
// the dataset's vocabulary (every policy BC or RL builds).
nn::PolicyConfig SizedForData(nn::PolicyConfig policy, const eqa::Dataset& data,
                              const nn::MultitaskCnn& cnn);
BcConfig BcConfigFromJson(const JsonReader& r);

// Image features of every pose of every expert path of a split.
struct PathFeatures {
  std::vector<const eqa::QuestionRecord*> records;
  torch::Tensor features;       // [total poses, F]
  std::vector<int64_t> offset;  // first row of each record's path
  torch::Tensor tokens;         // [records, L] int64, <NULL>-padded
  torch::Tensor lengths;        // [records] int64
};
// states[b[i], t[i]] for each i ([B, T, H] -> [N, H]): one index_select on
// the flattened states. Advanced indexing (states.index({b, t})) gives the
// same values, but its backward adds the gradients of repeated rows with
// atomic float adds across threads, in an order that follows thread
// timing; PACMAN's controller decisions share their planner states, so its
// BC at threads=2 gave other weights when other processes loaded the
// cores. index_select's backward adds them in index order.
torch::Tensor StatesAt(const torch::Tensor& states, const torch::Tensor& b, const torch::Tensor& t);

// In a group each rank renders and encodes its share of the poses and every
// rank gets all of them.
PathFeatures ComputePathFeatures(const eqa::Dataset& data, eqa::Split split,
                                 agent::FeatureExtractor* features, const env::Worlds& worlds,
                                 dist::Group* group = nullptr);

struct BcScores {
  double loss = 0;      // mean cross-entropy per decision
  double accuracy = 0;  // argmax == expert, per decision
  int64_t decisions = 0;
};
struct BcReport {
  int epochs = 0;
  BcScores train, val;
  std::vector<BcScores> val_per_task;  // sub-policies: per task
  double decisions_per_s = 0;          // training throughput
  double seconds = 0;                  // training wall time (this run), with val passes
  double feature_seconds = 0;          // rendering + encoding every path pose first
  Json config;                         // the BcConfig used (sizes from the data)
  int64_t updates = 0;                 // in a group only: optimizer steps of this run
  int world_size = 0;                  // in a group only: its ranks (each batch split over them)
  Json ToJson() const;
};

// Scores of `module` (a MasterPolicy, SubPolicies or Pacman as `model`
// says) on `sequences` of `pf`, in eval mode.
BcReport EvaluateBc(BcModel model, torch::nn::Module& module, const PathFeatures& pf,
                    const std::vector<agent::DecisionSequence>& sequences);

// All sequences of `model` over the records of `pf`; the master's include
// `mid_step_points` mid-step decisions per plan step, drawn from `seed`.
// With `branch`, the mid-step decisions are branches of their question's
// boundary sequence (DecisionSequence::branch_step) instead of sequences of
// their own.
std::vector<agent::DecisionSequence> BcSequences(BcModel model, const PathFeatures& pf,
                                                 const nn::PolicyConfig& policy,
                                                 int mid_step_points = 0, uint64_t seed = 1,
                                                 bool branch = false);

// One epoch of `module` (a `model`) on `seqs` of `pf`: batches of
// cfg.batch sequences (one task each for sub-policies) shuffled from
// (cfg.seed, epoch), one optimizer step each. In a group each rank takes
// its share of every batch. Returns the epoch's mean loss and accuracy;
// counts the steps in *updates when given.
BcScores BcEpoch(BcModel model, torch::nn::Module& module, torch::optim::Optimizer* opt,
                 const PathFeatures& pf, const std::vector<agent::DecisionSequence>& seqs,
                 const BcConfig& cfg, int epoch, dist::Group* group = nullptr,
                 int64_t* updates = nullptr);

// Trains `model` on the train split, keeps the epoch with the lowest val
// loss in `checkpoint_path` (kind = BcModelName) and resumable state in
// `<checkpoint_path>.last` every checkpoint_every epochs. The run records
// its inputs (the dataset; `cnn_path`, when given, by checksum) and
// settings, and refuses to resume under others (train/run_record.h).
BcReport TrainBc(const eqa::Dataset& data, nn::MultitaskCnn cnn, BcModel model,
                 const BcConfig& config, const std::string& checkpoint_path, bool resume,
                 bool progress, const std::string& cnn_path = "", dist::Group* group = nullptr);

}  // namespace nmc::train

#endif  // NMC_TRAIN_BC_H_
