// The study report on a study folder that holds only the committed small
// study's Table 1 and dataset statistics: every row and the paired
// comparison on the page, each absent part named as missing, the images it
// counts linked, no machine path; a folder without a table is refused
// naming the file.
#include "nmc/eval/report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/html.h"
#include "nmc/core/json_util.h"
#include "nmc/core/test_files.h"
#include "nmc/task/table1.h"

namespace nmc::eval {
namespace {

namespace fs = std::filesystem;

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(ReportTest, AStudyWithOnlyItsTableShowsEveryRowAndNamesWhatIsMissing) {
  const std::string root = testing::FreshDir("nmc_report_test", "study");
  const std::string study = root + "/small";
  fs::create_directories(study + "/eval");
  const Json table = task::LoadTable1("results/small/eval/table1.json");  // the committed study's
  task::SaveTable1(study + "/eval/table1.json", table);
  fs::copy_file("results/small/stats.txt", study + "/stats.txt");

  const std::string out = root + "/report";
  const int images = WriteStudyReport(study, out, ReportOptions());
  const std::string page = ReadFile(out + "/index.html");
  ASSERT_FALSE(page.empty());
  for (const auto& [label, row] : table.at("rows").items()) EXPECT_NE(page.find(HtmlEscape(label)), std::string::npos) << label;
  EXPECT_NE(page.find("NMC (BC+A3C) against PACMAN (BC+REINFORCE), paired"), std::string::npos);
  EXPECT_NE(page.find("questions: 633 train"), std::string::npos) << "stats.txt is shown";
  // Parts the folder lacks are named, not dropped.
  for (const std::string& part : {"/fig3/fig3_exit-room.png", "/master.ckpt.eval.json", "/vqa_eval.json"})
    EXPECT_NE(page.find("missing: " + HtmlEscape(study + part)), std::string::npos) << part;
  // Every image counted is linked, and none of the absent ones.
  EXPECT_EQ(Count(page, "<img "), images);
  // The study is named by its folder; no other path of this machine.
  EXPECT_NE(page.find("Study <code>small</code>"), std::string::npos);
  for (const std::string& entry : ReportPageEntries())
    if (entry != "index.html") EXPECT_TRUE(!fs::exists(out + "/" + entry) || fs::is_directory(out + "/" + entry));
}

TEST(ReportTest, AFolderWithoutTableOneIsRefusedNamingIt) {
  const std::string root = testing::FreshDir("nmc_report_test", "empty");
  try {
    WriteStudyReport(root, root + "/report");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("eval/table1.json"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(root + "/report/index.html")) << "nothing written";
  fs::create_directories(root + "/eval");
  SaveJsonFile(root + "/eval/table1.json", Json{{"split", "test"}});
  try {
    WriteStudyReport(root, root + "/report");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rows"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nmc::eval
