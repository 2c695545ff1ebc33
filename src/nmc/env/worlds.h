// The worlds of a set of houses, looked up by house name: every trainer,
// evaluator and task environment builds its HouseWorlds here.
#ifndef NMC_ENV_WORLDS_H_
#define NMC_ENV_WORLDS_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nmc/env/env.h"

namespace nmc::env {

// A HouseWorld of `house` under `agent`, rendering at `image_size` pixels
// (0: the agent config's own size).
std::shared_ptr<const HouseWorld> MakeWorld(sim::House house, sim::AgentConfig agent,
                                            int image_size = 0);

// One HouseWorld per house, in the houses' order.
class Worlds {
 public:
  Worlds() = default;
  // Requires distinct house names.
  Worlds(const std::vector<sim::House>& houses, const sim::AgentConfig& agent, int image_size = 0);

  // The world of house `name`; the house must be one of them.
  const HouseWorld& Of(const std::string& name) const;
  std::shared_ptr<const HouseWorld> Shared(const std::string& name) const;
  const std::vector<std::shared_ptr<const HouseWorld>>& all() const { return worlds_; }
  int size() const { return static_cast<int>(worlds_.size()); }

 private:
  std::vector<std::shared_ptr<const HouseWorld>> worlds_;
  std::map<std::string, int> index_;
};

}  // namespace nmc::env

#endif  // NMC_ENV_WORLDS_H_
