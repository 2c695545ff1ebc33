#include "nmc/train/settings_tables.h"

#include "nmc/agent/executor.h"
#include "nmc/core/check.h"
#include "nmc/eqa/dataset.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/policy.h"
#include "nmc/nn/vqa.h"
#include "nmc/sim/agent.h"
#include "nmc/sim/generator.h"
#include "nmc/task/curriculum.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/train/bc.h"
#include "nmc/train/cnn_train.h"
#include "nmc/train/dagger.h"
#include "nmc/train/rl.h"
#include "nmc/train/vqa_train.h"

namespace nmc::train {

namespace {

template <typename T>
SettingsTable Table(const FieldTable<T>& t, const std::string& where, const T& defaults = T()) {
  const FieldTable<T>* table = &t;  // the tables are static
  return {t.name(), where, t.Info(defaults),
          [table](const JsonReader& r) { return table->ToJson(table->FromJson(r)); }};
}

}  // namespace

const std::vector<SettingsTable>& AllSettingsTables() {
  static const std::vector<SettingsTable> tables = {
      Table(sim::AgentConfigFields(), "nmc house ... --set agent.KEY=V; dataset: agent.KEY"),
      Table(sim::GeneratorConfigFields(), "nmc house ... --set generator.KEY=V; dataset: generator.KEY"),
      Table(eqa::DatasetConfigFields(), "nmc data build --preset P --set KEY=V",
            eqa::PresetConfig("small")),
      Table(nn::CnnConfigFields(), "nmc train cnn --set cnn.KEY=V"),
      Table(CnnTrainConfigFields(), "nmc train cnn --set KEY=V"),
      Table(nn::VqaConfigFields(), "checkpoints (nmc train vqa sets the sizes)"),
      Table(VqaTrainConfigFields(), "nmc train vqa --set KEY=V"),
      Table(nn::PolicyConfigFields(), "nmc train bc --set policy.KEY=V"),
      Table(BcConfigFields(), "nmc train bc --set KEY=V"),
      Table(RlConfigFields(), "nmc train rl --set KEY=V"),
      Table(DaggerConfigFields(), "nmc train dagger --set KEY=V"),
      Table(task::RewardConfigFields(), "nmc train rl --set rewards.KEY=V"),
      Table(task::CurriculumConfigFields(), "nmc train rl --set curriculum.KEY=V"),
      Table(agent::ExecutorConfigFields(), "nmc eval eqa|subpolicies --set KEY=V"),
  };
  return tables;
}

const SettingsTable& FindSettingsTable(const std::string& name, const std::string& field) {
  std::string names;
  for (const SettingsTable& t : AllSettingsTables()) {
    if (t.name == name) return t;
    names += (names.empty() ? "" : ", ") + t.name;
  }
  ThrowInputError(field, name, "not a settings table (" + names + ")");
}

std::string FillSettingsMarkers(const std::string& doc, const std::string& source) {
  static const std::string kOpen = "<!-- settings:", kClose = "<!-- /settings -->";
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t open = doc.find(kOpen, pos);
    if (open == std::string::npos) break;
    const size_t name_end = doc.find(" -->", open);
    if (name_end == std::string::npos) ThrowInputError(source, "settings marker", "not closed by -->");
    const std::string name = doc.substr(open + kOpen.size(), name_end - open - kOpen.size());
    const size_t close = doc.find(kClose, name_end);
    if (close == std::string::npos)
      ThrowInputError(source, "settings:" + name, "has no <!-- /settings --> after it");
    const SettingsTable& t = FindSettingsTable(name, source);
    out += doc.substr(pos, name_end + 4 - pos) + "\n";
    out += "Set with `" + t.where + "`.\n\n" + FieldsMarkdown(t.fields);
    pos = close;
  }
  return out + doc.substr(pos);
}

}  // namespace nmc::train
