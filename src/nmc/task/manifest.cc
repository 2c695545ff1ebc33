#include "nmc/task/manifest.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <iterator>

#include "nmc/core/binary_io.h"
#include "nmc/core/file_io.h"

namespace nmc::task {

std::string ModelRoleKind(const std::string& role) {
  if (role == "cnn" || role == "vqa") return role;
  if (role == "best_vqa") return "vqa";
  if (role == "best_pacman") return "pacman";
  for (const char* kind : {"master", "subpolicies"})
    if (role.size() > std::string(kind).size() &&
        role.compare(role.size() - std::string(kind).size(), std::string::npos, kind) == 0)
      return kind;
  if (role.rfind("pacman_", 0) == 0) return "pacman";
  NMC_CHECK_MSG(false, "unknown model role " << role);
  return "";
}

std::string ModelsManifest::Path(const std::string& role) const {
  const JsonReader r(manifest, dir + "/manifest.json");
  return dir + "/" + r.Field("models").Field(role).String("file");
}

bool ModelsManifest::Has(const std::string& role) const {
  return manifest.is_object() && manifest.contains("models") && manifest["models"].is_object() &&
         manifest["models"].contains(role);
}

std::vector<std::string> ModelsManifest::Roles() const {
  std::vector<std::string> roles(std::begin(kModelRoles), std::end(kModelRoles));
  for (const char* role : kBestRoles)
    if (Has(role)) roles.push_back(role);
  return roles;
}

namespace {

bool IsHex16(const std::string& s) {
  if (s.size() != 16) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

// A file name that stays inside the models directory.
void CheckPlainFileName(const JsonReader& r) {
  const std::string name = r.GetString();
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
      name.find('\0') != std::string::npos)
    r.Fail("must be a file name inside the models directory (no '/'), got \"" + name + "\"");
}

void CheckTableSummary(const JsonReader& t) {
  if (!t.json().is_object()) t.Fail("expected an object (Table 1's rows)");
  const JsonReader rows = t.Field("rows");
  if (!rows.json().is_object()) rows.Fail("expected an object of rows");
  for (const auto& [label, row] : rows.json().items())
    if (!row.is_object()) rows.Field(label).Fail("expected an object");
  if (t.Has("executor") && !t.Field("executor").json().is_object())
    t.Field("executor").Fail("expected an object (the executor's settings)");
}

// The best row: its label and agent, and exactly the roles that agent
// needs (best_vqa optional).
void CheckBest(const JsonReader& r, const JsonReader& models) {
  const bool has_best = r.Has("best") && !r.Field("best").json().is_null();
  std::vector<std::string> needed;
  if (has_best) {
    const JsonReader b = r.Field("best");
    if (!b.json().is_object()) b.Fail("expected an object (the best row on validation) or null");
    if (b.String("label").empty()) b.Field("label").Fail("must name the row");
    const std::string agent = b.String("agent");
    for (const std::string& role : BestPolicyRoles(agent)) needed.push_back("best_" + role);
    if (needed.empty()) b.Field("agent").Fail("must be \"nmc\" or \"pacman\", got \"" + agent + "\"");
    for (const std::string& role : needed)
      if (!models.json().contains(role)) models.Fail("has no " + role + ", which best." + agent + " needs");
    needed.push_back("best_vqa");
  }
  for (const char* role : kBestRoles)
    if (models.json().contains(role) && std::find(needed.begin(), needed.end(), role) == needed.end())
      models.Field(role).Fail(has_best ? "is not a role of the best row's agent"
                                       : "belongs to a best row, and the manifest has none");
}

}  // namespace

std::vector<std::string> BestPolicyRoles(const std::string& agent) {
  if (agent == "nmc") return {"master", "subpolicies"};
  if (agent == "pacman") return {"pacman"};
  return {};
}

ModelsManifest ParseModelsManifest(const Json& manifest, const std::string& dir,
                                   const std::string& source) {
  ModelsManifest m;
  m.dir = dir;
  m.manifest = manifest;
  const JsonReader r(m.manifest, source);
  if (!m.manifest.is_object()) r.Fail("expected an object");
  if (r.String("format") != "nmc-models") r.Field("format").Fail("must be \"nmc-models\"");
  if (r.Int32("version") != 1) r.Field("version").Fail("unsupported version");
  if (r.Has("code")) r.String("code");
  m.dataset = eqa::DatasetConfigFromJson(r.Field("dataset"));
  // The settings the models were trained under: an edit (num_headings 40
  // -> 8) would run them in another world than the one they learnt.
  if (r.Has("dataset_fnv1a64") &&
      HexChecksum(r.Field("dataset").json().dump()) != r.String("dataset_fnv1a64"))
    r.Field("dataset").Fail("was changed after shipping (dataset_fnv1a64 does not match): the "
                            "models were trained under the settings models ship recorded");
  const JsonReader models = r.Field("models");
  if (!models.json().is_object()) models.Fail("expected an object of roles");
  for (const auto& [role, entry] : models.json().items()) {
    bool known = false;
    for (const char* k : kModelRoles) known |= role == k;
    for (const char* k : kBestRoles) known |= role == k;
    if (!known) models.Field(role).Fail("is not a model role");
  }
  CheckBest(r, models);
  for (const std::string& role : m.Roles()) {
    const JsonReader e = models.Field(role);
    if (!e.json().is_object()) e.Fail("expected an object");
    CheckPlainFileName(e.Field("file"));
    const std::string kind = ModelRoleKind(role);
    if (e.String("kind") != kind)
      e.Field("kind").Fail("the " + role + " role holds a '" + kind +
                           "' model, not '" + e.String("kind") + "'");
    if (e.Int("bytes") < 0) e.Field("bytes").Fail("must be non-negative");
    if (!IsHex16(e.String("fnv1a64")))
      e.Field("fnv1a64").Fail("must be 16 lower-case hex digits (an FNV-1a checksum)");
  }
  // Roles may share a file (the best row's master is often NMC (BC+A3C)'s):
  // then they must record the same bytes.
  std::map<std::string, std::string> owner;  // file -> first role naming it
  for (const std::string& role : m.Roles()) {
    const JsonReader e = models.Field(role);
    const auto [it, fresh] = owner.emplace(e.String("file"), role);
    if (fresh) continue;
    const JsonReader first = models.Field(it->second);
    if (e.String("fnv1a64") != first.String("fnv1a64") || e.Int("bytes") != first.Int("bytes"))
      e.Field("file").Fail("names the file of role " + it->second + " with another size or checksum");
  }
  if (r.Has("table1") && !r.Field("table1").json().is_null()) CheckTableSummary(r.Field("table1"));
  if (r.Has("regression")) {
    const JsonReader reg = r.Field("regression");
    if (!reg.json().is_null() && !reg.json().is_object())
      reg.Fail("expected an object (the answers models ship recorded) or null");
  }
  return m;
}

ModelsManifestWriter::ModelsManifestWriter(const std::string& code, const std::string& study,
                                           const std::string& dataset_json_bytes,
                                           const Json& dataset_json,
                                           const std::string& dataset_json_path) {
  manifest_ = {{"format", "nmc-models"}, {"version", 1}, {"code", code}, {"study", study},
               {"dataset", JsonReader(dataset_json, dataset_json_path).Field("config").json()},
               {"dataset_checksum", HexChecksum(dataset_json_bytes)}};
  manifest_["dataset_fnv1a64"] = HexChecksum(manifest_["dataset"].dump());
  manifest_["regression"] = nullptr;
}

std::string ModelsManifestWriter::AddModel(const std::string& role, const std::string& kind,
                                           const std::string& from, const std::string& original,
                                           const std::string& bytes) {
  const std::string name = role + ".ckpt";
  std::string shared;
  for (const auto& [other, other_bytes] : shipped_)
    if (other_bytes == bytes) shared = other;
  manifest_["models"][role] = {{"file", shared.empty() ? name : shared},
                               {"kind", kind},
                               {"from", from},
                               {"from_fnv1a64", HexChecksum(original)},
                               {"fnv1a64", HexChecksum(bytes)},
                               {"bytes", bytes.size()}};
  if (!shared.empty()) return "";
  shipped_.emplace_back(name, bytes);
  shipped_bytes_ += static_cast<int64_t>(bytes.size());
  return name;
}

void ModelsManifestWriter::SetTable1(const Json& summary, const std::string& table_path,
                                     const std::string& best_label, const std::string& best_agent) {
  const JsonReader rows = JsonReader(summary, table_path).Field("rows");
  for (auto it = rows.json().begin(); it != rows.json().end(); ++it)
    if (!it.value().is_object()) rows.Field(it.key()).Fail("expected an object");
  if (!best_label.empty()) {
    if (!rows.Has(best_label))
      ThrowInputError("--best", "", "'" + best_label + "' is not a row of " + table_path);
    const Json& row = rows.json()[best_label];
    if (row.contains("agent") && row["agent"] != best_agent)
      ThrowInputError("--best-agent", best_agent,
                      "row '" + best_label + "' of " + table_path + " was run by agent " +
                          row["agent"].dump() + ", not this one");
  }
  manifest_["table1"] = summary;
}

void ModelsManifestWriter::SetBest(const std::string& label, const std::string& agent,
                                   const Json& selection) {
  manifest_["best"] = {{"label", label}, {"agent", agent}, {"selection", selection}};
}

void ModelsManifestWriter::SetQuestionOnlyBaseline(double pct, const std::string& source) {
  manifest_["baselines"] = {{"split", "test"}, {"question_only_pct", pct}, {"source", source}};
}

void ModelsManifestWriter::Save(const std::string& dir) const {
  ParseModelsManifest(manifest_, dir, dir + "/manifest.json (being written)");
  SaveJsonFile(dir + "/manifest.json", manifest_);
}

ModelsManifest LoadModelsManifest(const std::string& dir, bool verify) {
  const std::string path = dir + "/manifest.json";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    ThrowInputError(path, "", "not found: --models must name a models directory (one that "
                              "nmc models ship wrote)");
  ModelsManifest m = ParseModelsManifest(LoadJsonFile(path), dir, path);
  if (!verify) return m;
  const JsonReader models = JsonReader(m.manifest, path).Field("models");
  for (const std::string& role : m.Roles()) {
    const JsonReader e = models.Field(role);
    const std::string file = m.Path(role);
    if (!std::filesystem::is_regular_file(file, ec))
      e.Field("file").Fail("file " + file + " is missing");
    const std::string bytes = ReadFile(file);
    if (static_cast<int64_t>(bytes.size()) != e.Int("bytes") ||
        HexChecksum(bytes) != e.String("fnv1a64"))
      ThrowInputError(file, "fnv1a64", "does not match " + path + " (damaged or replaced)");
  }
  return m;
}

}  // namespace nmc::task
