#include <algorithm>
#include "apps/nmc/common.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "nmc/core/file_io.h"

#include "nmc/core/check.h"
#include "nmc/sim/house_io.h"

namespace nmc::app {

Json Settings::ToJson() const {
  return Json{{"agent", sim::AgentConfigToJson(agent)},
              {"generator", sim::GeneratorConfigToJson(generator)}};
}

void AddSettingsFlags(CLI::App* cmd, SettingsFlags* flags) {
  cmd->add_option("--config", flags->config_path,
                  "JSON settings file {\"agent\": {...}, \"generator\": {...}}");
  cmd->add_option("--set", flags->sets,
                  "override one setting, e.g. --set agent.step_m=0.25 (nmc settings show AgentConfig, GeneratorConfig)")
      ->take_all();
}

namespace {
Settings FromJson(const Json& j, const std::string& source) {
  const JsonReader r(j, source);
  if (!j.is_object()) r.Fail("expected an object");
  Settings s;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "agent") s.agent = sim::AgentConfigFromJson(r.Field("agent"));
    else if (it.key() == "generator")
      s.generator = sim::GeneratorConfigFromJson(r.Field("generator"));
    else r.Field(it.key()).Fail("unknown settings section (expected agent or generator)");
  }
  return s;
}
}  // namespace

Settings ResolveSettings(const SettingsFlags& flags) {
  Json j = Settings().ToJson();
  if (!flags.config_path.empty()) {
    const Json file = LoadJsonFile(flags.config_path);
    FromJson(file, flags.config_path);  // validates with file and field names
    j.merge_patch(file);
  }
  ApplySetOverrides(&j, flags.sets);
  return FromJson(j, flags.sets.empty() ? flags.config_path : "--set flags");
}

void ApplySetOverrides(Json* j, const std::vector<std::string>& sets) {
  for (const std::string& set : sets) {
    const std::string source = "--set " + set;
    const size_t eq = set.find('=');
    if (eq == std::string::npos || eq == 0)
      ThrowInputError(source, "", "expected key=value (key may be a.b.c)");
    const std::string path = set.substr(0, eq);
    Json* node = j;
    size_t start = 0;
    for (;;) {
      const size_t dot = path.find('.', start);
      const std::string part = path.substr(start, dot == std::string::npos ? dot : dot - start);
      if (!node->is_object() || !node->contains(part))
        ThrowInputError(source, path.substr(0, dot), "unknown setting");
      node = &(*node)[part];
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    const std::string value = set.substr(eq + 1);
    try {
      *node = Json::parse(value);
    } catch (const Json::out_of_range&) {  // 1e400
      ThrowInputError(source, path, "number out of range");
    } catch (const Json::parse_error&) {
      // A string setting may be given bare: --set warm_start=none.
      if (!node->is_string()) ThrowInputError(source, path, "value is not a number or JSON literal");
      *node = value;
    }
  }
}

void CheckOutPath(const std::string& path, const std::string& flag) {
  CheckOutputFile(path, flag);
  const std::filesystem::path p(path);
  CheckWritableDir(p.has_parent_path() ? p.parent_path().string() : ".", flag);
}

CLI::Option* AddSeedOption(CLI::App* cmd, const std::string& name, uint64_t* seed,
                           const std::string& description) {
  const CLI::Validator seed_range(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        if (digits) {
          errno = 0;
          (void)std::strtoull(text.c_str(), nullptr, 10);
          if (errno != ERANGE) return "";
        }
        return "'" + text + "' is not a seed: give an integer from 0 to 18446744073709551615";
      },
      "SEED", "seed");
  return cmd->add_option(name, *seed, description)->capture_default_str()->check(seed_range);
}

namespace {

// The files `out` stands for when it is a checkpoint.
constexpr const char* kCheckpointSiblings[] = {"", ".json", ".last", ".history.json", ".eval.json"};

// The files an input stands for: a dataset directory its files (and its
// houses/ folder), anything else itself and the files its training run
// wrote beside it (report, resume state, history; not .eval.json, which
// `eval master` writes for its input).
std::vector<std::string> FilesOfInput(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(path, ec) || !fs::exists(fs::path(path) / "dataset.json", ec)) {
    std::vector<std::string> files;
    for (const char* suffix : kCheckpointSiblings)
      if (std::strcmp(suffix, ".eval.json") != 0) files.push_back(path + suffix);
    return files;
  }
  std::vector<std::string> files = {path};
  for (const char* f : {"dataset.json", "questions.json", "plans.json", "vocab.json", "paths.bin"})
    files.push_back((fs::path(path) / f).string());
  return files;
}

void CheckNotAnInput(const std::vector<FileFlag>& inputs, const FileFlag& out) {
  namespace fs = std::filesystem;
  for (const FileFlag& in : inputs) {
    if (in.path.empty()) continue;
    for (const std::string& file : FilesOfInput(in.path))
      for (const char* suffix : kCheckpointSiblings)
        if (SameFile(out.path + suffix, file))
          ThrowInputError(out.flag, out.path + suffix,
                          "is the same file as " + in.flag + " " + file +
                              "; writing it would replace an input: give another " + out.flag);
    const fs::path parent = fs::path(out.path).parent_path();
    if (SameFile(parent.empty() ? "." : parent.string(), (fs::path(in.path) / "houses").string()))
      ThrowInputError(out.flag, out.path,
                      "is inside the houses of " + in.flag + " " + in.path + ": give another " + out.flag);
  }
}

}  // namespace

std::vector<OutputLock> ClaimOutputs(const std::vector<FileFlag>& inputs,
                                     const std::vector<FileFlag>& outputs) {
  std::vector<OutputLock> locks;
  for (const FileFlag& out : outputs) {
    // An empty optional output (--json, --traces) is one not asked for; an
    // empty --out is a mistake to name now, not after the work.
    if (out.path.empty() && out.flag == "--out") ThrowInputError("--out", "", "is empty: name the output");
    if (out.path.empty()) continue;
    CheckOutPath(out.path, out.flag);
    CheckNotAnInput(inputs, out);
    for (const FileFlag& other : outputs)
      if (&other != &out && !other.path.empty() && other.flag != out.flag && SameFile(other.path, out.path))
        ThrowInputError(out.flag, out.path, "is also given as " + other.flag);
  }
  for (const FileFlag& out : outputs)
    if (!out.path.empty()) locks.emplace_back(out.path, out.flag);
  return locks;
}

CLI::Option* AddDataFlag(CLI::App* cmd, std::string* data, const std::string& help) {
  return cmd->add_option("--data", *data, help)->required();
}

CLI::Option* AddCnnFlag(CLI::App* cmd, std::string* cnn, const std::string& help) {
  return cmd->add_option("--cnn", *cnn, help)->capture_default_str();
}

std::vector<OutputLock> ClaimOutputDir(const std::vector<FileFlag>& inputs, const FileFlag& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir.path, ec)) {
    CheckWritableDir(dir.path, dir.flag);
  } else {
    // Nothing is created before the work is done: the nearest folder that
    // exists above it must be one we can create it in.
    fs::path up = fs::absolute(fs::path(dir.path), ec).parent_path();
    while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path()) up = up.parent_path();
    if (!fs::is_directory(up, ec))
      ThrowInputError(dir.flag, dir.path, up.string() + " is not a directory");
    if (access(up.c_str(), W_OK | X_OK) != 0)
      ThrowInputError(dir.flag, dir.path, "cannot be created in " + up.string() + ": " +
                                              std::strerror(errno));
  }
  // The command replaces what the folder holds, so no input may lie in it.
  fs::path out_dir = fs::weakly_canonical(fs::absolute(fs::path(dir.path), ec), ec);
  if (out_dir.filename().empty()) out_dir = out_dir.parent_path();  // "models/"
  for (const FileFlag& in : inputs) {
    if (in.path.empty()) continue;
    if (SameFile(dir.path, in.path))
      ThrowInputError(dir.flag, dir.path, "is the same as " + in.flag + "; give another " + dir.flag);
    const fs::path p = fs::weakly_canonical(fs::absolute(fs::path(in.path), ec), ec);
    auto [d, q] = std::mismatch(out_dir.begin(), out_dir.end(), p.begin(), p.end());
    if (d == out_dir.end() && !out_dir.empty())
      ThrowInputError(dir.flag, dir.path, "holds " + in.flag + " (" + in.path + "), which the command would replace; give another " + dir.flag);
  }
  std::vector<OutputLock> locks;
  std::string p = dir.path;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  locks.emplace_back(p, dir.flag);
  return locks;
}

std::string ResolveModelsDir(const std::string& given, const std::string& flag) {
  namespace fs = std::filesystem;
  if (!given.empty()) return given;
  std::vector<std::string> tried = {"models"};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back((exe.parent_path().parent_path() / "share/nmc/models").string());
#ifdef NMC_SOURCE_MODELS_DIR
  tried.push_back(NMC_SOURCE_MODELS_DIR);
#endif
  for (const std::string& dir : tried)
    if (fs::exists(fs::path(dir) / "manifest.json", ec)) {
      std::fprintf(stderr, "models: %s\n", dir.c_str());  // which ones, since none was given
      return dir;
    }
  std::string list;
  for (const std::string& dir : tried) list += (list.empty() ? "" : ", ") + dir;
  ThrowInputError(flag, "", "no shipped models found (looked for manifest.json in " + list +
                                "): give --models DIR, or install nmc (cmake --install)");
}

bool KeepFinishedReport(const std::string& checkpoint, bool finished) {
  if (!finished || !std::filesystem::exists(checkpoint + ".json")) return false;
  std::printf("%s: already trained to its settings' length; kept %s.json (--fresh retrains)\n",
              checkpoint.c_str(), checkpoint.c_str());
  return true;
}

void RefuseLostResumeState(const std::string& checkpoint, const std::string& state, bool fresh) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fresh || fs::exists(state, ec) || !fs::exists(checkpoint, ec) || !fs::exists(checkpoint + ".json", ec))
    return;
  ThrowInputError(state, "", "is missing while " + checkpoint + " and its report are there: whether that "
                                 "run finished cannot be told; --fresh trains it again (replacing it), or "
                                 "give another --out");
}

sim::House HouseFromFlags(const std::string& path, uint64_t seed,
                          const Settings& settings) {
  if (!path.empty()) return sim::LoadHouse(path);
  return sim::GenerateHouse(seed, settings.generator);
}

void WriteRunConfig(const std::string& dir, const Settings& settings,
                    const Json& extra) {
  Json j = settings.ToJson();
  j["run"] = extra;
  SaveJsonFile(dir + "/config.json", j);
}

void AddPrintConfigFlag(CLI::App* cmd, bool* print) {
  cmd->add_flag("--print-config", *print,
                "print the resolved settings (flags and every default) as JSON and exit without "
                "reading any input");
}

bool PrintConfig(bool print, const Json& config) {
  if (print) std::printf("%s\n", config.dump(1).c_str());
  return print;
}

}  // namespace nmc::app
