// Registration of the CLI's command groups (one file each).
#ifndef NMC_APPS_NMC_COMMANDS_H_
#define NMC_APPS_NMC_COMMANDS_H_

#include <CLI/CLI.hpp>

namespace nmc::app {

void RegisterHouseCommands(CLI::App* app);
void RegisterMissionCommands(CLI::App* app);  // demo, ask, models
void RegisterBenchCommands(CLI::App* app);
void RegisterDataCommands(CLI::App* app);
void RegisterTrainCommands(CLI::App* app);
// Adds train bc, eval subpolicies|master|eqa and the episode group (after
// RegisterTrainCommands, whose train and eval groups it extends).
void RegisterPolicyCommands(CLI::App* app);
// Adds the plot group: plot fig3.
void RegisterPlotCommands(CLI::App* app);
// Adds the settings group: settings list|show|docs.
void RegisterSettingsCommands(CLI::App* app);
// Adds launch, and allreduce under the bench group (after RegisterBenchCommands).
void RegisterDistCommands(CLI::App* app);
// Adds "features" under the bench group.
void RegisterFeatureBench(CLI::App* bench);

}  // namespace nmc::app

#endif  // NMC_APPS_NMC_COMMANDS_H_
