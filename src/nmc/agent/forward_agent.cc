// The smallest agent, and the example docs/architecture.md walks through:
// it moves forward every tick and stops at its first collision or after
// max_forward actions. A baseline for "how far does walking straight get"
// (nmc eval eqa --model forward), and a template for new agents: one class
// with its per-episode state, a factory, one line in registry.cc.
#include "nmc/agent/registry.h"

namespace nmc::agent {
namespace {

class ForwardAgent : public Agent {
 public:
  static constexpr int kMaxForward = 20;  // actions before it stops on its own

  void Init(Rollout& r) override { steps_.assign(r.size(), 0); }

  void Tick(Rollout& r, const std::vector<int>& active) override {
    for (int i : active) {
      const int before = static_cast<int>(r.trace(i).collisions.size());
      if (steps_[i] >= kMaxForward) {
        r.End(i);
        continue;
      }
      ++steps_[i];
      if (!r.Act(i, sim::kForward)) {
        r.End(i, false);  // the episode's cap or its task ended it
        continue;
      }
      if (static_cast<int>(r.trace(i).collisions.size()) > before) r.End(i);  // blocked: stop
    }
  }

 private:
  std::vector<int> steps_;  // forward moves per episode
};

}  // namespace

std::unique_ptr<Agent> MakeForwardAgent(const LoadedAgent&, const ExecutorConfig&) {
  return std::make_unique<ForwardAgent>();
}

}  // namespace nmc::agent
