// Every settings table of the project, by struct name, for `nmc settings`
// and the settings tables of docs/ (docs/architecture.md, "Settings").
#ifndef NMC_TRAIN_SETTINGS_TABLES_H_
#define NMC_TRAIN_SETTINGS_TABLES_H_

#include <functional>
#include <string>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"

namespace nmc::train {

struct SettingsTable {
  std::string name;                    // "RlConfig"
  std::string where;                   // where it is set: "nmc train rl --set"
  std::vector<FieldInfo> fields;       // with the struct's defaults
  // Reads a JSON object of this struct (InputError naming the field) and
  // writes it back as the struct's ToJson does.
  std::function<Json(const JsonReader&)> round_trip;
};

// Every table, in pipeline order (simulator, dataset, perception, policies,
// training, evaluation).
const std::vector<SettingsTable>& AllSettingsTables();
// The table called `name`; else throws InputError naming `field` and the
// names there are.
const SettingsTable& FindSettingsTable(const std::string& name, const std::string& field);

// `doc` with the text between each `<!-- settings:NAME -->` and the next
// `<!-- /settings -->` replaced by NAME's Markdown table; an unknown name
// throws InputError naming `source`.
std::string FillSettingsMarkers(const std::string& doc, const std::string& source);

}  // namespace nmc::train

#endif  // NMC_TRAIN_SETTINGS_TABLES_H_
