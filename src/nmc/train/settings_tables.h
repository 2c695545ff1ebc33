// The settings tables of the library up to the train layer, by struct name,
// for `nmc settings` and the settings tables of docs/ (docs/architecture.md,
// "Settings"); core/settings.h finds tables and fills the docs' markers.
#ifndef NMC_TRAIN_SETTINGS_TABLES_H_
#define NMC_TRAIN_SETTINGS_TABLES_H_

#include <functional>
#include <string>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"

namespace nmc::train {

using nmc::SettingsTable;

// Every table of the layers up to train, in pipeline order (simulator,
// dataset, perception, policies, training, evaluation, groups, intervals);
// the CLI adds eval's (eval::EvalSettingsTables) for `nmc settings`.
const std::vector<SettingsTable>& AllSettingsTables();

}  // namespace nmc::train

#endif  // NMC_TRAIN_SETTINGS_TABLES_H_
