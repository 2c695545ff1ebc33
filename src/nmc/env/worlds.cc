#include "nmc/env/worlds.h"

#include "nmc/core/check.h"

namespace nmc::env {

std::shared_ptr<const HouseWorld> MakeWorld(sim::House house, sim::AgentConfig agent,
                                            int image_size) {
  if (image_size > 0) agent.image_size = image_size;
  return std::make_shared<const HouseWorld>(std::move(house), agent);
}

Worlds::Worlds(const std::vector<sim::House>& houses, const sim::AgentConfig& agent,
               int image_size) {
  for (const sim::House& h : houses) {
    NMC_CHECK_MSG(!index_.count(h.name), "two houses named " << h.name);
    index_[h.name] = static_cast<int>(worlds_.size());
    worlds_.push_back(MakeWorld(h, agent, image_size));
  }
}

const HouseWorld& Worlds::Of(const std::string& name) const { return *Shared(name); }

std::shared_ptr<const HouseWorld> Worlds::Shared(const std::string& name) const {
  auto it = index_.find(name);
  NMC_CHECK_MSG(it != index_.end(), "no world for house " << name);
  return worlds_[it->second];
}

}  // namespace nmc::env
