// Fuzzes the shipped models' manifest reader as `nmc demo`, `nmc ask` and
// `nmc eval eqa --models` use it: task::LoadModelsManifest with checksum
// verification, on a scratch directory that holds one small file per role
// (so a manifest that names them reaches the size and checksum checks).
#include "fuzz/fuzz_common.h"
#include "nmc/core/binary_io.h"
#include "nmc/core/json_util.h"
#include "nmc/task/manifest.h"

namespace {

std::string ModelBytes(const std::string& role) { return "model " + role; }

nmc::Json SeedManifest() {
  nmc::Json m = {{"format", "nmc-models"}, {"version", 1}, {"code", "abc1234"},
                 {"dataset", nmc::eqa::DatasetConfigToJson(nmc::eqa::DatasetConfig())}};
  m["dataset_fnv1a64"] = nmc::HexChecksum(m["dataset"].dump());
  for (const char* role : nmc::task::kModelRoles) {
    const std::string bytes = ModelBytes(role);
    m["models"][role] = {{"file", std::string(role) + ".ckpt"},
                         {"kind", nmc::task::ModelRoleKind(role)},
                         {"fnv1a64", nmc::HexChecksum(bytes)},
                         {"bytes", bytes.size()}};
  }
  m["table1"] = {{"split", "test"},
                 {"rows", {{"NMC (BC)", {{"T-10", {{"accuracy", 40.0}}}}}}},
                 {"executor", nmc::Json::object()}};
  m["regression"] = {{"house_seed", 900001}, {"answers", nmc::Json::array()}};
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string seeds = nmc::fuzz::SeedDir();
  if (seeds.empty()) return 0;
  nmc::fuzz::WriteSeed(seeds, "manifest.json", SeedManifest().dump(1));
  nmc::Json no_table = SeedManifest();
  no_table.erase("table1");
  no_table.erase("dataset_fnv1a64");
  nmc::fuzz::WriteSeed(seeds, "manifest_old.json", no_table.dump());
  nmc::Json best = SeedManifest();  // a best row on validation with its own VQA model
  best["best"] = {{"label", "PACMAN (BC+DAgger)"}, {"agent", "pacman"}, {"selection", nullptr}};
  for (const char* role : {"best_pacman", "best_vqa"}) {
    const std::string bytes = ModelBytes(role);
    best["models"][role] = {{"file", std::string(role) + ".ckpt"},
                            {"kind", nmc::task::ModelRoleKind(role)},
                            {"fnv1a64", nmc::HexChecksum(bytes)},
                            {"bytes", bytes.size()}};
  }
  nmc::fuzz::WriteSeed(seeds, "manifest_best.json", best.dump(1));
  std::exit(0);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = [] {
    const std::string d = nmc::fuzz::Scratch() + "/models";
    nmc::MakeDirs(d);
    for (const char* role : nmc::task::kModelRoles)
      nmc::WriteFileAtomic(d + "/" + role + ".ckpt", ModelBytes(role));
    for (const char* role : nmc::task::kBestRoles)
      nmc::WriteFileAtomic(d + "/" + role + ".ckpt", ModelBytes(role));
    return d;
  }();
  nmc::fuzz::ExpectOnlyInputErrors([&] {
    nmc::WriteFileAtomic(dir + "/manifest.json",
                         std::string(reinterpret_cast<const char*>(data), size));
    const nmc::task::ModelsManifest m = nmc::task::LoadModelsManifest(dir, true);
    for (const std::string& role : m.Roles()) m.Path(role);
  });
  return 0;
}
