#include "nmc/agent/features.h"

#include <chrono>
#include <algorithm>
#include <cstring>

#include "nmc/core/check.h"
#include "nmc/core/stopwatch.h"

namespace nmc::agent {

namespace {
uint64_t Bits(double v) {
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
}  // namespace

torch::Tensor RenderBatch(const std::vector<PoseQuery>& queries, int image_size,
                          ThreadPool* pool) {
  const int n = static_cast<int>(queries.size());
  const int s = image_size;
  // The renderer writes interleaved RGB, which is the channels-last (NHWC)
  // layout: fill an NHWC buffer and hand out its [N, 3, S, S] view. With
  // channels-last input LibTorch's CPU convolutions run the encoder about
  // 1.5x faster than with NCHW, and nothing is transposed here.
  torch::Tensor nhwc = torch::empty({n, s, s, 3}, torch::kFloat);
  float* data = nhwc.data_ptr<float>();
  // One frame per pool thread for this call (not thread_local: copies in
  // pool threads outlive their pools and were reported as leaks).
  std::vector<render::Frame> frames(pool->num_threads());
  pool->ParallelFor(n, [&](int i, int t) {
    const PoseQuery& q = queries[i];
    render::Camera cam = q.world->CameraAt(q.pose);
    cam.width = cam.height = s;
    render::Frame& frame = frames[t];
    render::Render(q.world->scene(), cam, render::kRgb, &frame);
    float* dst = data + static_cast<size_t>(i) * 3 * s * s;
    const uint8_t* src = frame.rgb.data();
    for (size_t p = 0; p < 3 * static_cast<size_t>(s) * s; ++p) dst[p] = src[p] * (1.f / 255);
  });
  return nhwc.permute({0, 3, 1, 2});
}

size_t FeatureExtractor::KeyHash::operator()(const Key& k) const {
  uint64_t h = reinterpret_cast<uintptr_t>(k.world);
  h = h * 0x9E3779B97F4A7C15ull ^ k.x_bits;
  h = h * 0x9E3779B97F4A7C15ull ^ k.z_bits;
  h = h * 0x9E3779B97F4A7C15ull ^ static_cast<uint64_t>(k.heading);
  return static_cast<size_t>(h ^ (h >> 29));
}

FeatureExtractor::FeatureExtractor(nn::MultitaskCnn cnn, int num_threads,
                                   size_t cache_limit)
    : cnn_(std::move(cnn)), pool_(num_threads), cache_limit_(cache_limit) {
  cnn_->eval();
}

torch::Tensor FeatureExtractor::Features(const std::vector<PoseQuery>& queries) {
  const int64_t f = cnn_->feature_dim();
  const int n = static_cast<int>(queries.size());
  torch::Tensor out = torch::empty({n, f}, torch::kFloat);
  float* op = out.data_ptr<float>();  // rows by pointer: out[i] costs a tensor each
  std::vector<int> miss_index;
  std::vector<PoseQuery> misses;
  std::vector<Key> keys(n);
  for (int i = 0; i < n; ++i) {
    const PoseQuery& q = queries[i];
    NMC_CHECK(q.world != nullptr);
    keys[i] = {q.world, Bits(q.pose.x), Bits(q.pose.z), q.pose.heading};
    auto it = cache_.find(keys[i]);
    if (it != cache_.end()) {
      std::memcpy(op + i * f, it->second.data(), f * sizeof(float));
    } else {
      miss_index.push_back(i);
      misses.push_back(q);
    }
  }
  stats_.queries += n;
  stats_.hits += n - static_cast<int64_t>(misses.size());
  if (misses.empty()) return out;
  // Render and encode the misses in chunks, so that a large request (a
  // whole split's frames) does not hold every activation at once. 64 is
  // the fast size: with chunks of 256 a split's 55k path frames took 35 s
  // instead of 10 s (the activations outgrow the caches).
  constexpr size_t kChunk = 64;
  const int size = cnn_->config().image_size;
  torch::Tensor feats = torch::empty({static_cast<int64_t>(misses.size()), f}, torch::kFloat);
  for (size_t c0 = 0; c0 < misses.size(); c0 += kChunk) {
    const size_t c1 = std::min(misses.size(), c0 + kChunk);
    const std::vector<PoseQuery> chunk(misses.begin() + c0, misses.begin() + c1);
    auto t0 = Clock::now();
    const torch::Tensor frames = RenderBatch(chunk, size, &pool_);
    stats_.render_s += SecondsSince(t0);
    t0 = Clock::now();
    {
      // No autograd at all (cheaper dispatch than NoGradGuard); the CNN
      // takes its folded inference path (cnn.h, EncodeMap).
      c10::InferenceMode inference;
      // Measured with LibTorch 1.13 here: when the first pass at a batch
      // size gets channels-last input, every later channels-last pass at
      // that size stays slow (40 ms instead of 9 ms for 64 frames); one
      // NCHW pass first avoids it.
      const int64_t b = static_cast<int64_t>(c1 - c0);
      const bool first = warmed_sizes_.insert(b).second;
      feats.slice(0, c0, c1).copy_(cnn_->Encode(first ? frames.contiguous() : frames));
    }
    stats_.cnn_s += SecondsSince(t0);
  }
  const float* fp = feats.data_ptr<float>();
  for (size_t k = 0; k < misses.size(); ++k) {
    const int i = miss_index[k];
    std::memcpy(op + i * f, fp + k * f, f * sizeof(float));
    if (cache_limit_ == 0) continue;  // caching disabled
    if (cache_.size() >= cache_limit_) cache_.clear();
    cache_[keys[i]] = std::vector<float>(fp + k * f, fp + (k + 1) * f);
  }
  return out;
}

}  // namespace nmc::agent
