#include "nmc/eval/soak.h"

#include <chrono>
#include <memory>

#include "nmc/agent/models.h"
#include "nmc/core/check.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/file_io.h"
#include "nmc/core/rng.h"
#include "nmc/env/env.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/cnn.h"
#include "nmc/sim/generator.h"
#include "nmc/sim/house_io.h"

namespace nmc::eval {

namespace {


// Runs fn(i) for i < count, reading resources after the warm-up and at the end.
template <typename Fn>
SoakPhase Phase(const std::string& name, int count, double warmup_share, Fn fn) {
  SoakPhase p;
  p.name = name;
  p.count = count;
  const int warm = std::max(1, static_cast<int>(count * warmup_share));
  const auto t0 = Clock::now();
  for (int i = 0; i < count; ++i) {
    fn(i);
    if (i + 1 == warm) p.after_warmup = CurrentResources();
  }
  p.at_end = CurrentResources();
  p.seconds = SecondsSince(t0);
  return p;
}

Json ResourcesJson(const Resources& r) {
  return {{"resident_mb", r.resident_bytes / 1048576.0}, {"open_fds", r.open_fds},
          {"threads", r.threads}};
}

}  // namespace

double SoakPhase::ResidentGrowth() const {
  if (after_warmup.resident_bytes <= 0) return 0;
  return static_cast<double>(at_end.resident_bytes - after_warmup.resident_bytes) /
         after_warmup.resident_bytes;
}

Json SoakPhase::ToJson() const {
  return {{"phase", name},           {"count", count},
          {"after_warmup", ResourcesJson(after_warmup)},
          {"at_end", ResourcesJson(at_end)},
          {"resident_growth", ResidentGrowth()},
          {"seconds", seconds}};
}

const FieldTable<SoakConfig>& SoakConfigFields() {
  using C = SoakConfig;
  static const FieldTable<C> t =
      FieldTable<C>("SoakConfig", "soak setting")
          .Int("resets", &C::resets, 1, 10000000, "environment resets (each renders its first view)")
          .Int("houses", &C::houses, 1, 10000, "generated houses the resets cycle through")
          .Int("house_loads", &C::house_loads, 1, 10000000, "LoadHouse of a saved house")
          .Int("checkpoint_loads", &C::checkpoint_loads, 1, 10000000,
               "agent::LoadCnn of a saved CNN (model rebuilt each time)")
          .Real("warmup_share", &C::warmup_share, Range::ClosedOpen(0, 1), "the first share of each phase is warm-up")
          .String("scratch_dir", &C::scratch_dir, {}, "where the house and checkpoint are saved");
  return t;
}

std::vector<SoakPhase> RunSoak(const SoakConfig& c) {
  SoakConfigFields().Validate(c, "soak settings");
  CheckWritableDir(c.scratch_dir, "scratch_dir");
  std::vector<SoakPhase> out;
  {
    std::vector<std::shared_ptr<const env::HouseWorld>> worlds;
    std::vector<env::Env> envs;
    for (int h = 0; h < c.houses; ++h) {
      worlds.push_back(std::make_shared<const env::HouseWorld>(sim::GenerateHouse(h + 1),
                                                               sim::AgentConfig{}));
      envs.emplace_back(worlds.back());
    }
    Rng rng(5);
    out.push_back(Phase("resets", c.resets, c.warmup_share, [&](int i) {
      env::Env& e = envs[i % c.houses];
      const sim::NavMap& nav = e.world().nav();
      const sim::Rect b = nav.house().Bounds();
      sim::Pose p;
      do {
        p = {rng.Uniform(b.x0, b.x1), rng.Uniform(b.z0, b.z1),
             rng.UniformInt(0, nav.config().num_headings - 1)};
      } while (!nav.IsFree(p.x, p.z));
      e.Reset(p);
      e.Observe();
    }));
  }
  const std::string house_path = c.scratch_dir + "/soak_house.json";
  sim::SaveHouse(house_path, sim::GenerateHouse(1));
  out.push_back(Phase("house_loads", c.house_loads, c.warmup_share,
                      [&](int) { NMC_CHECK(!sim::LoadHouse(house_path).rooms.empty()); }));
  const std::string ckpt = c.scratch_dir + "/soak_cnn.ckpt";
  {
    nn::MultitaskCnn cnn{nn::CnnConfig()};
    nn::Checkpoint meta;
    meta.kind = "cnn";
    meta.config = nn::CnnConfigToJson(cnn->config());
    nn::SaveCheckpoint(ckpt, *cnn, meta);
  }
  out.push_back(Phase("checkpoint_loads", c.checkpoint_loads, c.warmup_share,
                      [&](int) { NMC_CHECK(agent::LoadCnn(ckpt)->feature_dim() > 0); }));
  return out;
}

}  // namespace nmc::eval
