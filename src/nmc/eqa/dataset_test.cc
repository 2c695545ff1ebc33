#include "nmc/core/test_files.h"
#include "nmc/eqa/dataset.h"
#include "nmc/core/binary_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/json_util.h"
#include "nmc/env/env.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/stats.h"
#include "nmc/render/renderer.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/house_io.h"
#include "nmc/sim/nav.h"

// The DatasetTest cases share one tiny dataset built in SetUpTestSuite (about
// 5 s in Release). ctest runs every case in a process of its own (and two at
// once), so the cases are few and every directory is private to the process.

namespace nmc::eqa {
namespace {

namespace fs = std::filesystem;

// This process's scratch root under the test temp dir.
using nmc::testing::WriteBytes;

fs::path ScratchRoot() { return nmc::testing::ScratchRoot("eqa_dataset_test"); }
std::string FreshDir(const std::string& name) {
  return nmc::testing::FreshDir("eqa_dataset_test", name);
}

// Every regular file under `dir`: relative path -> bytes.
std::map<std::string, std::string> AllFiles(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      out[fs::relative(e.path(), dir).string()] = ReadFile(e.path().string());
  return out;
}

Json LoadJson(const std::string& path) { return ParseJson(ReadFile(path), path); }
void SaveJson(const std::string& path, const Json& j) { WriteBytes(path, j.dump(2)); }

// Records the current checksum of `name` in dir/dataset.json, as if the
// changed file had been built so: the tests of deeper validation get past
// the checksum.
void Reseal(const std::string& dir, const std::string& name) {
  Json meta = LoadJson(dir + "/dataset.json");
  ASSERT_TRUE(meta["checksums"].contains(name)) << name;
  meta["checksums"][name] = HexChecksum(ReadFile(dir + "/" + name));
  SaveJson(dir + "/dataset.json", meta);
}

DatasetConfig TinyConfig(int num_threads) {
  DatasetConfig c = PresetConfig("tiny");
  c.train_houses = 3;
  c.val_houses = 1;
  c.test_houses = 1;
  c.num_threads = num_threads;
  return c;
}

// Share of a coverage_size frame at `pose` that shows object `object`, as
// FindTargetPose measures it.
double CoverageAt(const env::HouseWorld& world, const sim::Pose& pose, int object,
                  int size) {
  render::Camera cam = world.CameraAt(pose);
  cam.width = cam.height = size;
  render::Frame frame;
  render::Render(world.scene(), cam, render::kInstance, &frame);
  int count = 0;
  for (uint16_t v : frame.instance) count += v == object + 1;
  return static_cast<double>(count) / frame.instance.size();
}

// LoadDataset(dir) throws InputError whose message holds every one of
// `parts`.
void ExpectLoadFails(const std::string& dir, const std::vector<std::string>& parts) {
  try {
    LoadDataset(dir);
    ADD_FAILURE() << "LoadDataset accepted the damaged " << dir;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts)
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

// One tiny dataset, built once for the suite, and saved.
class DatasetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto t0 = std::chrono::steady_clock::now();
    data_ = new Dataset(BuildDataset(TinyConfig(2), /*progress=*/false));
    build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[ tiny dataset: %zu questions over %zu houses, built in %.2f s ]\n",
                data_->questions.size(), data_->houses.size(), build_s_);
    saved_ = new std::string(FreshDir("saved"));
    SaveDataset(*saved_, *data_);
  }
  static void TearDownTestSuite() {
    delete data_;
    delete saved_;
    data_ = nullptr;
    saved_ = nullptr;
    std::error_code ec;
    fs::remove_all(ScratchRoot(), ec);
  }
  const Dataset& d() const { return *data_; }
  const std::string& saved() const { return *saved_; }

  // A fresh copy of the saved dataset, to damage.
  std::string Copy(const std::string& name) const {
    const std::string dir = FreshDir(name);
    fs::copy(saved(), dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    return dir;
  }

  static Dataset* data_;
  static std::string* saved_;
  static double build_s_;
};
Dataset* DatasetTest::data_ = nullptr;
std::string* DatasetTest::saved_ = nullptr;
double DatasetTest::build_s_ = 0;

TEST_F(DatasetTest, QuestionsSplitsAndVocabulary) {
  EXPECT_LT(build_s_, 30.0) << "the tiny build got slow";
  ASSERT_FALSE(d().questions.empty());
  std::set<QuestionType> types;
  int prep = 0;
  for (const QuestionRecord& r : d().questions) {
    types.insert(r.question.type);
    prep += r.question.type == QuestionType::kPreposition;
  }
  EXPECT_GE(types.size(), 2u);
  // The preposition cap.
  EXPECT_LE(100 * prep, d().config.max_preposition_share_pct *
                            static_cast<int>(d().questions.size()));

  // Splits: 3 / 1 / 1 distinct houses, each in exactly one split.
  ASSERT_EQ(d().houses.size(), 5u);
  std::set<std::string> names;
  for (const sim::House& h : d().houses) names.insert(h.name);
  EXPECT_EQ(names.size(), 5u);
  ASSERT_EQ(d().split_of.size(), 5u);
  int per_split[3] = {0, 0, 0};
  for (const auto& [name, split] : d().split_of) {
    EXPECT_TRUE(names.count(name)) << name;
    ++per_split[static_cast<int>(split)];
  }
  EXPECT_EQ(per_split[0], 3);
  EXPECT_EQ(per_split[1], 1);
  EXPECT_EQ(per_split[2], 1);

  std::map<std::string, int> per_house;
  std::vector<std::string> texts;
  for (size_t i = 0; i < d().questions.size(); ++i) {
    const Question& q = d().questions[i].question;
    EXPECT_EQ(q.id, static_cast<int>(i));  // ids 0..n-1 in order
    ASSERT_TRUE(d().split_of.count(q.house)) << q.house;
    ASSERT_TRUE(names.count(q.house)) << q.house;
    EXPECT_EQ(d().HouseOf(q).name, q.house);
    ++per_house[q.house];
    // The answer is what the house says.
    const sim::House& h = d().HouseOf(q);
    ASSERT_GE(q.target_object, 0);
    ASSERT_LT(q.target_object, static_cast<int>(h.objects.size()));
    const sim::Object& o = h.objects[q.target_object];
    EXPECT_EQ(q.target_room, o.room) << q.text;
    switch (q.type) {
      case QuestionType::kLocation:
        EXPECT_EQ(q.answer, sim::RoomTypeName(h.rooms[o.room].type)) << q.text;
        break;
      case QuestionType::kColor:
      case QuestionType::kColorRoom:
        EXPECT_EQ(q.answer, sim::ColorName(o.color)) << q.text;
        break;
      case QuestionType::kPreposition:
        EXPECT_FALSE(q.answer.empty()) << q.text;
        break;
    }
    EXPECT_FALSE(sim::ObjectCatalog()[o.type].tiny) << q.text;
    EXPECT_NE(q.text.find(Spoken(sim::ObjectCatalog()[o.type].name)), std::string::npos)
        << q.text;
    // Vocabulary and answers cover it.
    std::vector<std::string> unknown;
    const std::vector<int> ids = d().vocab.Encode(q.text, &unknown);
    EXPECT_TRUE(unknown.empty()) << q.text;
    EXPECT_EQ(ids.front(), Vocabulary::kStart);
    EXPECT_EQ(ids.back(), Vocabulary::kEnd);
    EXPECT_GE(d().answers.Id(q.answer), 0) << q.answer;
    texts.push_back(q.text);
  }
  for (const auto& [h, n] : per_house) EXPECT_LE(n, d().config.max_questions_per_house) << h;
  EXPECT_EQ(d().vocab.ToJson(), Vocabulary::Build(texts).ToJson());
}

TEST_F(DatasetTest, ExpertPathsSpawnsAndPlans) {
  std::map<std::string, std::unique_ptr<sim::NavMap>> navs;
  for (const sim::House& h : d().houses)
    navs[h.name] = std::make_unique<sim::NavMap>(h, d().config.agent);
  for (const QuestionRecord& r : d().questions) {
    const Question& q = r.question;
    const std::string what = "question " + std::to_string(q.id);
    const sim::House& h = d().HouseOf(q);
    const sim::NavMap& nav = *navs[q.house];
    const expert::ExpertPath& p = r.path;
    ASSERT_GE(p.size(), 1) << what;
    EXPECT_TRUE(expert::ReplayMatches(nav, p)) << what;
    EXPECT_EQ(p.actions.back(), sim::kStop) << what;
    // The target pose is where the path ends, near the object: within
    // near_m of the free cells nearest it, plus the goal radius.
    EXPECT_EQ(r.target.pose, p.poses.back()) << what;
    EXPECT_LE(h.objects[q.target_object].Footprint().Distance(p.poses.back().x,
                                                              p.poses.back().z),
              nav.ObjectClearance(q.target_object) + d().config.target.near_m +
                  d().config.target.goal_radius_m + 0.05)
        << what;
    EXPECT_GT(r.target.coverage, 0) << what;
    // The T-k spawns lie on the path k actions before its end.
    ASSERT_EQ(r.spawns.size(), 3u) << what;
    for (int s = 0; s < 3; ++s) {
      const SpawnPoint& sp = r.spawns[s];
      EXPECT_EQ(sp.k, kSpawnKs[s]) << what;
      EXPECT_EQ(sp.index, std::max(0, p.size() - 1 - sp.k)) << what << " T-" << sp.k;
      ASSERT_GE(sp.index, 0);
      ASSERT_LT(sp.index, p.size());
      EXPECT_EQ(sp.pose, p.poses[sp.index]) << what;
      EXPECT_TRUE(std::isfinite(sp.d0_m)) << what << " T-" << sp.k;
      EXPECT_GE(sp.d0_m, 0) << what;
      // No further than the moves left could take it (a move crosses at
      // most 16% more in connMap units), plus the end's distance from the
      // object's region.
      const double end_m = d().config.target.near_m + d().config.target.goal_radius_m;
      EXPECT_LE(sp.d0_m, 1.16 * d().config.agent.step_m * (p.size() - 1 - sp.index) +
                             1.12 * end_m + 0.1)
          << what << " T-" << sp.k;
    }
    // The plan: contiguous spans from 0, ending find-object[target], answer.
    const expert::Plan& plan = r.plan;
    ASSERT_GE(plan.steps.size(), 2u) << what;
    EXPECT_EQ(plan.steps.front().start, 0) << what;
    for (size_t k = 0; k + 1 < plan.steps.size(); ++k)
      EXPECT_EQ(plan.steps[k].end, plan.steps[k + 1].start) << what;
    EXPECT_EQ(plan.steps.back().subgoal, expert::kAnswerId) << what;
    EXPECT_EQ(plan.steps.back().start, p.size() - 1) << what;
    EXPECT_EQ(plan.steps.back().end, p.size() - 1) << what;
    EXPECT_EQ(plan.steps[plan.steps.size() - 2].subgoal,
              expert::FindObjectId(h.objects[q.target_object].type))
        << what;
    EXPECT_EQ(h.RoomAt(p.poses.back().x, p.poses.back().z), q.target_room) << what;
  }
}

// Regression: the expert once ended its path up to 0.3 m from the chosen
// target pose with the object out of view, and stored the coverage of the
// chosen pose. Now the path must end where the object is well in view and
// target_coverage is measured at target_pose.
TEST_F(DatasetTest, TargetIsInViewAtTheTargetPose) {
  std::map<std::string, std::unique_ptr<env::HouseWorld>> worlds;
  for (const sim::House& h : d().houses)
    worlds[h.name] = std::make_unique<env::HouseWorld>(h, d().config.agent);
  int blind = 0, mismatched = 0;
  for (const QuestionRecord& r : d().questions) {
    const double cov = CoverageAt(*worlds[r.question.house], r.target.pose,
                                  r.question.target_object,
                                  d().config.target.coverage_size);
    if (cov == 0) {
      ++blind;
      ADD_FAILURE() << "question " << r.question.id << " (" << r.question.text
                    << "): the object is not in view at the end of the path";
    }
    if (std::abs(cov - r.target.coverage) > 1e-9) ++mismatched;
  }
  EXPECT_EQ(blind, 0);
  EXPECT_EQ(mismatched, 0) << "questions whose target_coverage is not the "
                              "coverage at their target_pose";
}

// Regression: dropping prep - total * pct / 100 prepositions left the share
// above the cap (dropping also shrinks the total); a 10% cap once kept 2 of
// 19. The builder now drops enough to hold the cap.
TEST_F(DatasetTest, PrepositionCapHolds) {
  DatasetConfig c = TinyConfig(2);
  c.first_seed = 1;  // uncapped: 3 prepositions of 20 questions
  c.max_preposition_share_pct = 10;
  const Dataset capped = BuildDataset(c, false);
  int prep = 0;
  for (const QuestionRecord& r : capped.questions)
    prep += r.question.type == QuestionType::kPreposition;
  const int total = static_cast<int>(capped.questions.size());
  ASSERT_GT(prep, 0) << "pick another first_seed: this build has no preposition "
                        "left to test the cap on";
  EXPECT_LE(100 * prep, c.max_preposition_share_pct * total)
      << prep << " prepositions in " << total << " questions";
}

TEST_F(DatasetTest, DeterministicAcrossRunsAndThreadCounts) {
  Dataset one = BuildDataset(TinyConfig(1), false);
  // The config records the thread count; everything else must match.
  EXPECT_EQ(one.config.num_threads, 1);
  one.config.num_threads = d().config.num_threads;
  const std::string dir = FreshDir("one_thread");
  SaveDataset(dir, one);
  const auto a = AllFiles(saved());
  const auto b = AllFiles(dir);
  EXPECT_GE(a.size(), 5u + 5u);  // 5 files + 5 houses
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs";
  }
}

TEST_F(DatasetTest, SaveLoadRoundTripWithAtomicWrites) {
  const Dataset back = LoadDataset(saved());
  EXPECT_EQ(DatasetConfigToJson(back.config), DatasetConfigToJson(d().config));
  EXPECT_EQ(back.split_of, d().split_of);
  ASSERT_EQ(back.houses.size(), d().houses.size());
  std::map<std::string, Json> houses;
  for (const sim::House& h : d().houses) houses[h.name] = sim::HouseToJson(h);
  for (const sim::House& h : back.houses) {
    ASSERT_TRUE(houses.count(h.name)) << h.name;
    EXPECT_EQ(sim::HouseToJson(h), houses[h.name]) << h.name;
  }
  EXPECT_EQ(back.vocab.ToJson(), d().vocab.ToJson());
  EXPECT_EQ(back.answers.ToJson(), d().answers.ToJson());
  ASSERT_EQ(back.questions.size(), d().questions.size());
  for (size_t i = 0; i < d().questions.size(); ++i) {
    const QuestionRecord& x = d().questions[i];
    const QuestionRecord& y = back.questions[i];
    const std::string what = "question " + std::to_string(i);
    EXPECT_EQ(y.question.id, x.question.id) << what;
    EXPECT_EQ(y.question.house, x.question.house) << what;
    EXPECT_EQ(y.question.type, x.question.type) << what;
    EXPECT_EQ(y.question.text, x.question.text) << what;
    EXPECT_EQ(y.question.answer, x.question.answer) << what;
    EXPECT_EQ(y.question.target_object, x.question.target_object) << what;
    EXPECT_EQ(y.question.target_room, x.question.target_room) << what;
    EXPECT_EQ(y.target.pose, x.target.pose) << what;
    EXPECT_EQ(y.target.coverage, x.target.coverage) << what;
    EXPECT_EQ(y.path.actions, x.path.actions) << what;
    EXPECT_TRUE(y.path.poses == x.path.poses) << what;
    ASSERT_EQ(y.spawns.size(), x.spawns.size()) << what;
    for (size_t k = 0; k < x.spawns.size(); ++k) {
      EXPECT_EQ(y.spawns[k].k, x.spawns[k].k) << what;
      EXPECT_EQ(y.spawns[k].index, x.spawns[k].index) << what;
      EXPECT_EQ(y.spawns[k].pose, x.spawns[k].pose) << what;
      EXPECT_EQ(y.spawns[k].d0_m, x.spawns[k].d0_m) << what;
    }
    ASSERT_EQ(y.plan.steps.size(), x.plan.steps.size()) << what;
    for (size_t k = 0; k < x.plan.steps.size(); ++k) {
      EXPECT_EQ(y.plan.steps[k].subgoal, x.plan.steps[k].subgoal) << what;
      EXPECT_EQ(y.plan.steps[k].start, x.plan.steps[k].start) << what;
      EXPECT_EQ(y.plan.steps[k].end, x.plan.steps[k].end) << what;
    }
  }
  // Saving what was loaded, over an existing dataset, gives the same files
  // and leaves no temporary file behind.
  const std::string again = Copy("resaved");
  SaveDataset(again, back);
  const auto files = AllFiles(again);
  EXPECT_TRUE(files == AllFiles(saved()));
  for (const char* f : {"dataset.json", "vocab.json", "questions.json", "plans.json",
                        "paths.bin"})
    EXPECT_TRUE(files.count(f)) << f;
  for (const std::string& dir : {saved(), again})
    for (const auto& e : fs::recursive_directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST_F(DatasetTest, DamagedFilesAreRejected) {
  {
    SCOPED_TRACE("a flipped byte in the middle of paths.bin");
    const std::string dir = Copy("flip");
    std::string bytes = ReadFile(dir + "/paths.bin");
    ASSERT_GT(bytes.size(), 100u);
    bytes[bytes.size() / 2] ^= 0x10;
    WriteBytes(dir + "/paths.bin", bytes);
    ExpectLoadFails(dir, {"paths.bin", "checksum"});
  }
  for (int cut : {0, 1, 2}) {
    SCOPED_TRACE("a truncated paths.bin, case " + std::to_string(cut));
    const std::string dir = Copy("truncate");
    std::string bytes = ReadFile(dir + "/paths.bin");
    bytes.resize(cut == 0 ? 12 : cut == 1 ? bytes.size() / 2 : bytes.size() - 1);
    WriteBytes(dir + "/paths.bin", bytes);
    ExpectLoadFails(dir, {"paths.bin"});
  }
  {
    SCOPED_TRACE("a valid paths.bin whose first path no longer fits its plan");
    const std::string dir = Copy("short_path");
    std::vector<QuestionRecord> records = d().questions;
    ASSERT_GT(records[0].path.size(), 1);
    records[0].path.poses.resize(1);
    records[0].path.actions.assign(1, sim::kStop);
    WriteBytes(dir + "/paths.bin", EncodePaths(records));
    Reseal(dir, "paths.bin");
    ExpectLoadFails(dir, {"plans.json", "span"});
  }
  {
    SCOPED_TRACE("wrong format and version in questions.json");
    const std::string dir = Copy("format");
    Json j = LoadJson(dir + "/questions.json");
    ASSERT_EQ(j["format"], "nmc-eqa-questions");
    j["format"] = "nmc-eqa-plans";
    SaveJson(dir + "/questions.json", j);
    Reseal(dir, "questions.json");
    ExpectLoadFails(dir, {"questions.json", "format"});
    j["format"] = "nmc-eqa-questions";
    j["version"] = kDatasetFormatVersion + 1;
    SaveJson(dir + "/questions.json", j);
    Reseal(dir, "questions.json");
    ExpectLoadFails(dir, {"questions.json", "version"});
  }
  {
    SCOPED_TRACE("an unknown subgoal in plans.json");
    const std::string dir = Copy("subgoal");
    Json j = LoadJson(dir + "/plans.json");
    ASSERT_TRUE(j["plans"].contains("0"));
    j["plans"]["0"][0]["subgoal"] = "find-object[unicorn]";
    SaveJson(dir + "/plans.json", j);
    Reseal(dir, "plans.json");
    ExpectLoadFails(dir, {"plans.json", "subgoal"});
  }
  {
    SCOPED_TRACE("an answer that is not in vocab.json");
    const std::string dir = Copy("answer");
    Json j = LoadJson(dir + "/questions.json");
    ASSERT_FALSE(j["houses"].empty());
    j["houses"].begin().value()[0]["answer"] = "ultraviolet";
    SaveJson(dir + "/questions.json", j);
    Reseal(dir, "questions.json");
    ExpectLoadFails(dir, {"questions.json", "answer"});
  }
  for (const char* field : {"target_pose", "spawn"}) {
    SCOPED_TRACE(std::string("a ") + field + " outside its house");
    const std::string dir = Copy(std::string("far_") + field);
    Json j = LoadJson(dir + "/questions.json");
    Json& q = j["houses"].begin().value()[0];
    Json& pose = std::string(field) == "spawn" ? q["spawns"]["T-10"]["pose"] : q["target_pose"];
    pose[0] = 1e308;  // an Embree camera there aborts the process
    SaveJson(dir + "/questions.json", j);
    Reseal(dir, "questions.json");
    ExpectLoadFails(dir, {"questions.json", "outside the house"});
  }
  {
    SCOPED_TRACE("a house in two splits");
    const std::string dir = Copy("two_splits");
    Json j = LoadJson(dir + "/dataset.json");
    ASSERT_FALSE(j["splits"]["train"].empty());
    j["splits"]["test"].push_back(j["splits"]["train"][0]);
    SaveJson(dir + "/dataset.json", j);
    ExpectLoadFails(dir, {"dataset.json", "two splits"});
  }
  {
    SCOPED_TRACE("a digit changed in questions.json: caught by dataset.json's checksum");
    const std::string dir = Copy("digit");
    std::string text = ReadFile(dir + "/questions.json");
    const size_t at = text.find("\"target_object\": ");
    ASSERT_NE(at, std::string::npos);
    char& digit = text[text.find_first_of("0123456789", at)];
    digit = digit == '9' ? '8' : digit + 1;
    WriteBytes(dir + "/questions.json", text);
    ExpectLoadFails(dir, {"questions.json", "checksum", "changed or damaged"});
  }
  {
    SCOPED_TRACE("no dataset.json");
    const std::string dir = Copy("no_meta");
    fs::remove(fs::path(dir) / "dataset.json");
    ExpectLoadFails(dir, {"dataset.json"});
    ExpectLoadFails(FreshDir("empty"), {"dataset.json"});
  }
}

// Hand-made records with short paths.
std::vector<QuestionRecord> HandMadeRecords() {
  std::vector<QuestionRecord> out(3);
  for (int i = 0; i < 3; ++i) {
    out[i].question.id = 10 + i;
    for (int k = 0; k <= i + 1; ++k) {
      out[i].path.poses.push_back({0.1 * k + 0.123456789, 1.0 / (k + 3), (7 * k + i) % 40});
      out[i].path.actions.push_back(k == i + 1 ? sim::kStop : k % 3);
    }
  }
  return out;
}

TEST(DecodePathsTest, RoundTripAndMismatches) {
  const std::vector<QuestionRecord> records = HandMadeRecords();
  const std::string bytes = EncodePaths(records);
  std::vector<QuestionRecord> back = records;
  for (QuestionRecord& r : back) r.path = {};
  DecodePaths(bytes, "mem.bin", &back);
  for (size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(back[i].path.actions, records[i].path.actions);
    EXPECT_TRUE(back[i].path.poses == records[i].path.poses);
  }
  auto expect_fails = [&](std::vector<QuestionRecord> recs, const std::string& b,
                          const std::string& what) {
    try {
      DecodePaths(b, "mem.bin", &recs);
      ADD_FAILURE() << "accepted (" << what << ")";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("mem.bin"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  // One record fewer than the file holds.
  expect_fails({records.begin(), records.end() - 1}, bytes, "count");
  // Another question id.
  std::vector<QuestionRecord> other = records;
  other[1].question.id = 99;
  expect_fails(other, bytes, "id");
  expect_fails(records, "not a paths file at all", "magic");
  std::string flipped = bytes;
  flipped[20] ^= 1;
  expect_fails(records, flipped, "checksum");
}

// A question of `house` for the hand-made datasets below.
QuestionRecord Rec(const std::string& house, QuestionType type,
                   const std::string& text, const std::string& answer) {
  QuestionRecord r;
  r.question.house = house;
  r.question.type = type;
  r.question.text = text;
  r.question.answer = answer;
  return r;
}

TEST(QuestionOnlyAccuracyTest, HandMadeDataset) {
  Dataset d;
  d.split_of = {{"a", Split::kTrain}, {"b", Split::kTrain}, {"v", Split::kVal},
                {"c", Split::kTest}};
  const QuestionType kColor = QuestionType::kColor;
  const QuestionType kLoc = QuestionType::kLocation;
  const std::string sofa_color = "what color is the sofa?";
  const std::string sofa_room = "what room is the sofa located in?";
  // Train.
  d.questions.push_back(Rec("a", kColor, sofa_color, "red"));
  d.questions.push_back(Rec("b", kColor, sofa_color, "red"));
  d.questions.push_back(Rec("b", kColor, "what color is the chair?", "blue"));
  d.questions.push_back(Rec("a", kLoc, sofa_room, "living_room"));
  d.questions.push_back(Rec("b", kLoc, sofa_room, "bedroom"));
  d.questions.push_back(Rec("a", kColor, "what color is the vase?", "blue"));
  // Test.
  // Seen string, majority red: right.
  d.questions.push_back(Rec("c", kColor, sofa_color, "red"));
  // Seen string, a 1:1 tie goes to the smaller answer "bedroom": wrong.
  d.questions.push_back(Rec("c", kLoc, sofa_room, "living_room"));
  // Unseen string: the colour prior (red 2, blue 2: tie -> blue): right.
  d.questions.push_back(Rec("c", kColor, "what color is the table?", "blue"));
  // Seen string, train answer blue: wrong.
  d.questions.push_back(Rec("c", kColor, "what color is the chair?", "green"));
  for (size_t i = 0; i < d.questions.size(); ++i) d.questions[i].question.id = static_cast<int>(i);

  EXPECT_DOUBLE_EQ(QuestionOnlyAccuracy(d, Split::kTest), 2.0 / 4.0);
  // On train itself only the tied location question is missed.
  EXPECT_DOUBLE_EQ(QuestionOnlyAccuracy(d, Split::kTrain), 5.0 / 6.0);
  EXPECT_EQ(QuestionOnlyAccuracy(d, Split::kVal), 0.0);  // no questions
  // One more train vote for the living room breaks the tie.
  d.questions.push_back(Rec("a", kLoc, sofa_room, "living_room"));
  d.questions.back().question.id = static_cast<int>(d.questions.size()) - 1;
  EXPECT_DOUBLE_EQ(QuestionOnlyAccuracy(d, Split::kTest), 3.0 / 4.0);
}

}  // namespace
}  // namespace nmc::eqa
