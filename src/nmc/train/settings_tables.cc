#include "nmc/train/settings_tables.h"

#include "nmc/agent/executor.h"
#include "nmc/core/bootstrap.h"
#include "nmc/core/check.h"
#include "nmc/dist/config.h"
#include "nmc/eqa/dataset.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/policy.h"
#include "nmc/nn/vqa.h"
#include "nmc/sim/agent.h"
#include "nmc/sim/generator.h"
#include "nmc/task/curriculum.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/task/task_env.h"
#include "nmc/train/bc.h"
#include "nmc/train/cnn_train.h"
#include "nmc/train/dagger.h"
#include "nmc/train/rl.h"
#include "nmc/train/vqa_train.h"

namespace nmc::train {

const std::vector<SettingsTable>& AllSettingsTables() {
  static const std::vector<SettingsTable> tables = {
      MakeSettingsTable(sim::AgentConfigFields(), "nmc house ... --set agent.KEY=V; dataset: agent.KEY"),
      MakeSettingsTable(sim::GeneratorConfigFields(), "nmc house ... --set generator.KEY=V; dataset: generator.KEY"),
      MakeSettingsTable(eqa::DatasetConfigFields(), "nmc data build --preset P --set KEY=V",
            eqa::PresetConfig("small")),
      MakeSettingsTable(nn::CnnConfigFields(), "nmc train cnn --set cnn.KEY=V"),
      MakeSettingsTable(CnnTrainConfigFields(), "nmc train cnn --set KEY=V"),
      MakeSettingsTable(nn::VqaConfigFields(), "checkpoints (nmc train vqa sets the sizes)"),
      MakeSettingsTable(VqaTrainConfigFields(), "nmc train vqa --set KEY=V"),
      MakeSettingsTable(nn::PolicyConfigFields(), "nmc train bc --set policy.KEY=V"),
      MakeSettingsTable(BcConfigFields(), "nmc train bc --set KEY=V"),
      MakeSettingsTable(RlConfigFields(), "nmc train rl --set KEY=V"),
      MakeSettingsTable(DaggerConfigFields(), "nmc train dagger --set KEY=V"),
      MakeSettingsTable(task::RewardConfigFields(), "nmc train rl --set rewards.KEY=V"),
      MakeSettingsTable(task::CurriculumConfigFields(), "nmc train rl --set curriculum.KEY=V"),
      MakeSettingsTable(agent::ExecutorConfigFields(), "nmc eval eqa|subpolicies --set KEY=V"),
      MakeSettingsTable(task::TaskEnvConfigFields(), "Python: nmc.EqaEnv / SubgoalEnv / make_vec keywords"),
      MakeSettingsTable(dist::DistConfigFields(),
                        "nmc launch; --world-size, --rank, --master-addr, --master-port or torchrun's variables"),
      MakeSettingsTable(BootstrapConfigFields(), "fixed: Table 1's and eval compare's intervals, seeded by the evaluation"),
  };
  return tables;
}

}  // namespace nmc::train
