// The shipped models' manifest reader: every field checked before any
// model is loaded (task/manifest.h).
#include "nmc/task/manifest.h"

#include <gtest/gtest.h>

#include <string>

#include "nmc/core/binary_io.h"
#include "nmc/core/check.h"

namespace nmc::task {
namespace {

Json GoodManifest() {
  Json m = {{"format", "nmc-models"}, {"version", 1},
            {"dataset", eqa::DatasetConfigToJson(eqa::DatasetConfig())}};
  m["dataset_fnv1a64"] = HexChecksum(m["dataset"].dump());
  for (const char* role : kModelRoles)
    m["models"][role] = {{"file", std::string(role) + ".ckpt"},
                         {"kind", ModelRoleKind(role)},
                         {"fnv1a64", HexChecksum(role)},
                         {"bytes", 3}};
  return m;
}

// The message of the InputError that parsing `m` throws ("" if none).
std::string ParseError(const Json& m) {
  try {
    ParseModelsManifest(m, "models", "models/manifest.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ManifestTest, RolesHaveTheirCheckpointKinds) {
  EXPECT_EQ(ModelRoleKind("cnn"), "cnn");
  EXPECT_EQ(ModelRoleKind("nmc_rl_master"), "master");
  EXPECT_EQ(ModelRoleKind("nmc_bc_subpolicies"), "subpolicies");
  EXPECT_EQ(ModelRoleKind("pacman_bc"), "pacman");
}

TEST(ManifestTest, AGoodManifestParsesAndNamesItsFiles) {
  EXPECT_EQ(ParseError(GoodManifest()), "");
  const ModelsManifest m = ParseModelsManifest(GoodManifest(), "models", "m.json");
  EXPECT_EQ(m.Path("vqa"), "models/vqa.ckpt");
}

TEST(ManifestTest, RefusesEachBadFieldNamingIt) {
  Json m = GoodManifest();
  m["models"]["cnn"]["file"] = "../../etc/passwd";
  EXPECT_NE(ParseError(m).find("models.cnn.file"), std::string::npos) << ParseError(m);
  m = GoodManifest();
  m["models"]["pacman_rl"]["kind"] = "master";  // swapped files
  EXPECT_NE(ParseError(m).find("models.pacman_rl.kind"), std::string::npos) << ParseError(m);
  m = GoodManifest();
  m["models"].erase("vqa");
  EXPECT_NE(ParseError(m).find("vqa"), std::string::npos);
  m = GoodManifest();
  m["models"]["vqa"]["fnv1a64"] = "xyz";
  EXPECT_NE(ParseError(m).find("models.vqa.fnv1a64"), std::string::npos);
  m = GoodManifest();
  m["dataset"]["planner"] = 5;  // a nested object replaced by a scalar
  EXPECT_NE(ParseError(m).find("dataset"), std::string::npos);
  m = GoodManifest();
  m["dataset"]["agent"]["num_headings"] = 8;  // edited after shipping
  EXPECT_NE(ParseError(m).find("dataset_fnv1a64"), std::string::npos);
  m = GoodManifest();
  m["table1"] = {{"rows", 5}};
  EXPECT_NE(ParseError(m).find("table1.rows"), std::string::npos);
  m = GoodManifest();
  m["regression"] = "x";
  EXPECT_NE(ParseError(m).find("regression"), std::string::npos);
  EXPECT_NE(ParseError(Json::array()).find("expected an object"), std::string::npos);
}

}  // namespace
}  // namespace nmc::task
