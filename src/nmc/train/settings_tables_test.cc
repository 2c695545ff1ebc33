// Settings files written before the field tables (by daa4d49's binary, in
// testdata/settings_daa4d49: the tiny pipeline's dataset, checkpoint and
// report configs) still load, and every field they hold is written back with
// the same value (BcConfig has gained master_mid_step_points since); every
// table is listed, and the docs' markers are filled from the tables.
#include "nmc/train/settings_tables.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "nmc/core/check.h"
#include "nmc/core/json_util.h"

namespace nmc::train {
namespace {

const char* kOld = "src/nmc/train/testdata/settings_daa4d49";

TEST(SettingsTablesTest, OldSettingsFilesLoadAndWriteBackTheSameJson) {
  int checked = 0;
  // Tables added after daa4d49.
  const std::set<std::string> newer = {"DaggerConfig", "TaskEnvConfig", "DistConfig", "BootstrapConfig"};
  for (const SettingsTable& t : AllSettingsTables()) {
    if (newer.count(t.name)) continue;
    const std::string path = std::string(kOld) + "/" + t.name + ".json";
    ASSERT_TRUE(std::filesystem::exists(path)) << "no old settings file for " << t.name;
    Json old = LoadJsonFile(path);
    const Json back = t.round_trip(JsonReader(old, path));
    // A VQA checkpoint's config keeps its vocabulary beside the fields.
    old.erase("vocab");
    old.erase("answers");
    // Every old field keeps its value; fields added since may follow.
    const Json was = old.flatten(), now = back.flatten();
    for (auto it = was.begin(); it != was.end(); ++it)
      EXPECT_EQ(now.value(it.key(), Json()), it.value()) << t.name << " " << it.key();
    ++checked;
  }
  EXPECT_EQ(checked, 13);
}

TEST(SettingsTablesTest, EveryTableIsListedOnceWithHelpForEveryField) {
  std::set<std::string> names;
  for (const SettingsTable& t : AllSettingsTables()) {
    EXPECT_TRUE(names.insert(t.name).second) << t.name;
    EXPECT_FALSE(t.where.empty()) << t.name;
    for (const FieldInfo& f : t.fields) EXPECT_FALSE(f.help.empty()) << t.name << "." << f.name;
  }
  EXPECT_THROW(FindSettingsTable(AllSettingsTables(), "NoSuchConfig", "--name"), InputError);
}

TEST(SettingsTablesTest, MarkersAreFilledFromTheTables) {
  const std::string doc =
      "# RL\n\n<!-- settings:CurriculumConfig -->\nold table\n<!-- /settings -->\n\nafter\n";
  const std::string filled = FillSettingsMarkers(AllSettingsTables(), doc, "doc.md");
  EXPECT_EQ(filled.find("old table"), std::string::npos);
  EXPECT_NE(filled.find("| `threshold` | `0.4` | [0, 1] |"), std::string::npos) << filled;
  EXPECT_NE(filled.find("<!-- /settings -->\n\nafter\n"), std::string::npos);
  EXPECT_EQ(FillSettingsMarkers(AllSettingsTables(), filled, "doc.md"), filled) << "filling is idempotent";
  EXPECT_THROW(FillSettingsMarkers(AllSettingsTables(), "<!-- settings:Nope -->\n<!-- /settings -->", "d.md"), InputError);
  EXPECT_THROW(FillSettingsMarkers(AllSettingsTables(), "<!-- settings:RlConfig -->\n", "d.md"), InputError);
}

}  // namespace
}  // namespace nmc::train
