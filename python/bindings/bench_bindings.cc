// nmc._core.bench_env_batch: the C++ baselines that the Python vector
// environment is measured against (python/bench/vector_env_bench.py), timed
// in the same process on the same houses.
#include <chrono>
#include <memory>

#include "nmc/core/rng.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/thread_pool.h"
#include "nmc/env/env.h"
#include "nmc/task/task_env.h"
#include "python/bindings/common.h"

namespace nmc::python {

namespace {


// Calls step() until `seconds` have passed (after `warmup` calls); returns
// calls per second.
template <typename Fn>
double CallsPerSecond(double seconds, int warmup, Fn step) {
  for (int i = 0; i < warmup; ++i) step();
  const auto t0 = Clock::now();
  long calls = 0;
  double elapsed = 0;
  while (elapsed < seconds) {
    step();
    ++calls;
    elapsed = SecondsSince(t0);
  }
  return calls / elapsed;
}

}  // namespace

void BindBench(py::module_& m) {
  m.def("derive_seed", &DeriveSeed, py::arg("seed"), py::arg("stream"),
        "The seed of stream `stream` under `seed` (VectorEnv env i: derive_seed(seed, i)).");
  m.def("bench_env_batch", [](std::shared_ptr<task::TaskSet> set, int n,
                              const std::vector<std::string>& outputs, double seconds,
                              int threads, uint64_t seed) {
    if (!set) ThrowInputError("task_set", "None", "expected a TaskSet");
    if (n < 1 || n > 65536) ThrowInputError("num_envs", std::to_string(n), "expected [1, 65536]");
    if (!(seconds > 0 && seconds <= 3600))
      ThrowInputError("seconds", std::to_string(seconds), "expected (0, 3600]");
    if (threads < 0 || threads > 1024)
      ThrowInputError("num_threads", std::to_string(threads), "expected [0, 1024] (0: every core)");
    const int mask = OutputMask(outputs, "outputs");
    py::gil_scoped_release release;
    // env::EnvBatch: env i at episode i's spawn, random movement actions.
    std::vector<env::Env> envs;
    for (int i = 0; i < n; ++i) {
      const task::TaskEpisode& e = set->episodes[i % set->episodes.size()];
      Rng spawn_rng(DeriveSeed(seed, i));
      envs.emplace_back(set->worlds[e.world], mask);
      envs.back().Reset(e.spawn_room >= 0 ? task::RandomPoseInRoom(set->worlds[e.world]->nav(),
                                                                   e.spawn_room, &spawn_rng)
                                          : e.spawn);
    }
    env::EnvBatch batch(std::move(envs), threads);
    std::vector<env::StepResult> results;
    Rng rng(seed);
    std::vector<int> actions(n);
    const double batch_rate = CallsPerSecond(seconds, 5, [&] {
      for (int& a : actions) a = rng.UniformInt(0, 2);
      batch.Step(actions, &results);
    });
    // task::VectorTaskEnv from C++: the task layer and the copy into
    // batch buffers, without Python.
    task::TaskEnvConfig c;
    c.outputs = mask;
    task::VectorTaskEnv vec(set, n, c, threads);
    const size_t px = static_cast<size_t>(vec.image_size()) * vec.image_size() * n;
    std::vector<uint8_t> rgb(px * 3), sem(px), flags(4 * n);
    std::vector<float> depth(px);
    std::vector<double> reward(n);
    task::VectorBuffers out;
    if (mask & render::kRgb) out.rgb = rgb.data();
    if (mask & render::kDepth) out.depth = depth.data();
    if (mask & render::kSemantic) out.semantic = sem.data();
    out.reward = reward.data();
    out.terminated = flags.data();
    out.truncated = flags.data() + n;
    vec.Reset(seed, out);
    const double vec_rate = CallsPerSecond(seconds, 5, [&] {
      for (int& a : actions) a = rng.UniformInt(0, 2);
      vec.Step(actions.data(), out);
    });
    py::gil_scoped_acquire acquire;
    py::dict d;
    d["env_batch_steps_per_s"] = batch_rate * n;
    d["vector_task_env_steps_per_s"] = vec_rate * n;
    d["num_envs"] = n;
    d["threads"] = threads > 0 ? threads : HardwareThreads();
    return d;
  }, py::arg("task_set"), py::arg("num_envs") = 64,
     py::arg("outputs") = std::vector<std::string>{"rgb", "depth", "semantic"},
     py::arg("seconds") = 3.0, py::arg("num_threads") = 0, py::arg("seed") = 1,
     "Steps/s of the C++ env::EnvBatch and task::VectorTaskEnv, both under random movement "
     "actions (forward, turn-left, turn-right), on the task set's houses, without Python.");
}

}  // namespace nmc::python
