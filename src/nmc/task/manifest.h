// The shipped models' manifest (models/manifest.json), read without
// LibTorch so that it is fuzzed (fuzz/manifest_fuzz.cc):
//   {"format": "nmc-models", "version": 1, "code": ..., "dataset": {config},
//    "dataset_fnv1a64": ..., "models": {"<role>": {"file", "kind",
//    "fnv1a64", "bytes", ...}, ...}, "best": {...}, "table1": {...},
//    "regression": {...}}
// with one entry per role of kModelRoles (and the best row's, kBestRoles).
// `nmc models ship` writes it through ModelsManifestWriter below.
#ifndef NMC_TASK_MANIFEST_H_
#define NMC_TASK_MANIFEST_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/eqa/dataset.h"

namespace nmc::task {

// The roles a models directory holds, and the checkpoint kind of each.
inline constexpr const char* kModelRoles[] = {
    "cnn",           "vqa",           "nmc_bc_master", "nmc_bc_subpolicies",
    "nmc_rl_master", "nmc_rl_subpolicies", "pacman_bc", "pacman_rl"};
// The roles of the best row on validation (beyond the paper; optional):
// the manifest's "best" object {"label", "agent": "nmc" | "pacman",
// "selection": {...}} names it, and its policies are best_master and
// best_subpolicies (nmc) or best_pacman, with best_vqa when it answers with
// a VQA model of its own.
inline constexpr const char* kBestRoles[] = {"best_master", "best_subpolicies", "best_pacman",
                                             "best_vqa"};
// The policy models a best row's agent needs, without the "best_" prefix:
// {"master", "subpolicies"} for "nmc", {"pacman"} for "pacman" (best_vqa is
// optional for both); empty for any other agent.
std::vector<std::string> BestPolicyRoles(const std::string& agent);
// "cnn", "vqa", "master", "subpolicies" or "pacman".
std::string ModelRoleKind(const std::string& role);

struct ModelsManifest {
  std::string dir;
  Json manifest;
  eqa::DatasetConfig dataset;  // the training houses' settings (generator, agent)
  // The file of a role (dir/<file>); throws InputError naming the manifest if
  // the role is absent.
  std::string Path(const std::string& role) const;
  // kModelRoles, then the best row's roles the manifest holds.
  std::vector<std::string> Roles() const;
  bool Has(const std::string& role) const;
};

// Checks every field of a parsed manifest (`source` names it in errors):
// format and version, the dataset settings and their recorded checksum,
// each role's entry (a plain file name inside the directory, the role's
// checkpoint kind, a size and a 16-digit checksum), the best row (its
// label, its agent and the roles that agent needs; no other roles), the
// Table 1 summary's rows and the regression record's shape. Throws InputError naming the
// field; reads no other file.
ModelsManifest ParseModelsManifest(const Json& manifest, const std::string& dir,
                                   const std::string& source);

// Reads `dir`/manifest.json and parses it; with `verify`, also checks every
// model file's size and checksum (InputError naming the file on a mismatch).
ModelsManifest LoadModelsManifest(const std::string& dir, bool verify = true);

// The manifest's writer: the fields ParseModelsManifest reads, filled in
// the order `nmc models ship` learns them, and checked by it on Save.
class ModelsManifestWriter {
 public:
  // `dataset_json` is the study's dataset.json (its bytes and its parse).
  ModelsManifestWriter(const std::string& code, const std::string& study,
                       const std::string& dataset_json_bytes, const Json& dataset_json,
                       const std::string& dataset_json_path);
  // A role's model, shipped as `bytes` (the checkpoint without optimizer
  // state) made from `original` (the study's file `from`). A role whose
  // bytes equal an earlier role's names that role's file and is not
  // written again. Returns the file name to write, or "" if shared.
  std::string AddModel(const std::string& role, const std::string& kind, const std::string& from,
                       const std::string& original, const std::string& bytes);
  // The Table 1 summary (task::Table1Summary, read from `table_path`). With
  // a best row: `best_label` must be a row of it, run by `best_agent`
  // (InputError naming --best / --best-agent otherwise).
  void SetTable1(const Json& summary, const std::string& table_path, const std::string& best_label,
                 const std::string& best_agent);
  // The best row: its label, agent and how it was chosen (null: not said).
  void SetBest(const std::string& label, const std::string& agent, const Json& selection);
  // The question-only baseline on the test split, in percent.
  void SetQuestionOnlyBaseline(double pct, const std::string& source);
  // What the shipped models answer on the demo house (eval::DemoRecord).
  void SetRegression(const Json& record) { manifest_["regression"] = record; }
  // Checks the manifest (ParseModelsManifest, models in `dir`) and writes
  // dir/manifest.json atomically.
  void Save(const std::string& dir) const;
  const Json& json() const { return manifest_; }
  int64_t shipped_bytes() const { return shipped_bytes_; }

 private:
  Json manifest_;
  std::vector<std::pair<std::string, std::string>> shipped_;  // file name, bytes
  int64_t shipped_bytes_ = 0;
};

}  // namespace nmc::task

#endif  // NMC_TASK_MANIFEST_H_
