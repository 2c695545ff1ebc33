// Training frames for the perception CNN: poses along expert paths and
// random free poses in the houses of one split, rendered on demand (the
// renderer is faster than the CNN, so nothing is stored).
#ifndef NMC_TRAIN_FRAMES_H_
#define NMC_TRAIN_FRAMES_H_

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "nmc/core/rng.h"
#include "nmc/core/thread_pool.h"
#include "nmc/env/env.h"
#include "nmc/eqa/dataset.h"

namespace nmc::train {

// A batch of rendered frames: network inputs and targets.
struct FrameBatch {
  torch::Tensor rgb;       // [B, 3, S, S] float in [0, 1]
  torch::Tensor depth;     // [B, 1, S, S] float: depth / max_depth_m, clipped to 1
  torch::Tensor semantic;  // [B, S, S] int64 classes
};

class FrameSampler {
 public:
  // Uses the houses of `split`; `path_share` of the poses come from expert
  // paths, the rest are random free poses with random headings.
  FrameSampler(const eqa::Dataset& data, eqa::Split split, int image_size,
               double path_share, float max_depth_m, ThreadPool* pool);

  // Batch number `index` of size `n`: the same index always gives the same
  // frames (so a resumed run sees what an uninterrupted one would).
  // With [begin, end) only those frames of it are rendered (a rank's share
  // in a group; the batch holds end - begin frames).
  FrameBatch Batch(uint64_t seed, int64_t index, int n, int begin = 0, int end = -1) const;
  int num_worlds() const { return static_cast<int>(worlds_.size()); }

 private:
  struct Sample {
    int world;
    sim::Pose pose;
  };
  Sample Draw(Rng* rng) const;

  std::vector<std::unique_ptr<env::HouseWorld>> worlds_;
  std::vector<std::vector<sim::Pose>> path_poses_;  // per world
  int image_size_;
  double path_share_;
  float max_depth_m_;
  ThreadPool* pool_;
};

}  // namespace nmc::train

#endif  // NMC_TRAIN_FRAMES_H_
