#include "nmc/train/frames.h"

#include <algorithm>
#include <map>

#include "nmc/core/check.h"

namespace nmc::train {

FrameSampler::FrameSampler(const eqa::Dataset& data, eqa::Split split,
                           int image_size, double path_share,
                           float max_depth_m, ThreadPool* pool)
    : image_size_(image_size),
      path_share_(path_share),
      max_depth_m_(max_depth_m),
      pool_(pool) {
  std::map<std::string, int> index;
  for (const sim::House& h : data.houses) {
    if (data.split_of.at(h.name) != split) continue;
    index[h.name] = static_cast<int>(worlds_.size());
    sim::AgentConfig agent = data.config.agent;
    agent.image_size = image_size;
    worlds_.push_back(std::make_unique<env::HouseWorld>(h, agent));
    path_poses_.emplace_back();
  }
  if (worlds_.empty())
    ThrowInputError("dataset", eqa::SplitName(split), "split has no houses");
  for (const eqa::QuestionRecord& r : data.questions) {
    auto it = index.find(r.question.house);
    if (it == index.end()) continue;
    auto& v = path_poses_[it->second];
    v.insert(v.end(), r.path.poses.begin(), r.path.poses.end());
  }
}

FrameSampler::Sample FrameSampler::Draw(Rng* rng) const {
  Sample s;
  s.world = rng->UniformInt(0, num_worlds() - 1);
  const auto& path = path_poses_[s.world];
  if (!path.empty() && rng->Bernoulli(path_share_)) {
    s.pose = path[rng->UniformInt(0, static_cast<int>(path.size()) - 1)];
    return s;
  }
  const sim::NavMap& nav = worlds_[s.world]->nav();
  const sim::Rect b = nav.house().Bounds();
  for (int tries = 0; tries < 1000; ++tries) {
    const double x = rng->Uniform(b.x0, b.x1), z = rng->Uniform(b.z0, b.z1);
    if (nav.IsFree(x, z)) {
      s.pose = {x, z, rng->UniformInt(0, nav.config().num_headings - 1)};
      return s;
    }
  }
  NMC_CHECK_MSG(false, "no free pose found in " << nav.house().name);
  return s;
}

FrameBatch FrameSampler::Batch(uint64_t seed, int64_t index, int n, int begin, int end) const {
  Rng rng(DeriveSeed(seed, static_cast<uint64_t>(index)));
  std::vector<Sample> samples(n);
  for (Sample& s : samples) s = Draw(&rng);
  if (end < 0) end = n;
  NMC_CHECK(0 <= begin && begin <= end && end <= n);
  samples = std::vector<Sample>(samples.begin() + begin, samples.begin() + end);
  n = end - begin;
  const int sz = image_size_;
  const size_t plane = static_cast<size_t>(sz) * sz;
  FrameBatch b;
  b.rgb = torch::empty({n, 3, sz, sz}, torch::kFloat);
  b.depth = torch::empty({n, 1, sz, sz}, torch::kFloat);
  b.semantic = torch::empty({n, sz, sz}, torch::kLong);
  float* rgb = b.rgb.data_ptr<float>();
  float* depth = b.depth.data_ptr<float>();
  int64_t* sem = b.semantic.data_ptr<int64_t>();
  std::vector<render::Frame> frames(pool_->num_threads());  // one per pool thread
  pool_->ParallelFor(n, [&](int i, int t) {
    render::Frame& frame = frames[t];
    const env::HouseWorld& w = *worlds_[samples[i].world];
    render::Render(w.scene(), w.CameraAt(samples[i].pose),
                   render::kRgb | render::kDepth | render::kSemantic, &frame);
    float* r = rgb + i * 3 * plane;
    float* d = depth + i * plane;
    int64_t* s = sem + i * plane;
    for (size_t p = 0; p < plane; ++p) {
      r[p] = frame.rgb[3 * p] * (1.f / 255);
      r[plane + p] = frame.rgb[3 * p + 1] * (1.f / 255);
      r[2 * plane + p] = frame.rgb[3 * p + 2] * (1.f / 255);
      d[p] = std::min(1.f, frame.depth[p] / max_depth_m_);
      s[p] = frame.semantic[p];
    }
  });
  return b;
}

}  // namespace nmc::train
