// The resource soak: many environment resets across houses, house loads and
// checkpoint loads in one process, with resident memory, file descriptors
// and threads read after a warm-up and at the end, so that a leak shows as
// growth (`nmc bench memory`; a small count runs as a unit test).
#ifndef NMC_EVAL_SOAK_H_
#define NMC_EVAL_SOAK_H_

#include <string>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/core/resources.h"
#include "nmc/core/settings.h"

namespace nmc::eval {

struct SoakConfig {
  int resets = 10000;          // environment resets (each renders its first view)
  int houses = 8;              // generated houses the resets cycle through
  int house_loads = 1000;      // LoadHouse of a saved house
  int checkpoint_loads = 1000; // agent::LoadCnn of a saved CNN (model rebuilt each time)
  double warmup_share = 0.1;   // the first share of each phase is warm-up
  std::string scratch_dir;     // where the house and checkpoint are saved
};
// Its fields: every count >= 1, warmup_share in [0, 1) (RunSoak checks a
// config against it).
const FieldTable<SoakConfig>& SoakConfigFields();

struct SoakPhase {
  std::string name;  // "resets", "house_loads", "checkpoint_loads"
  int count = 0;
  Resources after_warmup, at_end;
  double seconds = 0;
  // (at_end - after_warmup) / after_warmup of resident memory.
  double ResidentGrowth() const;
  Json ToJson() const;
};

// Runs the three phases in order. Throws InputError if the scratch
// directory cannot be written.
std::vector<SoakPhase> RunSoak(const SoakConfig& config);

}  // namespace nmc::eval

#endif  // NMC_EVAL_SOAK_H_
