// Pretraining the multitask CNN (segmentation + depth + RGB
// reconstruction) on rendered frames of the training houses.
#ifndef NMC_TRAIN_CNN_TRAIN_H_
#define NMC_TRAIN_CNN_TRAIN_H_

#include <string>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"
#include "nmc/dist/group.h"
#include "nmc/eqa/dataset.h"
#include "nmc/nn/cnn.h"
#include "nmc/train/frames.h"

namespace nmc::train {

struct CnnTrainConfig {
  nn::CnnConfig cnn;            // image_size follows the dataset's agent
  int batch = 32;
  int steps = 2500;
  double lr = 1e-3;             // Adam (EQA)
  double rgb_weight = 10;       // loss = CE + 10 rgb + 10 depth (EQA)
  double depth_weight = 10;
  float max_depth_m = 10;       // depth targets are depth / this, clipped
  double path_share = 0.5;      // frames from expert paths vs random poses
  int checkpoint_every = 200;   // steps
  int eval_every = 500;         // steps
  int eval_batches = 8;         // validation batches of `batch` frames
  int threads = 2;              // LibTorch and rendering threads
  uint64_t seed = 1;
};
const FieldTable<CnnTrainConfig>& CnnTrainConfigFields();
Json CnnTrainConfigToJson(const CnnTrainConfig& c);
CnnTrainConfig CnnTrainConfigFromJson(const JsonReader& r);

struct CnnMetrics {
  double loss = 0;
  double pixel_accuracy = 0;  // segmentation
  double mean_iou = 0;        // over classes present in targets or predictions
  double depth_error_m = 0;   // mean absolute, metres
  double rgb_error = 0;       // mean absolute, [0, 1] units
  Json ToJson() const;
};

// Metrics of `cnn` on batches of `sampler` (eval mode, no gradients).
CnnMetrics EvaluateCnn(nn::MultitaskCnn cnn, const FrameSampler& sampler,
                       const CnnTrainConfig& config, uint64_t seed);

// Trains from scratch, or resumes from `checkpoint_path` when it exists
// and `resume` is set; writes the checkpoint every checkpoint_every steps
// and at the end (kind "cnn"). Returns the final validation metrics. The
// run records its dataset and settings and refuses to resume under others
// (train/run_record.h).
// In a group (docs/distributed.md) each rank renders and runs its share of
// every batch and the gradients are all-reduced; BatchNorm normalises each
// rank's share by its own statistics and the running statistics are
// averaged over the ranks after every step (so a group's CNN is close to,
// not equal to, a single process's); rank 0 writes.
CnnMetrics TrainCnn(const eqa::Dataset& data, const CnnTrainConfig& config,
                    const std::string& checkpoint_path, bool resume,
                    bool progress, dist::Group* group = nullptr);

// Side-by-side PNG rows (input | predicted segmentation | predicted depth |
// reconstruction | true segmentation) for `count` validation frames.
void WriteCnnPredictions(nn::MultitaskCnn cnn, const FrameSampler& sampler,
                         const CnnTrainConfig& config, int count,
                         const std::string& png_path);

}  // namespace nmc::train

#endif  // NMC_TRAIN_CNN_TRAIN_H_
