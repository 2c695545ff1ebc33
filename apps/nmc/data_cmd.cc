// nmc data build|plan|stats: the EQA dataset.
#include <chrono>
#include <cstdio>
#include <memory>

#include "apps/nmc/commands.h"
#include "apps/nmc/common.h"
#include "nmc/core/file_io.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/image.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/stats.h"
#include "nmc/render/topdown_map.h"

namespace nmc::app {

namespace {

// The preset, then --config FILE, then --set key=value overrides.
eqa::DatasetConfig ResolveDatasetConfig(const std::string& preset,
                                        const std::string& config_path,
                                        const std::vector<std::string>& sets) {
  Json j = eqa::DatasetConfigToJson(eqa::PresetConfig(preset));
  if (!config_path.empty()) {
    const Json file = LoadJsonFile(config_path);
    eqa::DatasetConfigFromJson(JsonReader(file, config_path));  // validate
    j.merge_patch(file);
  }
  ApplySetOverrides(&j, sets);
  return eqa::DatasetConfigFromJson(JsonReader(j, sets.empty() ? "preset" : "--set flags"));
}

void PrintPlan(const eqa::QuestionRecord& r) {
  const eqa::Question& q = r.question;
  std::printf("question %d (%s, %s): %s  answer: %s\n", q.id, eqa::QuestionTypeName(q.type),
              q.house.c_str(), q.text.c_str(), q.answer.c_str());
  std::printf("expert path: %d actions; target (%.2f, %.2f) heading %d, object covers %.0f%% of the view\n",
              r.path.size(), r.target.pose.x, r.target.pose.z, r.target.pose.heading,
              100 * r.target.coverage);
  for (const expert::PlanStep& s : r.plan.steps)
    std::printf("  %-28s actions %3d..%3d (%d)\n", expert::SubgoalName(s.subgoal).c_str(),
                s.start, s.end, s.end - s.start);
  for (const eqa::SpawnPoint& s : r.spawns)
    std::printf("  T-%d spawn: pose %d (%.2f, %.2f) heading %d\n", s.k, s.index, s.pose.x,
                s.pose.z, s.pose.heading);
}

}  // namespace

void RegisterDataCommands(CLI::App* app) {
  CLI::App* data = app->add_subcommand("data", "build, inspect and summarise EQA datasets");
  data->require_subcommand(1);
  {
    auto* cmd = data->add_subcommand("build", "build a dataset: houses, questions, expert paths, spawns, plans");
    auto preset = std::make_shared<std::string>("small");
    auto out = std::make_shared<std::string>();
    auto config = std::make_shared<std::string>();
    auto sets = std::make_shared<std::vector<std::string>>();
    cmd->add_option("--preset", *preset, "tiny, small or paper")->capture_default_str();
    cmd->add_option("--out", *out, "output directory")->required();
    cmd->add_option("--config", *config, "JSON dataset config (overrides the preset)");
    cmd->add_option("--set", *sets, "override a setting: --set train_houses=10 --set generator.area_scale=1.4 (nmc settings show DatasetConfig)")->take_all();
    cmd->callback([=] {
      const eqa::DatasetConfig cfg = ResolveDatasetConfig(*preset, *config, *sets);
      CheckWritableDir(*out, "--out");  // before the build, not after it
      const auto t0 = std::chrono::steady_clock::now();
      const eqa::Dataset d = eqa::BuildDataset(cfg, true);
      eqa::SaveDataset(*out, d);
      const double s = SecondsSince(t0);
      std::printf("built %s: %zu houses, %zu questions, %d question tokens, %d answers in %.1f s\n",
                  out->c_str(), d.houses.size(), d.questions.size(), d.vocab.size(),
                  d.answers.size(), s);
    });
  }
  {
    auto* cmd = data->add_subcommand("plan", "print a question's subgoal plan and draw it on the house map");
    auto dir = std::make_shared<std::string>();
    auto id = std::make_shared<int>(0);
    auto out = std::make_shared<std::string>();
    cmd->add_option("dir", *dir, "dataset directory")->required();
    cmd->add_option("--question", *id, "question id")->capture_default_str();
    cmd->add_option("--out", *out, "map PNG (default: <dir>/plan_<id>.png)");
    cmd->callback([=] {
      const eqa::Dataset d = eqa::LoadDataset(*dir);
      if (*id < 0 || *id >= static_cast<int>(d.questions.size()))
        ThrowInputError("--question", "", "no question " + std::to_string(*id) + " (dataset has " +
                                              std::to_string(d.questions.size()) + ")");
      const eqa::QuestionRecord& r = d.questions[*id];
      PrintPlan(r);
      render::MapOptions mo;
      mo.num_headings = d.config.agent.num_headings;
      for (size_t k = 0; k < r.plan.steps.size(); ++k) {
        const expert::PlanStep& s = r.plan.steps[k];
        mo.segment_labels.push_back(expert::SubgoalName(s.subgoal));
        for (int i = s.start; i < s.end || (i == s.end && k + 2 >= r.plan.steps.size()); ++i)
          mo.path.push_back({r.path.poses[i].x, r.path.poses[i].z, r.path.poses[i].heading,
                             static_cast<int>(k)});
        if (expert::SubgoalTask(s.subgoal) == expert::Task::kAnswer) break;
      }
      const sim::House& h = d.HouseOf(r.question);
      const sim::Object& o = h.objects[r.question.target_object];
      mo.markers.push_back({o.x, o.z});
      mo.label_objects = true;
      mo.pixels_per_m = 50;
      const std::string path = out->empty() ? *dir + "/plan_" + std::to_string(*id) + ".png" : *out;
      const auto locks = ClaimOutputs({{"dir", *dir}}, {{"--out", path}});
      Image map = render::RenderTopDownMap(h, mo);
      DrawText(&map, 4, map.height - 12, r.question.text + "  ->  " + r.question.answer, {0, 0, 0});
      SavePng(path, map);
      std::printf("wrote %s\n", path.c_str());
    });
  }
  {
    auto* cmd = data->add_subcommand("stats", "print and plot dataset statistics; question-only baseline");
    auto dir = std::make_shared<std::string>();
    cmd->add_option("dir", *dir, "dataset directory")->required();
    cmd->callback([=] {
      const eqa::Dataset d = eqa::LoadDataset(*dir);
      const eqa::DatasetStats s = eqa::ComputeStats(d);
      std::printf("%s", eqa::FormatStats(s).c_str());
      eqa::WriteStats(*dir + "/stats", s);
      std::fprintf(stderr, "wrote %s/stats/*.csv and *.png\n", dir->c_str());  // stdout: the statistics alone
    });
  }
}

}  // namespace nmc::app
