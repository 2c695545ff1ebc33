// nmc: the command-line front end. Parses, calls the library, prints; every
// error ends as "error: ..." and a non-zero exit status.
#include <cstdio>
#include <exception>

#include "apps/nmc/commands.h"
#include "nmc/core/check.h"

int main(int argc, char** argv) {
  CLI::App app{"nmc: Neural Modular Control for Embodied Question Answering"};
  app.require_subcommand(1);
  nmc::app::RegisterHouseCommands(&app);
  nmc::app::RegisterDemoCommand(&app);
  nmc::app::RegisterBenchCommands(&app);
  nmc::app::RegisterDataCommands(&app);
  nmc::app::RegisterTrainCommands(&app);
  nmc::app::RegisterPolicyCommands(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const nmc::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const nmc::InternalError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
