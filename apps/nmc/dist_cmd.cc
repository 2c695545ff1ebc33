// nmc launch (N local ranks of one command) and nmc bench allreduce; the
// group flags every distributed command takes (docs/distributed.md).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <torch/torch.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <thread>
#include <vector>

#include "apps/nmc/commands.h"
#include "apps/nmc/common.h"
#include "apps/nmc/dist_flags.h"
#include "nmc/core/binary_io.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/nn/policy.h"

namespace nmc::app {

void AddDistFlags(CLI::App* cmd, DistFlags* f) {
  const char* g = "Group (docs/distributed.md; default: torchrun's environment variables)";
  f->world_size_flag = cmd->add_option("--world-size", f->world_size, "ranks in the group (WORLD_SIZE)")
                           ->group(g)
                           ->check(TableRange(dist::DistConfigFields(), "world_size"));
  f->rank_flag = cmd->add_option("--rank", f->rank, "this process's rank (RANK)")
                     ->group(g)
                     ->check(TableRange(dist::DistConfigFields(), "rank"));
  cmd->add_option("--master-addr", f->master_addr, "rank 0's host (MASTER_ADDR)")->group(g);
  f->master_port_flag = cmd->add_option("--master-port", f->master_port, "rank 0's TCP port (MASTER_PORT)")
                            ->group(g)
                            ->check(TableRange(dist::DistConfigFields(), "master_port"));
}

std::shared_ptr<TrainFlags> AddTrainFlags(CLI::App* cmd, const std::string& set_help,
                                          const std::string& fresh_help) {
  auto f = std::make_shared<TrainFlags>();
  cmd->add_option("--set", f->sets, set_help)->take_all();
  cmd->add_flag("--fresh", f->fresh, fresh_help);
  AddPrintConfigFlag(cmd, &f->print);
  AddDistFlags(cmd, &f->dist);
  return f;
}

dist::DistConfig ResolveDist(const DistFlags& f) {
  dist::DistConfig c = dist::DistConfigFromEnv();
  auto given = [](const CLI::Option* o) { return o && o->count() > 0; };
  if (given(f.world_size_flag)) c.world_size = f.world_size;
  if (given(f.rank_flag)) c.rank = f.rank;
  if (!f.master_addr.empty()) c.master_addr = f.master_addr;
  if (given(f.master_port_flag)) c.master_port = f.master_port;
  dist::CheckDistConfig(c, "--world-size / --rank / --master-addr / --master-port (or WORLD_SIZE, RANK, "
                           "MASTER_ADDR, MASTER_PORT)");
  return c;
}

namespace {
std::vector<std::string>& CommandLine() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace

void SetCommandLine(int argc, char** argv) {
  CommandLine().assign(argv + (argc > 0 ? 1 : 0), argv + argc);
}

std::map<std::string, std::string> CommandAgreement(const std::vector<std::string>& args) {
  static const std::set<std::string> kGroupFlags = {"--world-size", "--rank", "--master-addr",
                                                    "--master-port"};
  auto is_flag = [](const std::string& a) {
    return a.size() > 1 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1])) && a[1] != '.';
  };
  std::map<std::string, std::string> out;
  auto add = [&](const std::string& k, const std::string& v) {
    std::string& slot = out[k];
    slot += (slot.empty() ? "" : " ") + v;
  };
  std::string flag;  // the flag whose values follow; empty: command words
  for (const std::string& a : args) {
    std::string value = a;
    if (is_flag(a)) {
      const size_t eq = a.find('=');
      flag = a.substr(0, eq);
      if (eq == std::string::npos) {
        if (!kGroupFlags.count(flag)) out.emplace(flag, "");
        continue;
      }
      value = a.substr(eq + 1);
    }
    if (kGroupFlags.count(flag)) continue;
    if (flag.empty()) {
      add("command", value);
      continue;
    }
    if (flag == "--set" && value.find('=') != std::string::npos) {
      add("--set " + value.substr(0, value.find('=')), value.substr(value.find('=') + 1));
      continue;
    }
    add(flag, value);
    std::error_code ec;
    if (std::filesystem::is_regular_file(value, ec))
      out["checksum of " + flag + " " + value] = HexChecksum(ReadFile(value));
    else if (std::filesystem::is_regular_file(value + "/dataset.json", ec))
      out["checksum of " + flag + " " + value + "/dataset.json"] = HexChecksum(ReadFile(value + "/dataset.json"));
  }
  return out;
}

std::unique_ptr<dist::Group> JoinGroup(const dist::DistConfig& c) {
  if (!c.grouped()) return nullptr;
  dist::DistConfig with = c;
  with.agreement = CommandAgreement(CommandLine());
  return std::make_unique<dist::Group>(with);
}

std::vector<OutputLock> ClaimOutputsOnRankZero(const dist::DistConfig& c, const std::vector<FileFlag>& inputs,
                                               const std::vector<FileFlag>& outputs) {
  return c.rank == 0 ? ClaimOutputs(inputs, outputs) : std::vector<OutputLock>{};
}

bool KeepFinishedReportOnRanks(const dist::DistConfig& c, const std::string& checkpoint, bool finished) {
  return c.rank == 0 ? KeepFinishedReport(checkpoint, finished)
                     : finished && std::filesystem::exists(checkpoint + ".json");
}

namespace {

volatile sig_atomic_t g_forward = 0;  // the signal to pass on to the ranks
void OnSignal(int s) { g_forward = s; }

bool IsNmcCommand(const std::string& w) {
  for (const char* c : {"house", "mission", "demo", "ask", "models", "bench", "data", "train", "eval",
                        "episode", "plot", "settings"})
    if (w == c) return true;
  return false;
}

struct LaunchFlags {
  int ranks = 2;
  int nodes = 1;
  int node_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 0;  // 0: a free loopback port (one host only)
  double grace_s = 60;
  std::vector<std::string> command;
};

// Sends `sig` to rank process `pid` and every process it started: each
// rank leads a process group of its own.
void SignalRank(pid_t pid, int sig) { kill(-pid, sig); }

// Starts the ranks of this host and waits; the exit status is the first
// failing rank's (0 when all succeed). Each rank runs in a process group of
// its own, so that what a rank started (a shell's background jobs, a
// helper) ends with it: when a rank exits, whatever is left of its group
// gets SIGTERM, and SIGKILL 2 s after the last rank has exited.
int Launch(const LaunchFlags& f) {
  if (f.command.empty()) ThrowInputError("-- <command>", "command", "give the command to run after --");
  if (f.nodes > 1 && f.master_port == 0)
    ThrowInputError("--master-port", "master_port", "several hosts need a fixed port (and --master-addr)");
  if (f.node_rank < 0 || f.node_rank >= f.nodes)
    ThrowInputError("--node-rank", "node_rank", "must be in [0, --nodes)");
  const int port = f.master_port > 0 ? f.master_port : dist::FreeLoopbackPort();
  const int world = f.ranks * f.nodes;
  std::vector<std::string> argv_s = f.command;
  std::string program = argv_s[0];
  if (IsNmcCommand(argv_s[0])) {  // an nmc command: this binary runs it
    program = "/proc/self/exe";
    argv_s.insert(argv_s.begin(), "nmc");
  }
  std::fprintf(stderr, "nmc launch: %d ranks here (ranks %d-%d of %d), rank 0 at %s:%d\n", f.ranks,
               f.node_rank * f.ranks, f.node_rank * f.ranks + f.ranks - 1, world, f.master_addr.c_str(), port);
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &sa, nullptr);
  std::vector<pid_t> pids;
  for (int local = 0; local < f.ranks; ++local) {
    const int rank = f.node_rank * f.ranks + local;
    const pid_t pid = fork();
    if (pid < 0) {
      for (pid_t p : pids) SignalRank(p, SIGTERM);  // the ranks already started
      throw std::runtime_error("nmc launch: fork failed");
    }
    if (pid == 0) {
      setpgid(0, 0);
      setenv("WORLD_SIZE", std::to_string(world).c_str(), 1);
      setenv("RANK", std::to_string(rank).c_str(), 1);
      setenv("LOCAL_RANK", std::to_string(local).c_str(), 1);
      setenv("LOCAL_WORLD_SIZE", std::to_string(f.ranks).c_str(), 1);
      setenv("MASTER_ADDR", f.master_addr.c_str(), 1);
      setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
      std::vector<char*> av;
      for (std::string& s : argv_s) av.push_back(s.data());
      av.push_back(nullptr);
      if (program == "/proc/self/exe")
        execv(program.c_str(), av.data());
      else
        execvp(program.c_str(), av.data());
      std::fprintf(stderr, "nmc launch: cannot run %s: %s\n", program.c_str(), std::strerror(errno));
      _exit(127);
    }
    setpgid(pid, pid);  // as the child does: whichever runs first
    pids.push_back(pid);
  }
  int status_out = 0, left = f.ranks;
  std::vector<bool> done(pids.size(), false);
  auto failed_at = std::chrono::steady_clock::time_point::max();
  bool terminated = false;
  while (left > 0) {
    if (g_forward) {
      for (size_t i = 0; i < pids.size(); ++i)
        if (!done[i]) SignalRank(pids[i], g_forward);
      g_forward = 0;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!terminated && now > failed_at) {
      std::fprintf(stderr, "nmc launch: the other ranks did not stop within %.0f s: terminating them\n",
                   f.grace_s);
      for (size_t i = 0; i < pids.size(); ++i)
        if (!done[i]) SignalRank(pids[i], SIGTERM);
      terminated = true;
    } else if (terminated && now > failed_at + std::chrono::seconds(10)) {
      for (size_t i = 0; i < pids.size(); ++i)  // a stopped or stuck rank ignores SIGTERM
        if (!done[i]) SignalRank(pids[i], SIGKILL);
      failed_at = std::chrono::steady_clock::time_point::max() - std::chrono::hours(1);
    }
    int st = 0;
    const pid_t p = waitpid(-1, &st, WNOHANG);
    if (p <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    for (size_t i = 0; i < pids.size(); ++i) {
      if (pids[i] != p) continue;
      done[i] = true;
      --left;
      SignalRank(p, SIGTERM);  // what the rank left running
      const int rank = f.node_rank * f.ranks + static_cast<int>(i);
      int code = 0;
      if (WIFSIGNALED(st)) {
        code = 128 + WTERMSIG(st);
        std::fprintf(stderr, "nmc launch: rank %d (pid %d) was killed by signal %d (%s)\n", rank, p,
                     WTERMSIG(st), strsignal(WTERMSIG(st)));
      } else if (WIFEXITED(st) && WEXITSTATUS(st) != 0) {
        code = WEXITSTATUS(st);
        std::fprintf(stderr, "nmc launch: rank %d (pid %d) exited with status %d\n", rank, p, code);
      }
      if (code != 0 && status_out == 0) {
        status_out = code;
        failed_at = std::chrono::steady_clock::now() +
                    std::chrono::milliseconds(static_cast<int64_t>(f.grace_s * 1000));
      }
    }
  }
  // What outlived its rank and SIGTERM: given 2 s, then killed.
  const auto stop_by = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  for (pid_t p : pids) {
    while (kill(-p, 0) == 0 && std::chrono::steady_clock::now() < stop_by)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    SignalRank(p, SIGKILL);
  }
  return status_out;
}

}  // namespace

void RegisterDistCommands(CLI::App* app) {
  {
    auto* cmd = app->add_subcommand(
        "launch", "run a command on N local ranks of a group (torchrun's variables set for each)");
    auto f = std::make_shared<LaunchFlags>();
    cmd->add_option("-n,--ranks", f->ranks, "ranks on this host")->capture_default_str()->check(CLI::Range(1, 1024));
    cmd->add_option("--nodes", f->nodes, "hosts in the group (one launch on each)")->capture_default_str()->check(CLI::Range(1, 4096));
    cmd->add_option("--node-rank", f->node_rank, "this host's index in [0, --nodes)")->capture_default_str();
    cmd->add_option("--master-addr", f->master_addr, "rank 0's host")->capture_default_str();
    cmd->add_option("--master-port", f->master_port, "rank 0's port (default: a free loopback port)")
        ->check(CLI::Range(1, 65535));
    cmd->add_option("--grace", f->grace_s, "seconds the other ranks get to stop after one fails")
        ->capture_default_str()
        ->check(CLI::Validator(
            [](std::string& s) {  // CLI::Range lets NaN through
              double v = 0;
              return CLI::detail::lexical_cast(s, v) && v >= 0 && v <= 86400 ? std::string()
                                                                             : "expected a number of seconds in [0, 86400]";
            },
            "SECONDS in [0, 86400]"));
    cmd->add_option("command", f->command, "-- then the nmc command (or a program) to run on each rank")
        ->required();
    cmd->prefix_command(false);
    cmd->callback([=] {
      const int rc = Launch(*f);
      if (rc != 0) std::exit(rc);
    });
  }
  {
    CLI::App* bench = app->get_subcommand("bench");
    auto* cmd = bench->add_subcommand(
        "allreduce", "all-reduce time of the sub-policy, master and PACMAN gradients over the group (JSON; "
                     "run under nmc launch)");
    auto df = std::make_shared<DistFlags>();
    auto preset = std::make_shared<std::string>("cpu");
    auto reps = std::make_shared<int>(20);
    AddDistFlags(cmd, df.get());
    cmd->add_option("--preset", *preset, "model sizes: cpu | paper")->capture_default_str();
    cmd->add_option("--reps", *reps, "timed all-reduces per model")->capture_default_str()->check(CLI::Range(1, 100000));
    cmd->callback([=] {
      const nn::PolicyConfig pc = nn::PolicyPreset(*preset);
      torch::set_num_threads(1);
      const std::unique_ptr<dist::Group> g = JoinGroup(ResolveDist(*df));
      if (!g) ThrowInputError("--world-size", "world_size", "the all-reduce needs a group of 2 or more ranks (nmc launch -n 2 -- bench allreduce)");
      auto time = [&](torch::nn::Module& m) {
        std::vector<torch::Tensor> ps = m.parameters();
        int64_t n = 0;
        for (torch::Tensor& p : ps) {
          p.mutable_grad() = torch::ones_like(p);
          n += p.numel();
        }
        g->AllReduceGradients(ps);  // warm-up
        g->Barrier();
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < *reps; ++i) g->AllReduceGradients(ps);
        const double s = SecondsSince(t0) / *reps;
        return Json{{"parameters", n}, {"megabytes", 4e-6 * n}, {"seconds_per_allreduce", s}};
      };
      nn::SubPolicies sub(pc);
      nn::MasterPolicy master(pc);
      nn::Pacman pacman(pc);
      const Json out = {{"ranks", g->size()},
                        {"preset", *preset},
                        {"backend", "gloo (c10d::ProcessGroupGloo), bucketed gradient all-reduce"},
                        {"subpolicies", time(*sub)},
                        {"master", time(*master)},
                        {"pacman", time(*pacman)}};
      if (g->main()) std::printf("%s\n", out.dump(2).c_str());
    });
  }
}

}  // namespace nmc::app
