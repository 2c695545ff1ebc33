// The shipped models (models/): every file matches its manifest checksum,
// and the models still give the answers recorded when they were shipped on
// the regression house; the demo page names every question.
#include "nmc/eval/demo.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "nmc/core/file_io.h"
#include "nmc/core/test_files.h"

namespace nmc::eval {
namespace {

namespace fs = std::filesystem;

TEST(ShippedModelsTest, ReproduceTheirRecordedAnswersAndTheDemoPageNamesEveryQuestion) {
  const ShippedModels m = LoadShippedModels("models");  // checksums verified
  const Json& reg = m.manifest.at("regression");
  DemoConfig c;
  c.house_seed = reg.at("house_seed").get<uint64_t>();
  c.k = reg.at("k").get<int>();
  c.questions = static_cast<int>(reg.at("questions").size());
  c.threads = reg.value("threads", 2);
  const auto run = RunDemo(m, ShippedAgents(m, true), c);
  const Json now = DemoRecord(*run, c);
  ASSERT_EQ(now["questions"], reg["questions"]);
  ASSERT_EQ(run->agents.size(), reg["agents"].size());
  for (const auto& [label, rec] : reg["agents"].items()) {
    ASSERT_TRUE(now["agents"].contains(label)) << label;
    // Exact: same answers and the same number of actions in every episode.
    EXPECT_EQ(now["agents"][label]["answers"], rec["answers"]) << label;
    EXPECT_EQ(now["agents"][label]["actions"], rec["actions"]) << label;
  }

  const std::string dir = testing::FreshDir("demo_test", "page");
  WriteDemoPage(*run, c, dir);
  const std::string page = ReadFile(dir + "/index.html");
  for (const EpisodeSpec& s : run->specs) {
    EXPECT_NE(page.find(HtmlEscape(s.record->question.text)), std::string::npos)
        << s.record->question.text;
  }
  for (size_t i = 0; i < run->specs.size(); ++i)
    for (const DemoAgent& a : run->agents) {
      const std::string e = dir + "/episodes/q" + std::to_string(i) + "_" + RowSlug(a.label);
      EXPECT_TRUE(fs::exists(e + "/map.png")) << e;
      EXPECT_TRUE(fs::exists(e + "/strip.png")) << e;
    }
  EXPECT_TRUE(fs::exists(dir + "/house.png"));
  // What to expect stands beside each score, with the question-only
  // baseline, and the best row says it navigates as NMC (BC+A3C).
  EXPECT_NE(page.find("expected on test at T-" + std::to_string(c.k)), std::string::npos);
  EXPECT_NE(page.find("question-only 28.1%"), std::string::npos);
  EXPECT_NE(page.find("navigates with the same policies as NMC (BC+A3C)"), std::string::npos);
}

TEST(ShippedModelsTest, ADamagedModelFileIsRefusedNamingIt) {
  const std::string dir = testing::FreshDir("demo_test", "damaged");
  for (const auto& e : fs::directory_iterator("models")) fs::copy_file(e.path(), dir / e.path().filename());
  std::string bytes = ReadFile(dir + "/vqa.ckpt");
  bytes[bytes.size() / 2] ^= 1;
  testing::WriteBytes(dir + "/vqa.ckpt", bytes);
  try {
    LoadShippedModels(dir);
    FAIL() << "damaged model accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vqa.ckpt"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadShippedModels(dir + "/nowhere"), InputError);
}

TEST(ShippedModelsTest, ATypedQuestionGetsItsTemplateTruthAndOwnSpawn) {
  const ShippedModels m = LoadShippedModels("models");
  DemoConfig c;
  c.house_seed = 900001;
  c.question = "What colour is the couch in the living room?";
  const std::vector<DemoAgent> agents = {ShippedAgents(m, false).front()};
  const auto run = RunDemo(m, agents, c);
  ASSERT_EQ(run->specs.size(), 1u);
  const eqa::QuestionRecord& r = *run->specs[0].record;
  EXPECT_EQ(r.question.text, "what color is the sofa in the living room?");
  EXPECT_EQ(r.question.answer, "green");  // the house's one sofa
  EXPECT_EQ(run->specs[0].k, c.k);
  EXPECT_TRUE(run->typed_has_truth);
  EXPECT_EQ(run->notes.size(), 2u);  // colour -> color, couch -> sofa
  c.question = "is there a bed in the bedroom?";
  EXPECT_THROW(RunDemo(m, agents, c), InputError);
  c.question = "what color is the piano?";  // house 900001 has none
  EXPECT_THROW(RunDemo(m, agents, c), InputError);
}

// DemoConfig's field table: RunDemo refuses a config outside it, naming
// the field, before it loads or generates anything.
TEST(DemoTest, ConfigOutsideItsFieldTableIsRefused) {
  const ShippedModels none;
  for (const auto& [field, set] : std::vector<std::pair<std::string, std::function<void(DemoConfig*)>>>{
           {"questions", [](DemoConfig* c) { c->questions = 0; }},
           {"k", [](DemoConfig* c) { c->k = 20; }},
           {"threads", [](DemoConfig* c) { c->threads = 0; }}}) {
    DemoConfig c;
    set(&c);
    try {
      RunDemo(none, {}, c);
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

TEST(DemoTest, HtmlEscapeLeavesNoMarkup) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
}

}  // namespace
}  // namespace nmc::eval
