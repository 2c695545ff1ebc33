// Fuzzes the config file and --set parsers: the first byte picks the
// config (simulator settings through the CLI's ResolveSettings, a dataset
// config, task rewards, a task environment's settings, the bootstrap
// settings), the first line is the config file's text and
// every further line one --set override, applied as the CLI applies them.
#include <sstream>
#include <vector>

#include "apps/nmc/common.h"
#include "fuzz/fuzz_common.h"
#include "nmc/core/bootstrap.h"
#include "nmc/core/json_util.h"
#include "nmc/eqa/dataset.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/task/task_env.h"

namespace {
std::string g_config_path;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string seeds = nmc::fuzz::SeedDir();
  if (!seeds.empty()) {
    const nmc::app::Settings s;
    nmc::fuzz::WriteSeed(seeds, "settings", std::string(1, '\0') + s.ToJson().dump() +
                                                "\nagent.image_size=128\ngenerator.min_rooms=3\n");
    nmc::fuzz::WriteSeed(seeds, "dataset",
                         std::string(1, '\1') +
                             nmc::eqa::DatasetConfigToJson(nmc::eqa::PresetConfig("tiny")).dump() +
                             "\ntrain_houses=3\nplanner.max_expansions=200000\n");
    nmc::fuzz::WriteSeed(seeds, "rewards", std::string(1, '\2') + "{\"success\": 1.0}\ncollision=0.05\n");
    nmc::fuzz::WriteSeed(seeds, "empty_file", std::string(1, '\0') + "\nagent.step_m=0.25\n");
    nmc::fuzz::WriteSeed(seeds, "task_env",
                         std::string(1, '\3') + nmc::task::TaskEnvConfigFields().ToJson({}).dump() + "\nmax_actions=50\n");
    nmc::fuzz::WriteSeed(seeds, "bootstrap",
                         std::string(1, '\4') + nmc::BootstrapConfigFields().ToJson({}).dump() + "\n");
    std::exit(0);
  }
  g_config_path = nmc::fuzz::Scratch() + "/config.json";
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int which = data[0] % 5;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  std::string config;
  std::getline(in, config);
  std::vector<std::string> sets;
  for (std::string line; std::getline(in, line);) sets.push_back(line);
  nmc::fuzz::ExpectOnlyInputErrors([&] {
    if (which == 0) {
      nmc::app::SettingsFlags flags;
      if (!config.empty()) {
        nmc::WriteFileAtomic(g_config_path, config);
        flags.config_path = g_config_path;
      }
      flags.sets = sets;
      nmc::app::ResolveSettings(flags);
      return;
    }
    nmc::Json j = which == 1   ? nmc::eqa::DatasetConfigToJson(nmc::eqa::PresetConfig("tiny"))
                  : which == 2 ? nmc::task::RewardConfigToJson(nmc::task::RewardConfig())
                  : which == 3 ? nmc::task::TaskEnvConfigFields().ToJson({})
                               : nmc::BootstrapConfigFields().ToJson({});
    if (!config.empty()) {
      const nmc::Json file = nmc::ParseJson(config, "config");
      if (!file.is_object()) throw nmc::InputError("config: expected an object");
      j.merge_patch(file);
    }
    nmc::app::ApplySetOverrides(&j, sets);
    const nmc::JsonReader r(j, "--set flags");
    if (which == 1)
      nmc::eqa::DatasetConfigFromJson(r);
    else if (which == 2)
      nmc::task::RewardConfigFromJson(r);
    else if (which == 3)
      nmc::task::TaskEnvConfigFields().FromJson(r);
    else
      nmc::BootstrapConfigFields().FromJson(r);
  });
  return 0;
}
