// Table 1's files (task/table1.h): the summary and its gzip sidecar read
// back as the one document that was written, and every mismatch between
// the two is refused naming the file.
#include "nmc/task/table1.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/gzip.h"
#include "nmc/core/test_files.h"

namespace nmc::task {
namespace {

std::string Dir(const std::string& name) { return testing::FreshDir("table1", name); }

// A two-row table as nmc eval eqa writes it, per-episode columns in place.
Json SampleTable() {
  Json t = {{"split", "test"}, {"executor", {{"max_actions", 100}}}};
  for (const char* label : {"NMC (BC)", "random"}) {
    Json row = {{"agent", label}, {"dataset", "abc"}, {"split", "test"}, {"episodes", 2}};
    for (const char* k : {"T-10", "T-50"})
      row[k] = {{"accuracy", 50.0},
                {"ci95", {{"accuracy", {{"lo", 10.0}, {"hi", 90.0}, {"mean", 50.0}, {"n", 2}}}}},
                {"episodes",
                 {{"question", {3, 7}}, {"dT", {1.25, 0.5}}, {"correct", {1, 0}},
                  {"calls", {{"end", {"answer", "cap"}}, {"calls", Json::array({Json::array(), Json::array()})}}}}}};
    t["rows"][label] = row;
  }
  return t;
}

using testing::ErrorOf;

TEST(Table1Test, SummaryAndSidecarReadBackAsTheTableWritten) {
  const std::string dir = Dir("roundtrip");
  const Json t = SampleTable();
  SaveTable1(dir + "/table1.json", t);
  ASSERT_TRUE(std::filesystem::exists(dir + "/table1.episodes.json.gz"));
  EXPECT_EQ(LoadTable1(dir + "/table1.json"), t);
  // The summary on disk holds no episodes; it names its sidecar.
  const Json summary = LoadJsonFile(dir + "/table1.json");
  EXPECT_FALSE(summary["rows"]["random"]["T-10"].contains("episodes"));
  EXPECT_EQ(summary["episodes_file"]["path"], "table1.episodes.json.gz");
  EXPECT_EQ(Table1Summary(t)["rows"], summary["rows"]);
  // Written twice, the same bytes (no time in the gzip header).
  const std::string first = ReadFile(dir + "/table1.episodes.json.gz");
  SaveTable1(dir + "/table1.json", LoadTable1(dir + "/table1.json"));
  EXPECT_EQ(ReadFile(dir + "/table1.episodes.json.gz"), first);
}

TEST(Table1Test, AnInlineTableReadsAsItIs) {
  const std::string dir = Dir("inline");
  SaveJsonFile(dir + "/table1.json", SampleTable());
  EXPECT_EQ(LoadTable1(dir + "/table1.json"), SampleTable());
}

TEST(Table1Test, ATableWithoutEpisodesWritesNoSidecarAndRemovesAStaleOne) {
  const std::string dir = Dir("summary_only");
  SaveTable1(dir + "/table1.json", SampleTable());
  SaveTable1(dir + "/table1.json", Table1Summary(SampleTable()));
  EXPECT_FALSE(std::filesystem::exists(dir + "/table1.episodes.json.gz"));
  EXPECT_EQ(LoadTable1(dir + "/table1.json"), Table1Summary(SampleTable()));
}

TEST(Table1Test, AMissingOrForeignSidecarIsRefusedNamingIt) {
  const std::string a = Dir("a"), b = Dir("b");
  SaveTable1(a + "/table1.json", SampleTable());
  Json other = SampleTable();
  other["rows"]["random"]["T-10"]["episodes"]["dT"] = {9.0, 9.0};
  SaveTable1(b + "/table1.json", other);
  // Another run's sidecar beside this summary.
  std::filesystem::copy_file(b + "/table1.episodes.json.gz", a + "/table1.episodes.json.gz",
                             std::filesystem::copy_options::overwrite_existing);
  std::string e = ErrorOf([&] { LoadTable1(a + "/table1.json"); });
  EXPECT_NE(e.find("table1.episodes.json.gz"), std::string::npos) << e;
  EXPECT_NE(e.find("different runs"), std::string::npos) << e;
  std::filesystem::remove(a + "/table1.episodes.json.gz");
  e = ErrorOf([&] { LoadTable1(a + "/table1.json"); });
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  // A pointer outside the table's directory.
  Json s = LoadJsonFile(b + "/table1.json");
  s["episodes_file"]["path"] = "../a/x.gz";
  SaveJsonFile(b + "/table1.json", s);
  e = ErrorOf([&] { LoadTable1(b + "/table1.json"); });
  EXPECT_NE(e.find("episodes_file.path"), std::string::npos) << e;
}

TEST(Table1Test, ASidecarNamingARowTheTableLacksIsRefused) {
  const std::string dir = Dir("extra_row");
  SaveTable1(dir + "/table1.json", SampleTable());
  Json s = LoadJsonFile(dir + "/table1.json");
  s["rows"].erase("random");
  SaveJsonFile(dir + "/table1.json", s);
  const std::string e = ErrorOf([&] { LoadTable1(dir + "/table1.json"); });
  EXPECT_NE(e.find("rows.random"), std::string::npos) << e;
}

TEST(GzipTest, RoundTripsAndRefusesDamage) {
  std::string data;
  for (int i = 0; i < 100000; ++i) data += std::to_string(i % 97) + ",";
  const std::string gz = GzipCompress(data);
  EXPECT_LT(gz.size(), data.size() / 4);
  EXPECT_EQ(GzipDecompress(gz, "x.gz"), data);
  EXPECT_EQ(GzipDecompress(gz + gz, "x.gz"), data + data);  // two members
  EXPECT_EQ(GzipDecompress(GzipCompress(""), "x.gz"), "");
  EXPECT_NE(ErrorOf([&] { GzipDecompress("not gzip", "x.gz"); }).find("x.gz"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { GzipDecompress(gz.substr(0, gz.size() / 2), "x.gz"); }).find("cut short"),
            std::string::npos);
  std::string bad = gz;
  bad[gz.size() / 2] ^= 0x55;
  EXPECT_NE(ErrorOf([&] { GzipDecompress(bad, "x.gz"); }).find("x.gz"), std::string::npos);
  // A small file that would expand past the cap is refused, not unpacked.
  const std::string bomb = GzipCompress(std::string(size_t{1} << 24, '\0'));
  EXPECT_LT(bomb.size(), size_t{1} << 16);
  EXPECT_NE(ErrorOf([&] { GzipDecompress(bomb, "x.gz", size_t{1} << 20); }).find("expands to more than"),
            std::string::npos);
}

}  // namespace
}  // namespace nmc::task
