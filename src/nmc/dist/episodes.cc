#include "nmc/dist/episodes.h"

#include <algorithm>
#include <string>

#include "nmc/core/check.h"
#include "nmc/dist/config.h"

namespace nmc::dist {

std::vector<task::Trace> RunEpisodesSharded(Group& g, const agent::LoadedAgent& a,
                                            const std::vector<agent::EpisodeSpec>& specs,
                                            agent::FeatureExtractor* fx,
                                            const agent::ExecutorConfig& ec, bool progress) {
  const size_t n = specs.size(), b = static_cast<size_t>(ec.batch);
  const auto [c0, c1] = ShardRange(static_cast<int64_t>((n + b - 1) / b), g.rank(), g.size());
  const std::vector<task::Trace> mine = agent::RunEpisodeRange(
      a, specs, std::min<size_t>(n, c0 * b), std::min<size_t>(n, c1 * b), fx, ec, progress && g.main());
  Json j = Json::array();
  for (const task::Trace& t : mine) j.push_back(t.ToJson());
  std::vector<task::Trace> all;
  const std::vector<std::string> parts = g.GatherToMain(j.dump());
  for (size_t r = 0; r < parts.size(); ++r) {
    const Json p = Json::parse(parts[r]);
    const std::string source = "rank " + std::to_string(r) + "'s traces";
    for (size_t i = 0; i < p.size(); ++i)
      all.push_back(task::Trace::FromJson(JsonReader(p[i], source, std::to_string(i))));
  }
  NMC_CHECK_MSG(!g.main() || all.size() == n, "gathered " << all.size() << " traces of " << n);
  return all;
}

torch::Tensor FeaturesOver(Group* group, agent::FeatureExtractor* fx,
                           const std::vector<agent::PoseQuery>& queries) {
  auto encode = [fx](const std::vector<agent::PoseQuery>& q) {
    return q.empty() ? torch::zeros({0, fx->feature_dim()}) : fx->Features(q);
  };
  if (!group) return encode(queries);
  const auto [b, e] = ShardRange(static_cast<int64_t>(queries.size()), group->rank(), group->size());
  return group->AllGatherRows(encode(std::vector<agent::PoseQuery>(queries.begin() + b, queries.begin() + e)));
}

}  // namespace nmc::dist
