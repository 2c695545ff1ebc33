#include "nmc/eval/settings_tables.h"

#include "nmc/eval/demo.h"
#include "nmc/eval/soak.h"

namespace nmc::eval {

const std::vector<SettingsTable>& EvalSettingsTables() {
  static const std::vector<SettingsTable> tables = {
      MakeSettingsTable(DemoConfigFields(), "nmc demo | ask | models check flags"),
      MakeSettingsTable(SoakConfigFields(), "nmc bench memory flags"),
  };
  return tables;
}

}  // namespace nmc::eval
