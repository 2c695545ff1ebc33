// nmc house generate|render|map|tour.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>

#include "apps/nmc/commands.h"
#include "apps/nmc/common.h"
#include "apps/nmc/tour.h"
#include "nmc/core/file_io.h"
#include "nmc/core/image.h"
#include "nmc/core/progress.h"
#include "nmc/env/env.h"
#include "nmc/render/renderer.h"
#include "nmc/render/topdown_map.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/house_io.h"

namespace nmc::app {

namespace {

struct HouseFlags {
  std::string house_path;  // --house FILE (else generated from --seed)
  uint64_t seed = 1;
  SettingsFlags settings;
};

// The files a house command reads, for ClaimOutputs.
std::vector<FileFlag> HouseInputs(const HouseFlags& f) {
  return {{"--house", f.house_path}, {"--config", f.settings.config_path}};
}

void AddHouseFlags(CLI::App* cmd, HouseFlags* f) {
  cmd->add_option("--house", f->house_path, "house JSON file (default: generate from --seed)");
  AddSeedOption(cmd, "--seed", &f->seed, "generator seed when no --house is given");
  AddSettingsFlags(cmd, &f->settings);
}

void PrintHouseSummary(const sim::House& h) {
  std::printf("%s: %zu rooms, %zu doors, %zu objects, %.1f x %.1f m\n",
              h.name.c_str(), h.rooms.size(), h.doors.size(), h.objects.size(),
              h.Bounds().Width(), h.Bounds().Depth());
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    int count = 0;
    for (const auto& o : h.objects) count += o.room == static_cast<int>(r);
    std::printf("  room %zu %-12s %4.1f x %4.1f m, %zu doors, %d objects\n", r,
                sim::RoomTypeName(h.rooms[r].type), h.rooms[r].cell.Width(),
                h.rooms[r].cell.Depth(), h.DoorsOf(static_cast<int>(r)).size(), count);
  }
}

// Writes rgb/depth/semantic/instance PNGs of `frame` as <prefix>_*.png.
void SaveFrame(const render::Frame& frame, const std::string& prefix) {
  SavePng(prefix + "_rgb.png", frame.ToImage());
  SavePng(prefix + "_depth.png", render::DepthToImage(frame));
  SavePng(prefix + "_semantic.png", render::SemanticToImage(frame));
  SavePng(prefix + "_instance.png", render::InstanceToImage(frame));
}

render::MapOptions TourMapOptions(const std::vector<TourStep>& steps,
                                  const sim::House& h, int num_headings) {
  render::MapOptions mo;
  mo.num_headings = num_headings;
  for (const TourStep& s : steps)
    mo.path.push_back({s.pose.x, s.pose.z, s.pose.heading, s.room});
  for (const auto& r : h.rooms) mo.segment_labels.push_back(sim::RoomTypeName(r.type));
  return mo;
}

// Renders the tour's frames (RGB) into a contact sheet and individual PNGs.
void RenderTour(const env::HouseWorld& world, const std::vector<TourStep>& steps,
                const std::string& out_dir, int every) {
  const int size = world.config().image_size;
  std::vector<int> picks;
  for (int i = 0; i < static_cast<int>(steps.size()); i += every) picks.push_back(i);
  const int cols = 8;
  const int rows = (static_cast<int>(picks.size()) + cols - 1) / cols;
  const int scale = size < 128 ? 2 : 1;
  const int cell = size * scale + 4;
  Image sheet(cols * cell, rows * (cell + 12), {30, 30, 30});
  ProgressBar bar("rendering tour", static_cast<int64_t>(picks.size()));
  render::Frame frame;
  MakeDirs(out_dir + "/frames");
  for (size_t k = 0; k < picks.size(); ++k) {
    const int i = picks[k];
    render::Render(world.scene(), world.CameraAt(steps[i].pose), render::kAllOutputs, &frame);
    char name[64];
    std::snprintf(name, sizeof name, "/frames/step_%04d", i);
    SaveFrame(frame, out_dir + name);
    const int cx = static_cast<int>(k % cols) * cell + 2;
    const int cy = static_cast<int>(k / cols) * (cell + 12) + 2;
    Paste(&sheet, Upscale(frame.ToImage(), scale), cx, cy);
    DrawText(&sheet, cx, cy + size * scale + 2, "step " + std::to_string(i), {220, 220, 220});
    bar.Add();
  }
  bar.Finish();
  SavePng(out_dir + "/tour_sheet.png", sheet);
}

int RunTour(const HouseFlags& hf, const std::string& out_dir, int steps_max,
            int every, bool save_house) {
  const Settings s = ResolveSettings(hf.settings);
  sim::House house = HouseFromFlags(hf.house_path, hf.seed, s);
  PrintHouseSummary(house);
  MakeDirs(out_dir);
  if (save_house) sim::SaveHouse(out_dir + "/house.json", house);
  auto world = std::make_shared<env::HouseWorld>(house, s.agent);
  const std::vector<TourStep> steps =
      PlanTour(world->nav(), TourStart(world->nav()), steps_max);
  RenderTour(*world, steps, out_dir, every);
  render::MapOptions mo = TourMapOptions(steps, world->house(), s.agent.num_headings);
  SavePng(out_dir + "/map.png", render::RenderTopDownMap(world->house(), mo));
  mo.label_objects = true;
  mo.pixels_per_m = 80;
  SavePng(out_dir + "/map_objects.png", render::RenderTopDownMap(world->house(), mo));
  Json actions = Json::array();
  for (const TourStep& st : steps) actions.push_back(st.action);
  WriteRunConfig(out_dir, s, {{"command", "tour"}, {"seed", hf.seed},
                              {"house", hf.house_path}, {"actions", actions}});
  std::printf("tour of %zu poses\n", steps.size());
  std::printf("wrote %s/map.png (top-down map with the path), %s/map_objects.png,\n"
              "      %s/tour_sheet.png (every %d-th frame), %s/frames/*.png "
              "(rgb, depth, semantic, instance)\n",
              out_dir.c_str(), out_dir.c_str(), out_dir.c_str(), every, out_dir.c_str());
  return 0;
}


void RegisterHouseGenerate(CLI::App* house) {
  auto* cmd = house->add_subcommand("generate", "generate a house and write its JSON");
  auto f = std::make_shared<HouseFlags>();
  auto out = std::make_shared<std::string>();
  auto count = std::make_shared<int>(1);
  AddSeedOption(cmd, "--seed", &f->seed, "generator seed (first seed with --count)");
  cmd->add_option("--out", *out, "output JSON file (with --count: a directory)")->required();
  cmd->add_option("--count", *count, "number of houses (seeds seed..seed+count-1)")->capture_default_str()->check(CLI::Range(1, 1000000));
  AddSettingsFlags(cmd, &f->settings);
  cmd->callback([f, out, count] {
    if (f->seed > UINT64_MAX - static_cast<uint64_t>(*count - 1))
      ThrowInputError("--seed", std::to_string(f->seed),
                      "seed + count - 1 exceeds 18446744073709551615");
    const FileFlag config{"--config", f->settings.config_path};
    const auto locks = *count <= 1 ? ClaimOutputs({config}, {{"--out", *out}})
                                   : ClaimOutputDir({config}, {"--out", *out});
    const Settings s = ResolveSettings(f->settings);
    if (*count <= 1) {
      const sim::House h = sim::GenerateHouse(f->seed, s.generator);
      sim::SaveHouse(*out, h);
      PrintHouseSummary(h);
      std::printf("wrote %s\n", out->c_str());
      return;
    }
    MakeDirs(*out);
    ProgressBar bar("generating", *count);
    for (int i = 0; i < *count; ++i) {
      const uint64_t seed = f->seed + static_cast<uint64_t>(i);
      sim::SaveHouse(*out + "/house_" + std::to_string(seed) + ".json",
                     sim::GenerateHouse(seed, s.generator));
      bar.Add();
    }
    bar.Finish();
    std::printf("wrote %d houses to %s\n", *count, out->c_str());
  });
}

void RegisterHouseRender(CLI::App* house) {
  auto* cmd = house->add_subcommand("render", "render the first-person view at a pose");
  auto f = std::make_shared<HouseFlags>();
  auto out = std::make_shared<std::string>("out/render");
  auto pose = std::make_shared<std::vector<double>>();
  auto size = std::make_shared<int>(0);
  AddHouseFlags(cmd, f.get());
  cmd->add_option("--pose", *pose, "x z heading (default: middle of the largest room)")->expected(3);
  cmd->add_option("--size", *size, "image side in pixels (default: agent.image_size)")->check(CLI::Range(8, 1024));
  cmd->add_option("--out", *out, "output prefix: writes <out>_rgb.png, _depth, _semantic, _instance")->capture_default_str();
  cmd->callback([f, out, pose, size] {
    std::vector<FileFlag> outs;
    for (const char* kind : {"rgb", "depth", "semantic", "instance"})
      outs.push_back({"--out", *out + "_" + kind + ".png"});
    const auto locks = ClaimOutputs(HouseInputs(*f), outs);
    Settings s = ResolveSettings(f->settings);
    if (*size > 0) s.agent.image_size = *size;
    env::HouseWorld world(HouseFromFlags(f->house_path, f->seed, s), s.agent);
    sim::Pose p = TourStart(world.nav());
    if (!pose->empty()) {
      p = {(*pose)[0], (*pose)[1], static_cast<int>(std::lround((*pose)[2]))};
    }
    env::Env e(std::shared_ptr<const env::HouseWorld>(&world, [](const env::HouseWorld*) {}));
    e.Reset(p);
    SaveFrame(e.Observe(), *out);
    std::printf("pose (%.2f, %.2f) heading %d in %s\nwrote %s_{rgb,depth,semantic,instance}.png\n",
                p.x, p.z, p.heading,
                world.house().RoomAt(p.x, p.z) >= 0
                    ? sim::RoomTypeName(world.house().rooms[world.house().RoomAt(p.x, p.z)].type)
                    : "?",
                out->c_str());
  });
}

void RegisterHouseMap(CLI::App* house) {
  auto* cmd = house->add_subcommand("map", "draw the top-down map of a house");
  auto f = std::make_shared<HouseFlags>();
  auto out = std::make_shared<std::string>("out/map.png");
  auto labels = std::make_shared<bool>(false);
  auto ppm = std::make_shared<double>(40);
  AddHouseFlags(cmd, f.get());
  cmd->add_option("--out", *out, "output PNG")->capture_default_str();
  cmd->add_flag("--object-labels", *labels, "write object names on the map");
  cmd->add_option("--pixels-per-m", *ppm, "scale")->capture_default_str()->check(CLI::Range(1.0, 400.0));
  cmd->callback([f, out, labels, ppm] {
    const auto locks = ClaimOutputs(HouseInputs(*f), {{"--out", *out}});
    const Settings s = ResolveSettings(f->settings);
    const sim::House h = HouseFromFlags(f->house_path, f->seed, s);
    render::MapOptions mo;
    mo.label_objects = *labels;
    mo.pixels_per_m = *ppm;
    SavePng(*out, render::RenderTopDownMap(h, mo));
    std::printf("wrote %s\n", out->c_str());
  });
}

void RegisterHouseTour(CLI::App* house) {
  auto* cmd = house->add_subcommand("tour", "walk through every room; write frames and the map");
  auto f = std::make_shared<HouseFlags>();
  auto out = std::make_shared<std::string>("out/tour");
  auto steps = std::make_shared<int>(400);
  auto every = std::make_shared<int>(4);
  AddHouseFlags(cmd, f.get());
  cmd->add_option("--out", *out, "output directory")->capture_default_str();
  cmd->add_option("--steps", *steps, "maximum number of actions")->capture_default_str()->check(CLI::Range(1, 1000000));
  cmd->add_option("--every", *every, "keep every n-th frame")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->callback([f, out, steps, every] {
    const auto locks = ClaimOutputDir(HouseInputs(*f), {"--out", *out});
    RunTour(*f, *out, *steps, *every, true);
  });
}

}  // namespace

void RegisterHouseCommands(CLI::App* app) {
  CLI::App* house = app->add_subcommand("house", "generate, render and map houses");
  house->require_subcommand(1);
  RegisterHouseGenerate(house);
  RegisterHouseRender(house);
  RegisterHouseMap(house);
  RegisterHouseTour(house);
}

}  // namespace nmc::app
