// Tests of Fig. 3 from hand-made RL histories with known averages: the CSV's
// mean, min, max and run count at a point, the BC and random levels and the
// final point in fig3.json, the PNGs, Fig. 3d from a tiny master checkpoint,
// and bad input (a missing file, no evaluations, a master run, clashing
// evaluation schedules, an old random report) throwing InputError that
// names the file and field before anything is written.

#include "nmc/eval/fig3.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "nmc/core/file_io.h"
#include "nmc/core/image.h"
#include "nmc/core/plot.h"
#include "nmc/core/test_files.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/test_util.h"

namespace nmc::eval {
namespace {

namespace fs = std::filesystem;
using nn::testing::ExpectInputError;

// A sub-policy history of `task` with evaluations at `steps` of success
// `pct` (suitable-room; expert-step is pct / 2), from BC when `from_bc`.
Json History(int task, bool from_bc, const std::vector<int64_t>& steps,
             const std::vector<double>& pct) {
  Json evals = Json::array();
  for (size_t i = 0; i < steps.size(); ++i)
    evals.push_back({{"env_steps", steps[i]},
                     {"updates", static_cast<int64_t>(i) * 10},
                     {"success_suitable_room", pct[i]},
                     {"episodes_suitable_room", 40},
                     {"success_expert_step", pct[i] / 2},
                     {"episodes_expert_step", 40}});
  return {{"model", "subpolicies"},
          {"task", task},
          {"config", Json::object()},
          {"inputs",
           {{"init", from_bc ? "out/subpolicies.ckpt" : ""},
            {"subpolicies", ""},
            {"vqa", ""}}},
          {"updates", Json::array()},
          {"evaluations", evals},
          {"curriculum", Json::object()}};
}

std::string Write(const std::string& dir, const std::string& name,
                  const Json& j) {
  const std::string path = dir + "/" + name;
  testing::WriteBytes(path, j.dump());
  return path;
}

// Rows of a CSV file as column name -> cell.
std::vector<std::map<std::string, std::string>> ReadCsv(
    const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!l.empty() && l.back() == ',') cells.push_back("");
    return cells;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i)
      row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

// Three BC+A3C runs of exit-room (one stopped early) and one A3C run.
std::vector<std::string> ExitRoomRuns(const std::string& dir) {
  return {
      Write(dir, "bc_a.history.json",
            History(0, true, {0, 10000, 20000}, {40, 50, 70})),
      Write(dir, "bc_b.history.json",
            History(0, true, {0, 10400, 20800}, {50, 60, 80})),
      Write(dir, "bc_c.history.json", History(0, true, {0, 10200}, {30, 40})),
      Write(dir, "a3c.history.json", History(0, false, {0, 10000}, {0, 5}))};
}

Json RandomReport() {
  auto tasks = [](double pct) {
    return Json{
        {"exit-room",
         {{"success_pct", pct}, {"stopped_pct", 1.0}, {"episodes", 40}}},
        {"find-room",
         {{"success_pct", pct}, {"stopped_pct", 1.0}, {"episodes", 40}}},
        {"find-object",
         {{"success_pct", pct}, {"stopped_pct", 1.0}, {"episodes", 40}}}};
  };
  return {{"split", "val"},
          {"bc", tasks(45)},
          {"random", tasks(3)},
          {"expert", tasks(100)},
          {"suitable-room", {{"bc", tasks(41)}, {"random", tasks(7.5)}}}};
}

std::string MasterCheckpoint(const std::string& dir, const std::string& kind) {
  torch::nn::Linear module(2, 2);
  nn::Checkpoint meta;
  meta.kind = kind;
  meta.state = {{"epoch", 3},
                {"history",
                 {{{"epoch", 1}, {"train_loss", 2.0}, {"val_loss", 2.2}},
                  {{"epoch", 2}, {"train_loss", 1.0}, {"val_loss", 1.5}},
                  {{"epoch", 3}, {"train_loss", 0.5}, {"val_loss", 1.6}}}}};
  const std::string path = dir + "/" + kind + ".ckpt";
  nn::SaveCheckpoint(path, *module, meta);
  return path;
}

bool HasColor(const Image& img, Rgb c) {
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb p = img.Get(x, y);
      if (p.r == c.r && p.g == c.g && p.b == c.b) return true;
    }
  return false;
}

TEST(Fig3Test, AveragesRunsByEvaluationIndex) {
  const std::string dir = testing::FreshDir("fig3", "average");
  const std::string out = dir + "/out";
  Fig3Inputs in;
  in.histories = ExitRoomRuns(dir);
  in.random_eval = Write(dir, "eval_subpolicies.json", RandomReport());
  in.master_bc = MasterCheckpoint(dir, "master");
  const Json summary = WriteFig3(in, out);

  const auto rows = ReadCsv(out + "/fig3_exit-room.csv");
  ASSERT_EQ(rows.size(), 5u);  // BC+A3C: 3 points, A3C: 2
  // Point 1 of BC+A3C: env steps (10000 + 10400 + 10200) / 3, success
  // 50, 60, 40; point 2 has only the two runs that got there.
  const auto& p1 = rows[1];
  EXPECT_EQ(p1.at("regime"), "BC+A3C");
  EXPECT_DOUBLE_EQ(std::stod(p1.at("env_steps")), 10200);
  EXPECT_DOUBLE_EQ(std::stod(p1.at("mean")), 50);
  EXPECT_DOUBLE_EQ(std::stod(p1.at("min")), 40);
  EXPECT_DOUBLE_EQ(std::stod(p1.at("max")), 60);
  EXPECT_EQ(p1.at("runs"), "3");
  EXPECT_DOUBLE_EQ(std::stod(p1.at("expert_step_mean")), 25);
  EXPECT_DOUBLE_EQ(std::stod(rows[2].at("mean")), 75);
  EXPECT_EQ(rows[2].at("runs"), "2");
  EXPECT_EQ(rows[3].at("regime"), "A3C");
  EXPECT_DOUBLE_EQ(std::stod(rows[4].at("mean")), 5);

  const Json& t = summary.at("tasks").at("exit-room");
  EXPECT_EQ(summary, LoadJsonFile(out + "/fig3.json"));
  // The final point is the last that all three runs reach (index 1).
  EXPECT_DOUBLE_EQ(t["regimes"]["BC+A3C"]["final"]["mean"].get<double>(), 50);
  EXPECT_EQ(t["regimes"]["BC+A3C"]["runs"], 3);
  EXPECT_DOUBLE_EQ(t["regimes"]["BC+A3C"]["last"]["mean"].get<double>(), 75);
  EXPECT_EQ(t["regimes"]["BC+A3C"]["last"]["runs"], 2);
  EXPECT_DOUBLE_EQ(t["regimes"]["A3C"]["final"]["env_steps"].get<double>(),
                   10000);
  EXPECT_DOUBLE_EQ(t["bc"]["mean"].get<double>(),
                   40);  // (40 + 50 + 30) / 3 at step 0
  EXPECT_DOUBLE_EQ(t["random"]["success_pct"].get<double>(),
                   7.5);  // suitable-room
  EXPECT_DOUBLE_EQ(t["random"]["expert_step_success_pct"].get<double>(), 3);
  EXPECT_FALSE(summary["tasks"].contains("find-room"));
  EXPECT_FALSE(fs::exists(out + "/fig3_find-room.png"));

  const Image png = LoadPng(out + "/fig3_exit-room.png");
  EXPECT_EQ(png.width, 720);
  EXPECT_TRUE(HasColor(png, SeriesColor(0)));  // BC+A3C
  EXPECT_TRUE(HasColor(png, SeriesColor(1)));  // A3C
  EXPECT_TRUE(HasColor(png, SeriesColor(2)));  // the BC level

  const auto bc = ReadCsv(out + "/fig3d_master_bc.csv");
  ASSERT_EQ(bc.size(), 3u);
  EXPECT_EQ(bc[1].at("epoch"), "2");
  EXPECT_DOUBLE_EQ(std::stod(bc[1].at("val_loss")), 1.5);
  EXPECT_EQ(summary["master_bc"]["best_epoch"], 2);
  EXPECT_EQ(LoadPng(out + "/fig3d_master_bc.png").height, 420);
}

TEST(Fig3Test, WritesOnePanelPerTaskWithoutOptionalInputs) {
  const std::string dir = testing::FreshDir("fig3", "tasks");
  Fig3Inputs in;
  in.histories = {
      Write(dir, "er.history.json", History(0, false, {0, 100}, {0, 10})),
      Write(dir, "fo.history.json", History(2, true, {0, 100}, {20, 30}))};
  const Json summary = WriteFig3(in, dir + "/out");
  EXPECT_TRUE(fs::exists(dir + "/out/fig3_exit-room.png"));
  EXPECT_TRUE(fs::exists(dir + "/out/fig3_find-object.png"));
  EXPECT_FALSE(fs::exists(dir + "/out/fig3d_master_bc.csv"));
  EXPECT_TRUE(summary["master_bc"].is_null());
  EXPECT_FALSE(summary["tasks"]["exit-room"].contains("bc"));  // no BC+A3C run
  EXPECT_DOUBLE_EQ(summary["tasks"]["find-object"]["bc"]["mean"].get<double>(),
                   20);
}

TEST(Fig3Test, BadHistoriesNameTheFileAndField) {
  const std::string dir = testing::FreshDir("fig3", "bad");
  const std::string out = dir + "/out";
  const std::string good =
      Write(dir, "good.history.json", History(0, true, {0, 100}, {1, 2}));
  auto run = [&](std::vector<std::string> histories) {
    return [=] {
      Fig3Inputs in;
      in.histories = histories;
      WriteFig3(in, out);
    };
  };
  ExpectInputError(run({good, dir + "/missing.history.json"}),
                   {"missing.history.json"});
  Json empty = History(0, true, {}, {});
  const std::string no_evals = Write(dir, "no_evals.history.json", empty);
  ExpectInputError(run({good, no_evals}),
                   {"no_evals.history.json", "evaluations"});
  Json master = History(0, true, {0}, {1});
  master["model"] = "master";
  ExpectInputError(run({Write(dir, "master.history.json", master)}),
                   {"master.history.json", "model"});
  Json bad_task = History(5, true, {0}, {1});
  ExpectInputError(run({Write(dir, "task.history.json", bad_task)}),
                   {"task.history.json", "task"});
  Json no_success = History(0, true, {0, 100}, {1, 2});
  no_success["evaluations"][1].erase("success_suitable_room");
  ExpectInputError(run({Write(dir, "ns.history.json", no_success)}),
                   {"ns.history.json", "evaluations[1].success_suitable_room"});
  // Same regime, evaluated every 100 and every 200 steps.
  const std::string slow = Write(dir, "slow.history.json",
                                 History(0, true, {0, 200, 400}, {1, 2, 3}));
  ExpectInputError(run({good, slow}),
                   {"slow.history.json", "evaluations[1].env_steps"});
  ExpectInputError(run({good, good}), {"good.history.json", "twice"});
  ExpectInputError(run({}), {"histories"});
  // Nothing was written on the way.
  EXPECT_FALSE(fs::exists(out));
}

TEST(Fig3Test, BadRandomReportOrCheckpointNamesTheFile) {
  const std::string dir = testing::FreshDir("fig3", "bad_inputs");
  const std::string out = dir + "/out";
  Fig3Inputs in;
  in.histories = {
      Write(dir, "good.history.json", History(1, true, {0, 100}, {1, 2}))};
  Json old = RandomReport();
  old.erase("suitable-room");  // written before the suitable-room protocol
  in.random_eval = Write(dir, "old_eval.json", old);
  ExpectInputError([&] { WriteFig3(in, out); },
                   {"old_eval.json", "suitable-room"});
  in.random_eval.clear();
  in.master_bc = MasterCheckpoint(dir, "subpolicies");
  ExpectInputError([&] { WriteFig3(in, out); }, {"subpolicies.ckpt", "kind"});
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace nmc::eval
