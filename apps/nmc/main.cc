// nmc: the command-line front end. Parses, calls the library, prints; every
// error ends as "error: ..." and a non-zero exit status.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "apps/nmc/commands.h"
#include "apps/nmc/dist_flags.h"
#include "nmc/core/check.h"

namespace {

// LibTorch's OpenMP runtime (libgomp) spins its idle threads by default.
// Between CNN calls those spinning threads take the cores from the
// renderer's threads (measured: the feature pipeline at batch 64 runs at
// about 4,450 frames/s with spinning and 5,700 without), and next to any
// other busy process they slow training 10-50x. libgomp reads
// OMP_WAIT_POLICY once, when it is loaded, before main() runs; so unless
// the user chose a policy, set PASSIVE and start this program again.
void PreferPassiveOpenMpThreads(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  execv("/proc/self/exe", argv);
  // exec failed (no /proc): carry on with the default policy.
}

}  // namespace

int main(int argc, char** argv) {
  PreferPassiveOpenMpThreads(argv);
  nmc::app::SetCommandLine(argc, argv);
  // Past a file-size limit (ulimit -f) a write then fails with EFBIG, which
  // WriteFileAtomic reports, instead of the signal killing the process
  // with a half-written temporary behind.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"nmc: Neural Modular Control for Embodied Question Answering"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "nmc " NMC_VERSION);
  nmc::app::RegisterHouseCommands(&app);
  nmc::app::RegisterMissionCommands(&app);
  nmc::app::RegisterBenchCommands(&app);
  nmc::app::RegisterDataCommands(&app);
  nmc::app::RegisterTrainCommands(&app);
  nmc::app::RegisterPolicyCommands(&app);
  nmc::app::RegisterPlotCommands(&app);
  nmc::app::RegisterSettingsCommands(&app);
  nmc::app::RegisterDistCommands(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RequiredError& e) {
    // `nmc` or a command group (`nmc train`) without its command: list the
    // commands there are, then fail.
    if (std::string(e.what()).find("subcommand") == std::string::npos) return app.exit(e);
    const CLI::App* at = &app;
    while (!at->get_subcommands().empty()) at = at->get_subcommands().front();
    std::fprintf(stderr, "%s\nerror: %s: give one of the commands above (--help: this list)\n",
                 at->help().c_str(), e.what());
    return 2;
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
