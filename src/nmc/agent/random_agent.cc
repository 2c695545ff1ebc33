// The paper's random baseline (sec. 4): uniform over the four actions,
// stop included, from each episode's own random stream.
#include "nmc/agent/registry.h"

namespace nmc::agent {
namespace {

class RandomAgent : public Agent {
 public:
  void Init(Rollout&) override {}
  void Tick(Rollout& r, const std::vector<int>& active) override {
    for (int i : active) {
      const int a = r.rng(i).UniformInt(0, nn::kNumActions - 1);
      if (a == sim::kStop) {
        r.End(i);
        continue;
      }
      if (!r.Act(i, a)) r.End(i, false);
    }
  }
};

}  // namespace

std::unique_ptr<Agent> MakeRandomAgent(const LoadedAgent&, const ExecutorConfig&) {
  return std::make_unique<RandomAgent>();
}

}  // namespace nmc::agent
