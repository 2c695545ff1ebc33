// eval's settings tables (DemoConfig, SoakConfig): the CLI lists them after
// train::AllSettingsTables() in `nmc settings` and the docs' tables.
#ifndef NMC_EVAL_SETTINGS_TABLES_H_
#define NMC_EVAL_SETTINGS_TABLES_H_

#include <vector>

#include "nmc/core/settings.h"

namespace nmc::eval {

const std::vector<SettingsTable>& EvalSettingsTables();

}  // namespace nmc::eval

#endif  // NMC_EVAL_SETTINGS_TABLES_H_
