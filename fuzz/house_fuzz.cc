// Fuzzes the house JSON reader (sim::HouseFromJson + ValidateHouse), then
// builds the navigation map of what it accepts, as every loader does.
#include "fuzz/fuzz_common.h"
#include "nmc/core/json_util.h"
#include "nmc/sim/agent.h"
#include "nmc/sim/generator.h"
#include "nmc/sim/house_io.h"
#include "nmc/sim/nav.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string seeds = nmc::fuzz::SeedDir();
  if (seeds.empty()) return 0;
  for (uint64_t seed : {1, 2, 3}) {
    nmc::sim::GeneratorConfig c;
    c.min_rooms = c.max_rooms = static_cast<int>(seed) + 1;  // small ones: 2-4 rooms
    nmc::fuzz::WriteSeed(seeds, "house_" + std::to_string(seed) + ".json",
                         nmc::sim::HouseToJson(nmc::sim::GenerateHouse(seed, c)).dump(1));
  }
  std::exit(0);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nmc::fuzz::ExpectOnlyInputErrors([&] {
    const nmc::sim::House h = nmc::sim::HouseFromJson(nmc::ParseJson(text, "fuzz"), "fuzz");
    const nmc::sim::NavMap nav(h, nmc::sim::AgentConfig{});
    (void)nav.NumFreeCells();
  });
  return 0;
}
