// The feature pipeline: render batches of poses across environments and
// encode them with the frozen CNN in one call, with a cache keyed by pose
// so that a pose seen again costs nothing. The behaviour-cloning and A3C
// loops call this on every step.
#ifndef NMC_AGENT_FEATURES_H_
#define NMC_AGENT_FEATURES_H_

#include <torch/torch.h>

#include <cstdint>
#include <set>
#include <unordered_map>
#include <vector>

#include "nmc/core/thread_pool.h"
#include "nmc/env/env.h"
#include "nmc/nn/cnn.h"

namespace nmc::agent {

// One pose in one house.
struct PoseQuery {
  const env::HouseWorld* world = nullptr;
  sim::Pose pose;
};

struct FeatureStats {
  int64_t queries = 0;
  int64_t hits = 0;
  double render_s = 0;  // wall time rendering the misses
  double cnn_s = 0;     // wall time in the CNN
  double HitRate() const { return queries ? static_cast<double>(hits) / queries : 0; }
};

// Renders RGB frames of `queries` (in parallel on `pool`) into a
// [N, 3, S, S] float tensor in [0, 1] (a channels-last view).
torch::Tensor RenderBatch(const std::vector<PoseQuery>& queries, int image_size,
                          ThreadPool* pool);

class FeatureExtractor {
 public:
  // `cnn` is put in eval mode and used without gradients, so it runs its
  // folded inference encoder (cnn.h). `cache_limit` bounds the number of
  // cached features (the cache is cleared when full; 0 disables caching).
  // 200k features of 512 floats take about 400 MB.
  FeatureExtractor(nn::MultitaskCnn cnn, int num_threads = 0,
                   size_t cache_limit = 200000);

  // Features [N, F] of every query; cached poses are not rendered again.
  torch::Tensor Features(const std::vector<PoseQuery>& queries);
  int64_t feature_dim() const { return cnn_->feature_dim(); }
  const FeatureStats& stats() const { return stats_; }
  void ResetStats() { stats_ = FeatureStats(); }
  void ClearCache() { cache_.clear(); }

 private:
  struct Key {
    const env::HouseWorld* world;
    uint64_t x_bits, z_bits;
    int heading;
    bool operator==(const Key& o) const {
      return world == o.world && x_bits == o.x_bits && z_bits == o.z_bits &&
             heading == o.heading;
    }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const;
  };
  nn::MultitaskCnn cnn_;
  ThreadPool pool_;
  size_t cache_limit_;
  std::unordered_map<Key, std::vector<float>, KeyHash> cache_;
  std::set<int64_t> warmed_sizes_;  // batch sizes encoded once in NCHW
  FeatureStats stats_;
};

}  // namespace nmc::agent

#endif  // NMC_AGENT_FEATURES_H_
