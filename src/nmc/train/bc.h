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
#include "nmc/train/features.h"

namespace nmc::train {

enum class BcModel : int { kMaster = 0, kSubPolicies, kPacman };
const char* BcModelName(BcModel m);  // "master", "subpolicies", "pacman"
// Throws InputError naming `field` if `name` is not a BcModelName.
BcModel ParseBcModel(const std::string& name, const std::string& field);

// The sub-policy task (0 exit-room, 1 find-room, 2 find-object) and
// argument index a subgoal id runs as. Requires a subgoal other than answer.
void SubgoalTaskArgument(int subgoal, int* task, int* argument);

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
};
Json BcConfigToJson(const BcConfig& c);

// `policy` with the sizes that follow the data: the CNN's feature size and
// the dataset's vocabulary (every policy BC or RL builds).
nn::PolicyConfig SizedForData(nn::PolicyConfig policy, const eqa::Dataset& data,
                              const nn::MultitaskCnn& cnn);
BcConfig BcConfigFromJson(const JsonReader& r);

// PACMAN's view of a flat action sequence (ending in stop): the planner
// decides at plan_pose[i] (pose index) to take plan_action[i]; after each
// step of a repeat the controller decides at ctrl_pose[j] whether to
// continue ctrl_action[j] (the planner decision ctrl_parent[j] chose it):
// ctrl_target[j] is kControllerContinue or kControllerStop. A planner
// action is taken at most max_repeats times in a row; after the last
// allowed repeat control returns to the planner without a controller call.
struct PacmanDecisions {
  std::vector<int> plan_pose, plan_action;
  std::vector<int> ctrl_pose, ctrl_action, ctrl_parent, ctrl_target;
};
PacmanDecisions SplitPacman(const std::vector<int>& actions, int max_repeats);

// One behaviour-cloning sequence: the image (a pose index on the question's
// expert path) and the previous choice at each decision, and the expert's
// choice. Sub-policy sequences carry their task and argument; PACMAN
// sequences carry the controller decisions too.
struct BcSequence {
  int record = 0;  // index into the split's records
  int task = 0, argument = 0;
  std::vector<int> poses, prev, targets;
  PacmanDecisions pacman;
};
// Master: one decision per plan step at the step's start pose (answer at
// the last pose); prev is the previous subgoal (kStartSubgoal first).
BcSequence MasterSequence(const eqa::QuestionRecord& r, int record);
// Sub-policies: one sequence per plan step other than answer, its actions
// ending in stop; prev is the previous action (kStartAction first).
std::vector<BcSequence> SubPolicySequences(const eqa::QuestionRecord& r, int record);
// PACMAN: the planner decisions as poses/prev/targets and the controller's
// in `pacman`.
BcSequence PacmanSequence(const eqa::QuestionRecord& r, int record, int max_repeats);

// Image features of every pose of every expert path of a split.
struct PathFeatures {
  std::vector<const eqa::QuestionRecord*> records;
  torch::Tensor features;       // [total poses, F]
  std::vector<int64_t> offset;  // first row of each record's path
  torch::Tensor tokens;         // [records, L] int64, <NULL>-padded
  torch::Tensor lengths;        // [records] int64
};
PathFeatures ComputePathFeatures(const eqa::Dataset& data, eqa::Split split,
                                 FeatureExtractor* features,
                                 const std::vector<std::unique_ptr<env::HouseWorld>>& worlds);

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
  Json ToJson() const;
};

// Scores of `module` (a MasterPolicy, SubPolicies or Pacman as `model`
// says) on `sequences` of `pf`, in eval mode.
BcReport EvaluateBc(BcModel model, torch::nn::Module& module, const PathFeatures& pf,
                    const std::vector<BcSequence>& sequences);

// All sequences of `model` over the records of `pf`.
std::vector<BcSequence> BcSequences(BcModel model, const PathFeatures& pf,
                                    const nn::PolicyConfig& policy);

// Trains `model` on the train split, keeps the epoch with the lowest val
// loss in `checkpoint_path` (kind = BcModelName) and resumable state in
// `<checkpoint_path>.last` every checkpoint_every epochs.
BcReport TrainBc(const eqa::Dataset& data, nn::MultitaskCnn cnn, BcModel model,
                 const BcConfig& config, const std::string& checkpoint_path, bool resume,
                 bool progress);

// Trained policies with the vocabulary their question encoders read.
struct PolicyBundle {
  nn::MasterPolicy master{nullptr};
  nn::SubPolicies subpolicies{nullptr};
  nn::Pacman pacman{nullptr};
  eqa::Vocabulary vocab;
};
// Loads a checkpoint of `model` into `bundle` (eval mode); the kind and
// every tensor are checked. Returns the loaded module.
torch::nn::Module* LoadPolicy(const std::string& path, BcModel model, PolicyBundle* bundle);

}  // namespace nmc::train

#endif  // NMC_TRAIN_BC_H_
