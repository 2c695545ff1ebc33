// nmc plot fig3: the paper's Fig. 3 from RL histories (eval/fig3.h).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/nmc/commands.h"
#include "nmc/eval/fig3.h"

namespace nmc::app {

namespace {

// "50.0 [40.0, 60.0]" or "-" when absent.
std::string Level(const Json& j) {
  if (!j.is_object()) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%5.1f [%5.1f, %5.1f]", j.value("mean", 0.0),
                j.value("min", 0.0), j.value("max", 0.0));
  return b;
}

void PrintSummary(const Json& s) {
  for (const auto& [task, t] : s.at("tasks").items()) {
    std::printf("%s (success %%, suitable-room spawns)\n", task.c_str());
    if (t.contains("regimes"))
      for (const auto& [regime, r] : t.at("regimes").items())
        std::printf("  %-7s final %s at %.0f env steps (%d of %d runs there)\n",
                    regime.c_str(), Level(r.at("final")).c_str(),
                    r.at("final").at("env_steps").get<double>(),
                    r.at("final").at("runs").get<int>(),
                    r.at("runs").get<int>());
    if (t.contains("bc"))
      std::printf("  BC      %s (%d runs at step 0)\n",
                  Level(t.at("bc")).c_str(), t.at("bc").at("runs").get<int>());
    if (t.contains("random"))
      std::printf("  random  %5.1f\n",
                  t.at("random").at("success_pct").get<double>());
  }
  const Json& m = s.at("master_bc");
  if (m.is_object())
    std::printf("master BC: %d epochs, final train loss %.4f, val loss %s\n",
                m.at("epochs").get<int>(),
                m.at("final_train_loss").get<double>(),
                m.at("final_val_loss").dump().c_str());
  for (const Json& f : s.at("files"))
    std::printf("wrote %s\n", f.get<std::string>().c_str());
}

}  // namespace

void RegisterPlotCommands(CLI::App* app) {
  CLI::App* plot =
      app->add_subcommand("plot", "figures of the paper from training outputs");
  plot->require_subcommand(1);
  auto* cmd = plot->add_subcommand(
      "fig3",
      "Fig. 3: sub-policy success during RL (BC+A3C vs A3C, seeds averaged, "
      "min-max bands; BC "
      "and random as levels) and the master's BC loss per epoch");
  auto in = std::make_shared<eval::Fig3Inputs>();
  auto out = std::make_shared<std::string>("out/fig3");
  cmd->add_option("histories", in->histories,
                  "<ckpt>.history.json files of `nmc train rl --model "
                  "subpolicies` (any tasks; runs "
                  "with an --init are BC+A3C, the others A3C; seeds of one "
                  "task and regime are "
                  "averaged)")
      ->required();
  cmd->add_option("--random", in->random_eval,
                  "report of `nmc eval subpolicies` (its random agent's "
                  "suitable-room success is "
                  "drawn as a level)");
  cmd->add_option("--master-bc", in->master_bc,
                  "BC master checkpoint for Fig. 3d (its .last file holds "
                  "every epoch; the best "
                  "one stops at the best epoch)");
  cmd->add_option(
         "--out", *out,
         "directory: fig3_<task>.csv/.png, fig3d_master_bc.csv/.png, fig3.json")
      ->capture_default_str();
  cmd->callback([=] { PrintSummary(eval::WriteFig3(*in, *out)); });
}

}  // namespace nmc::app
