#include "apps/nmc/common.h"

#include "nmc/core/check.h"
#include "nmc/sim/house_io.h"

namespace nmc::app {

Json Settings::ToJson() const {
  return Json{{"agent", sim::AgentConfigToJson(agent)},
              {"generator", sim::GeneratorConfigToJson(generator)}};
}

void AddSettingsFlags(CLI::App* cmd, SettingsFlags* flags) {
  cmd->add_option("--config", flags->config_path,
                  "JSON settings file {\"agent\": {...}, \"generator\": {...}}");
  cmd->add_option("--set", flags->sets,
                  "override one setting, e.g. --set agent.step_m=0.25")
      ->take_all();
}

namespace {
Settings FromJson(const Json& j, const std::string& source) {
  const JsonReader r(j, source);
  if (!j.is_object()) r.Fail("expected an object");
  Settings s;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "agent") s.agent = sim::AgentConfigFromJson(r.Field("agent"));
    else if (it.key() == "generator")
      s.generator = sim::GeneratorConfigFromJson(r.Field("generator"));
    else r.Field(it.key()).Fail("unknown settings section (expected agent or generator)");
  }
  return s;
}
}  // namespace

Settings ResolveSettings(const SettingsFlags& flags) {
  Json j = Settings().ToJson();
  if (!flags.config_path.empty()) {
    const Json file = LoadJsonFile(flags.config_path);
    FromJson(file, flags.config_path);  // validates with file and field names
    j.merge_patch(file);
  }
  for (const std::string& set : flags.sets) {
    const std::string source = "--set " + set;
    const size_t eq = set.find('=');
    const size_t dot = set.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq)
      ThrowInputError(source, "", "expected section.key=value");
    const std::string section = set.substr(0, dot);
    const std::string key = set.substr(dot + 1, eq - dot - 1);
    const std::string value = set.substr(eq + 1);
    if (!j.contains(section))
      ThrowInputError(source, section, "unknown settings section");
    if (!j[section].contains(key))
      ThrowInputError(source, section + "." + key, "unknown setting");
    Json v;
    try {
      v = Json::parse(value);
    } catch (const Json::parse_error&) {
      ThrowInputError(source, section + "." + key, "value is not a number or JSON literal");
    }
    j[section][key] = v;
  }
  return FromJson(j, flags.sets.empty() ? flags.config_path : "--set flags");
}

sim::House HouseFromFlags(const std::string& path, uint64_t seed,
                          const Settings& settings) {
  if (!path.empty()) return sim::LoadHouse(path);
  return sim::GenerateHouse(seed, settings.generator);
}

void WriteRunConfig(const std::string& dir, const Settings& settings,
                    const Json& extra) {
  Json j = settings.ToJson();
  j["run"] = extra;
  SaveJsonFile(dir + "/config.json", j);
}

}  // namespace nmc::app
