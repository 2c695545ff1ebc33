// The shipped models' manifest reader: every field checked before any
// model is loaded (task/manifest.h).
#include "nmc/task/manifest.h"

#include <gtest/gtest.h>

#include <iterator>
#include <string>
#include <vector>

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
  EXPECT_EQ(ModelRoleKind("best_master"), "master");
  EXPECT_EQ(ModelRoleKind("best_subpolicies"), "subpolicies");
  EXPECT_EQ(ModelRoleKind("best_pacman"), "pacman");
  EXPECT_EQ(ModelRoleKind("best_vqa"), "vqa");
}

// GoodManifest with a best row of `agent` and these roles.
Json WithBest(const std::string& agent, const std::vector<std::string>& roles) {
  Json m = GoodManifest();
  m["best"] = {{"label", "NMC (BC+DAgger)"}, {"agent", agent}, {"selection", nullptr}};
  for (const std::string& role : roles)
    m["models"][role] = {{"file", role + ".ckpt"}, {"kind", ModelRoleKind(role)},
                         {"fnv1a64", HexChecksum(role)}, {"bytes", 3}};
  return m;
}

TEST(ManifestTest, ABestRowNeedsExactlyItsAgentsRoles) {
  EXPECT_EQ(ParseError(WithBest("nmc", {"best_master", "best_subpolicies"})), "");
  EXPECT_EQ(ParseError(WithBest("nmc", {"best_master", "best_subpolicies", "best_vqa"})), "");
  EXPECT_EQ(ParseError(WithBest("pacman", {"best_pacman"})), "");
  const ModelsManifest m = ParseModelsManifest(WithBest("pacman", {"best_pacman", "best_vqa"}), "models", "m");
  EXPECT_EQ(m.Roles().size(), std::size(kModelRoles) + 2);
  EXPECT_TRUE(m.Has("best_vqa"));
  EXPECT_EQ(m.Path("best_pacman"), "models/best_pacman.ckpt");

  EXPECT_NE(ParseError(WithBest("nmc", {"best_master"})).find("best_subpolicies"), std::string::npos);
  EXPECT_NE(ParseError(WithBest("pacman", {"best_pacman", "best_master"})).find("models.best_master"),
            std::string::npos);
  EXPECT_NE(ParseError(WithBest("forward", {"best_pacman"})).find("best.agent"), std::string::npos);
  Json m2 = WithBest("pacman", {"best_pacman"});
  m2["best"]["label"] = "";
  EXPECT_NE(ParseError(m2).find("best.label"), std::string::npos);
  m2 = WithBest("pacman", {"best_pacman"});
  m2.erase("best");  // its models left behind
  EXPECT_NE(ParseError(m2).find("models.best_pacman"), std::string::npos);
  m2 = GoodManifest();
  m2["models"]["extra"] = m2["models"]["vqa"];
  EXPECT_NE(ParseError(m2).find("models.extra"), std::string::npos);
}

// Roles with the same bytes share one file; a role naming another's file
// with other bytes is refused.
TEST(ManifestTest, RolesWithTheSameBytesShareAFile) {
  Json m = WithBest("nmc", {"best_master", "best_subpolicies"});
  m["models"]["best_master"] = m["models"]["nmc_rl_master"];
  EXPECT_EQ(ParseError(m), "");
  EXPECT_EQ(ParseModelsManifest(m, "models", "m").Path("best_master"), "models/nmc_rl_master.ckpt");
  m["models"]["best_master"]["fnv1a64"] = HexChecksum("other");
  EXPECT_NE(ParseError(m).find("names the file of role"), std::string::npos) << ParseError(m);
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
