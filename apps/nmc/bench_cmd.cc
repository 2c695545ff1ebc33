// nmc bench render: renderer, raw Embree and environment throughput as JSON.
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <algorithm>

#include <torch/torch.h>
#include <cmath>

#include "apps/nmc/commands.h"
#include "apps/nmc/common.h"
#include "nmc/core/rng.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/thread_pool.h"
#include "nmc/core/resources.h"
#include "nmc/env/env.h"
#include "nmc/eval/soak.h"
#include "nmc/expert/planner.h"
#include "nmc/expert/targets.h"
#include "nmc/render/renderer.h"

namespace nmc::app {

namespace {


// Random free poses spread over the house, fixed by the seed.
std::vector<sim::Pose> BenchPoses(const sim::NavMap& nav, int n, uint64_t seed) {
  Rng rng(seed);
  std::vector<sim::Pose> poses;
  const sim::Rect b = nav.house().Bounds();
  while (static_cast<int>(poses.size()) < n) {
    const double x = rng.Uniform(b.x0, b.x1), z = rng.Uniform(b.z0, b.z1);
    if (nav.IsFree(x, z))
      poses.push_back({x, z, rng.UniformInt(0, nav.config().num_headings - 1)});
  }
  return poses;
}

// Calls fn(i) for i = 0, 1, ... for about `seconds`; returns calls per second.
template <typename Fn>
double Rate(double seconds, Fn fn) {
  for (int i = 0; i < 20; ++i) fn(i);  // warm up
  const auto t0 = Clock::now();
  long calls = 0;
  double elapsed = 0;
  while (elapsed < seconds) {
    for (int k = 0; k < 50; ++k) fn(static_cast<int>(calls++));
    elapsed = SecondsSince(t0);
  }
  return calls / elapsed;
}


void RegisterBenchMemory(CLI::App* bench) {
  auto* cmd = bench->add_subcommand(
      "memory", "resident memory, descriptors and threads across many resets and loads (JSON)");
  auto c = std::make_shared<eval::SoakConfig>();
  c->scratch_dir = "out/soak";
  cmd->add_option("--resets", c->resets, "environment resets")->capture_default_str()->check(TableRange(eval::SoakConfigFields(), "resets"));
  cmd->add_option("--house-loads", c->house_loads, "house loads")->capture_default_str()->check(TableRange(eval::SoakConfigFields(), "house_loads"));
  cmd->add_option("--checkpoint-loads", c->checkpoint_loads, "CNN checkpoint loads")->capture_default_str()->check(TableRange(eval::SoakConfigFields(), "checkpoint_loads"));
  cmd->add_option("--scratch", c->scratch_dir, "directory for the saved house and checkpoint")->capture_default_str();
  cmd->callback([=] {
    torch::set_num_threads(1);
    const Resources start = CurrentResources();
    Json phases = Json::array();
    for (const eval::SoakPhase& p : eval::RunSoak(*c)) phases.push_back(p.ToJson());
    const Resources end = CurrentResources();
    Json out = {{"machine", {{"cpu", CpuModel()}, {"hardware_threads", HardwareThreads()}}},
                {"phases", phases},
                {"open_fds_start_end", {start.open_fds, end.open_fds}},
                {"threads_start_end", {start.threads, end.threads}}};
    std::printf("%s\n", out.dump(2).c_str());
  });
}

void RegisterBenchPaths(CLI::App* bench) {
  auto* cmd = bench->add_subcommand(
      "paths", "shortest action counts from far spawns to objects (house-size tuning)");
  auto flags = std::make_shared<SettingsFlags>();
  auto houses = std::make_shared<int>(30);
  auto first = std::make_shared<uint64_t>(1);
  cmd->add_option("--houses", *houses, "houses to sample")->capture_default_str()->check(CLI::Range(1, 100000));
  AddSeedOption(cmd, "--seed", first.get(), "first house seed");
  AddSettingsFlags(cmd, flags.get());
  cmd->callback([=] {
    const Settings s = ResolveSettings(*flags);
    std::vector<int> lengths;
    std::vector<double> geo;
    std::vector<double> rooms, areas;
    for (int k = 0; k < *houses; ++k) {
      const sim::House h = sim::GenerateHouse(*first + k, s.generator);
      const sim::NavMap nav(h, s.agent);
      rooms.push_back(h.rooms.size());
      areas.push_back(h.Bounds().Area());
      Rng rng(DeriveSeed(*first + k, 99));
      for (int q = 0; q < 3 && !h.objects.empty(); ++q) {
        const sim::Object& o = h.objects[rng.UniformInt(0, static_cast<int>(h.objects.size()) - 1)];
        const std::vector<int> near = nav.CellsNear(o.Footprint(), 0.5);
        if (near.empty()) continue;
        // The expert's own pieces: a spawn among the farthest 5% and the
        // A* planner, towards a pose facing the object from its nearest
        // free cell.
        const sim::DistanceField f = nav.DistanceTo(near);
        const sim::Pose start = expert::DrawSpawn(nav, f, expert::TargetConfig(), &rng);
        expert::Goal goal;
        nav.CellCenter(near[0] % nav.grid_nx(), near[0] / nav.grid_nx(), &goal.x, &goal.z);
        goal.heading = sim::NearestHeading(o.x - goal.x, o.z - goal.z, s.agent.num_headings);
        expert::ExpertPath path;
        if (expert::PlanPath(nav, start, goal, expert::PlannerConfig(), &path)) {
          lengths.push_back(path.size());  // includes the final stop
          geo.push_back(nav.Lookup(f, start.x, start.z));
        }
      }
    }
    std::sort(lengths.begin(), lengths.end());
    std::sort(geo.begin(), geo.end());
    auto pct = [](const auto& v, double p) { return v.empty() ? 0.0 : static_cast<double>(v[static_cast<size_t>(p * (v.size() - 1))]); };
    int ge50 = 0;
    for (int l : lengths) ge50 += l >= 50;
    double mean_rooms = 0, mean_area = 0;
    for (double r : rooms) mean_rooms += r / rooms.size();
    for (double a : areas) mean_area += a / areas.size();
    Json out = {{"paths", lengths.size()},
                {"actions_min", pct(lengths, 0)}, {"actions_median", pct(lengths, 0.5)},
                {"actions_max", pct(lengths, 1)},
                {"share_at_least_50", lengths.empty() ? 0.0 : double(ge50) / lengths.size()},
                {"geodesic_m_median", pct(geo, 0.5)},
                {"mean_rooms", mean_rooms}, {"mean_bounds_area_m2", mean_area}};
    std::printf("%s\n", out.dump(2).c_str());
  });
}

void RegisterBenchRender(CLI::App* bench) {
  auto* cmd = bench->add_subcommand(
      "render", "frames/s per core at 64x64, 120x90, 224x224; raw Embree rays/s; env steps/s");
  auto flags = std::make_shared<SettingsFlags>();
  auto house_path = std::make_shared<std::string>();
  auto seed = std::make_shared<uint64_t>(1);
  auto seconds = std::make_shared<double>(2.0);
  auto batch = std::make_shared<int>(64);
  cmd->add_option("--house", *house_path, "house JSON (default: generated from --seed)");
  AddSeedOption(cmd, "--seed", seed.get(), "house seed");
  cmd->add_option("--seconds", *seconds, "time per measurement")->capture_default_str()->check(CLI::Range(0.01, 3600.0));
  cmd->add_option("--batch", *batch, "environments in the batch measurement")->capture_default_str()->check(CLI::Range(1, 4096));
  AddSettingsFlags(cmd, flags.get());
  cmd->callback([=] {
    const Settings s = ResolveSettings(*flags);
    const auto world = std::make_shared<env::HouseWorld>(
        HouseFromFlags(*house_path, *seed, s), s.agent);
    const std::vector<sim::Pose> poses = BenchPoses(world->nav(), 512, 7);
    Json out;
    out["machine"] = {{"cpu", CpuModel()}, {"hardware_threads", HardwareThreads()}};
    out["house"] = {{"name", world->house().name},
                    {"rooms", world->house().rooms.size()},
                    {"objects", world->house().objects.size()},
                    {"triangles", world->scene().num_triangles()}};
    Json res = Json::array();
    const int sizes[3][2] = {{64, 64}, {120, 90}, {224, 224}};
    for (const auto& wh : sizes) {
      render::Frame frame;
      auto camera = [&](int i) {
        render::Camera c = world->CameraAt(poses[i % poses.size()]);
        c.width = wh[0];
        c.height = wh[1];
        return c;
      };
      const double fps = Rate(*seconds, [&](int i) {
        render::Render(world->scene(), camera(i), render::kRgb | render::kDepth | render::kSemantic, &frame);
      });
      double sink = 0;
      const double raw_fps = Rate(*seconds, [&](int i) { sink += render::TraceOnly(world->scene(), camera(i)); });
      const double rays = static_cast<double>(wh[0]) * wh[1];
      res.push_back({{"width", wh[0]},
                     {"height", wh[1]},
                     {"frames_per_s_per_core", fps},
                     {"renderer_rays_per_s_per_core", fps * rays},
                     {"embree_rays_per_s_per_core", raw_fps * rays},
                     {"embree_over_renderer", raw_fps / fps},
                     {"checksum", sink > 0 ? 1 : 0}});
    }
    out["render"] = res;
    // A batch of environments over every core: step + render all outputs.
    std::vector<env::Env> envs;
    for (int i = 0; i < *batch; ++i) {
      envs.emplace_back(world, render::kRgb | render::kDepth | render::kSemantic);
      envs.back().Reset(poses[i % poses.size()]);
    }
    env::EnvBatch eb(std::move(envs), 0);
    std::vector<env::StepResult> results;
    Rng rng(3);
    std::vector<int> actions(*batch);
    const double batch_rate = Rate(*seconds / 2, [&](int) {
      for (int& a : actions) a = rng.UniformInt(0, 2);
      eb.Step(actions, &results);
    });
    out["env_batch"] = {{"envs", *batch},
                        {"threads", HardwareThreads()},
                        {"image_size", s.agent.image_size},
                        {"steps_per_s", batch_rate * *batch}};
    std::printf("%s\n", out.dump(2).c_str());
  });
}

}  // namespace

void RegisterBenchCommands(CLI::App* app) {
  CLI::App* bench = app->add_subcommand("bench", "benchmarks that print JSON");
  bench->require_subcommand(1);
  RegisterFeatureBench(bench);
  RegisterBenchMemory(bench);
  RegisterBenchPaths(bench);
  RegisterBenchRender(bench);
}

}  // namespace nmc::app
