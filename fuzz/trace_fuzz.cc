// Fuzzes the trace reader (task::ParseTraces, what LoadTraces reads) and
// what uses a trace after it: drawing it (eval::RenderEpisode: its map and
// first-person frames from its poses) in a small house, so that the pose
// checks are reached, not only the parser.
#include "fuzz/fuzz_common.h"
#include "nmc/core/json_util.h"
#include "nmc/eval/episode_render.h"
#include "nmc/sim/test_houses.h"
#include "nmc/task/trace.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string seeds = nmc::fuzz::SeedDir();
  if (seeds.empty()) return 0;
  nmc::task::Trace t;
  t.agent = "nmc";
  t.question_id = 3;
  t.house = "house_7";
  t.question = "what color is the sofa?";
  t.truth = "red";
  t.k = 30;
  t.spawn_index = 12;
  t.subgoal = -1;
  t.poses = {{1.25, 2.5, 10}, {1.75, 2.5, 10}, {1.75, 2.5, 11}};
  t.actions = {0, 2, 3};
  t.collisions = {1};
  t.subgoals = {{2, 0, 2}, {1, 2, 2}};
  t.stopped = true;
  t.rewards = {0.02, -0.02, 1.0};
  t.success = true;
  t.answer_poses = t.poses;
  t.answer = "red";
  t.truth_rank = 1.0;
  t.top_answers = {{"red", 0.7}, {"blue", 0.2}};
  const std::string dir = nmc::fuzz::Scratch();
  nmc::task::SaveTraces(dir + "/t.json", {t, t});
  nmc::fuzz::WriteSeed(seeds, "traces.json", nmc::ReadFile(dir + "/t.json"));
  std::exit(0);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const nmc::sim::House house = nmc::sim::testing::TwoRooms();
  static const std::string out = nmc::fuzz::Scratch() + "/episode";
  nmc::fuzz::ExpectOnlyInputErrors([&] {
    const std::vector<nmc::task::Trace> traces = nmc::task::ParseTraces(text, "fuzz");
    nmc::eval::EpisodeRenderOptions o = nmc::eval::EpisodeRenderOptions::MapAndStrip(8, 2, 10);
    for (size_t i = 0; i < traces.size() && i < 2; ++i)
      if (traces[i].poses.size() <= 64)
        nmc::eval::RenderEpisode(traces[i], house, nmc::sim::AgentConfig{}, out, o);
  });
  return 0;
}
