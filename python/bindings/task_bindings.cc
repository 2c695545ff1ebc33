// The task environments (src/nmc/task/task_env.h) for nmc.envs: task
// sets, one environment, and the vector environment, which steps its batch
// across threads with the GIL released and writes straight into NumPy
// arrays.
#include <memory>
#include <mutex>

#include "nmc/expert/lifting.h"
#include "nmc/task/task_env.h"
#include "python/bindings/common.h"

namespace nmc::python {

namespace {

using SetPtr = std::shared_ptr<task::TaskSet>;  // pybind11 holders are non-const

task::TaskEnvConfig EnvConfig(const std::vector<std::string>& outputs, py::handle rewards,
                              int max_actions) {
  task::TaskEnvConfig c;
  c.outputs = OutputMask(outputs, "outputs");
  c.rewards = task::RewardConfigFromJson(JsonReader(ToJson(rewards, "rewards"), "rewards"));
  // The range is the field table's (task::TaskEnvConfigFields).
  return task::TaskEnvConfigFields().FromJson(JsonReader(Json{{"max_actions", max_actions}}, "env"), c);
}

py::dict EpisodeInfo(const task::TaskSet& s, int i) {
  if (i < 0 || i >= static_cast<int>(s.episodes.size()))
    ThrowInputError("episode", std::to_string(i), "out of range");
  const task::TaskEpisode& e = s.episodes[i];
  py::dict d;
  d["episode_id"] = i;
  d["house"] = s.worlds[e.world]->house().name;
  if (e.subgoal >= 0) d["subgoal"] = expert::SubgoalName(e.subgoal);
  if (e.question >= 0 && s.dataset) {
    const eqa::QuestionRecord& r = s.dataset->questions[e.question];
    d["question_id"] = r.question.id;
    d["question"] = r.question.text;
    d["answer"] = r.question.answer;
  }
  if (s.kind == task::TaskKind::kEqa) {
    d["k"] = e.k;
    d["answer_index"] = e.answer;
  }
  return d;
}

// A frame-sized batch of arrays for the outputs of `outputs`.
struct Batch {
  py::dict obs;
  py::array_t<double> reward;
  py::array_t<uint8_t> terminated, truncated, success, collided;
  py::array_t<int32_t> episode, answer;
  py::array_t<double> distance_m;
  task::VectorBuffers buffers;
};

// A new array of `shape` as obs[name]; its data for the buffers.
template <typename T>
T* AddObs(py::dict* obs, const char* name, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  (*obs)[name] = a;
  return a.mutable_data();
}

Batch MakeBatch(const task::TaskSet& set, int outputs, int n, int size) {
  Batch b;
  const py::ssize_t N = n, S = size;
  if (outputs & render::kRgb) b.buffers.rgb = AddObs<uint8_t>(&b.obs, "rgb", {N, S, S, 3});
  if (outputs & render::kDepth) b.buffers.depth = AddObs<float>(&b.obs, "depth", {N, S, S});
  if (outputs & render::kSemantic) b.buffers.semantic = AddObs<uint8_t>(&b.obs, "semantic", {N, S, S});
  if (outputs & render::kInstance) b.buffers.instance = AddObs<uint16_t>(&b.obs, "instance", {N, S, S});
  if (set.kind == task::TaskKind::kEqa)
    b.buffers.tokens = AddObs<int32_t>(&b.obs, "question", {N, py::ssize_t{set.max_tokens}});
  else
    b.buffers.subgoal = AddObs<int32_t>(&b.obs, "subgoal", {N});
  b.reward = py::array_t<double>(N);
  b.terminated = py::array_t<uint8_t>(N);
  b.truncated = py::array_t<uint8_t>(N);
  b.success = py::array_t<uint8_t>(N);
  b.collided = py::array_t<uint8_t>(N);
  b.episode = py::array_t<int32_t>(N);
  b.distance_m = py::array_t<double>(N);
  b.answer = py::array_t<int32_t>(N);
  b.buffers.reward = b.reward.mutable_data();
  b.buffers.terminated = b.terminated.mutable_data();
  b.buffers.truncated = b.truncated.mutable_data();
  b.buffers.success = b.success.mutable_data();
  b.buffers.collided = b.collided.mutable_data();
  b.buffers.episode = b.episode.mutable_data();
  b.buffers.distance_m = b.distance_m.mutable_data();
  b.buffers.answer = b.answer.mutable_data();
  return b;
}

py::array AsBool(const py::array_t<uint8_t>& a) { return a.attr("view")("bool"); }

py::tuple Result(Batch& b) {
  py::dict info;
  // The keys of a single environment's info (nmc/envs.py), as arrays.
  info["success"] = AsBool(b.success);
  info["collided"] = AsBool(b.collided);
  info["distance_m"] = b.distance_m;
  info["answer_given"] = b.answer;
  info["episode_id"] = b.episode;
  return py::make_tuple(b.obs, b.reward, AsBool(b.terminated), AsBool(b.truncated), info);
}

// The observation of one environment: its frame and the task's input
// (rendered with the GIL held, so two Python threads cannot race on one
// environment).
py::dict Observe(const task::TaskEnv& env) {
  render::Frame f;
  env.Render(&f);
  py::dict obs = FrameToDict(std::move(f));
  const task::TaskSet& s = env.set();
  const task::TaskEpisode& e = s.episodes[env.episode()];
  if (s.kind == task::TaskKind::kEqa) {
    py::array_t<int32_t> q(s.max_tokens);
    int32_t* p = q.mutable_data();
    std::fill(p, p + s.max_tokens, eqa::Vocabulary::kNull);
    std::copy(e.tokens.begin(), e.tokens.end(), p);
    obs["question"] = q;
  } else {
    obs["subgoal"] = e.subgoal;
  }
  return obs;
}

// The vector environment with a lock: Python threads that share one step it
// in turn (its thread pool is not reentrant).
struct VectorEnv {
  std::unique_ptr<task::VectorTaskEnv> vec;
  std::mutex mu;
  bool started = false;
};

}  // namespace

// nmc.TaskSet: the episodes of one task.
static void BindTaskSet(py::module_& m) {
  py::class_<task::TaskSet, SetPtr>(m, "TaskSet", "Episodes of one task over some houses.")
      .def_static("from_dataset", [](std::shared_ptr<eqa::Dataset> data,
                                     const std::string& split, const std::string& task,
                                     const std::string& spawns, int image_size) {
        if (!data) ThrowInputError("dataset", "None", "expected a Dataset");
        eqa::Split sp;
        if (!eqa::ParseSplit(split, &sp)) ThrowInputError("split", split, "expected train, val or test");
        if (image_size != 0 && (image_size < 8 || image_size > 1024))
          ThrowInputError("image_size", std::to_string(image_size),
                          "expected 0 (the dataset's) or 8..1024 pixels");
        const task::TaskKind kind = task::ParseTaskKind(task, "task");
        const task::SpawnMode mode = task::ParseSpawnMode(spawns, "spawns");
        py::gil_scoped_release release;
        return std::const_pointer_cast<task::TaskSet>(
            task::DatasetTaskSet(data, sp, kind, mode, image_size));
      }, py::arg("dataset"), py::arg("split"), py::arg("task"), py::arg("spawns"),
         py::arg("image_size"))
      .def_static("from_goals", [](const sim::House& house, const std::string& task,
                                   py::list goals, std::vector<sim::Pose> spawns,
                                   std::vector<int> spawn_rooms, py::handle agent) {
        const task::TaskKind kind = task::ParseTaskKind(task, "task");
        std::vector<task::SubgoalGoal> gs;
        for (size_t i = 0; i < goals.size(); ++i) {
          const std::string field = "goals[" + std::to_string(i) + "]";
          const Json j = ToJson(goals[i], field);
          const JsonReader r(j, field);
          if (!j.is_object()) r.Fail("expected a dict with subgoal and start_room");
          for (auto it = j.begin(); it != j.end(); ++it)
            if (it.key() != "subgoal" && it.key() != "start_room" && it.key() != "object" &&
                it.key() != "exit_room" && it.key() != "exit_door")
              r.Field(it.key()).Fail("unknown goal key (subgoal, start_room, object, exit_room, exit_door)");
          task::SubgoalGoal g;
          g.subgoal = expert::ParseSubgoal(r.String("subgoal"));
          if (g.subgoal < 0) r.Field("subgoal").Fail("not a subgoal name (e.g. find-room[kitchen])");
          g.start_room = r.Int32("start_room");
          if (r.Has("object")) g.object = r.Int32("object");
          if (r.Has("exit_room")) g.exit_room = r.Int32("exit_room");
          if (r.Has("exit_door")) g.exit_door = r.Int32("exit_door");
          gs.push_back(g);
        }
        const sim::AgentConfig a =
            sim::AgentConfigFromJson(JsonReader(ToJson(agent, "agent"), "agent"));
        return std::const_pointer_cast<task::TaskSet>(
            task::GoalTaskSet(house, a, kind, gs, spawns, spawn_rooms));
      }, py::arg("house"), py::arg("task"), py::arg("goals"), py::arg("spawns"),
         py::arg("spawn_rooms"), py::arg("agent"))
      .def_property_readonly("task", [](const task::TaskSet& s) { return task::TaskKindName(s.kind); })
      .def_property_readonly("num_actions", &task::TaskSet::NumActions)
      .def_property_readonly("num_episodes", [](const task::TaskSet& s) { return s.episodes.size(); })
      .def_property_readonly("max_tokens", [](const task::TaskSet& s) { return s.max_tokens; })
      .def_property_readonly("vocab_size", [](const task::TaskSet& s) {
        return s.dataset ? s.dataset->vocab.size() : 0;
      })
      .def_property_readonly("answers", [](const task::TaskSet& s) {
        std::vector<std::string> a;
        if (s.dataset)
          for (int i = 0; i < s.dataset->answers.size(); ++i) a.push_back(s.dataset->answers.Answer(i));
        return a;
      })
      .def_property_readonly("image_size", [](const task::TaskSet& s) {
        return s.worlds[0]->config().image_size;
      })
      .def("episode_info", &EpisodeInfo, py::arg("episode"))
      .def("prepare", [](const task::TaskSet& s, int threads) {
        if (threads < 0 || threads > 1024)
          ThrowInputError("num_threads", std::to_string(threads), "expected [0, 1024] (0: every core)");
        py::gil_scoped_release release;
        return s.Prepare(threads);
      }, py::arg("num_threads") = 0,
         "Builds every episode's target field now (up to 2048 distinct ones), so that resets "
         "do not stall on first use; returns how many.")
      .def("find_episode", [](const task::TaskSet& s, int question_id, int k) {
        for (size_t i = 0; i < s.episodes.size(); ++i) {
          const task::TaskEpisode& e = s.episodes[i];
          if (e.question >= 0 && s.dataset->questions[e.question].question.id == question_id &&
              (k < 0 || e.k == k))
            return static_cast<int>(i);
        }
        ThrowInputError("question_id", std::to_string(question_id),
                        "no episode of this question" + (k >= 0 ? " at T-" + std::to_string(k) : "") +
                            " in the environment's split");
      }, py::arg("question_id"), py::arg("k") = -1);
}

// nmc.TaskEnv and nmc.VectorTaskEnv: one environment and a batch.
static void BindTaskEnvs(py::module_& m) {
  py::class_<task::TaskEnv>(m, "TaskEnv", "One agent in one task (see nmc.envs).")
      .def(py::init([](SetPtr set, const std::vector<std::string>& outputs, py::handle rewards,
                       int max_actions) {
        if (!set) ThrowInputError("task_set", "None", "expected a TaskSet");
        return task::TaskEnv(set, EnvConfig(outputs, rewards, max_actions));
      }), py::arg("task_set"), py::arg("outputs"), py::arg("rewards"), py::arg("max_actions"))
      .def("seed", &task::TaskEnv::Seed, py::arg("seed"))
      .def("reset", [](task::TaskEnv& e, int episode) {
        e.Reset(episode);
        return Observe(e);
      }, py::arg("episode") = -1)
      .def("step", [](task::TaskEnv& e, py::handle action) {
        const task::TaskStepResult r = e.Step(IntArg(action, "action"));
        py::dict info;
        info["success"] = r.success;
        info["collided"] = r.collided;
        info["distance_m"] = e.distance();
        info["answer_given"] = r.answer;
        info["episode_id"] = e.episode();
        return py::make_tuple(Observe(e), r.reward, r.terminated, r.truncated, info);
      }, py::arg("action"))
      .def_property_readonly("pose", [](const task::TaskEnv& e) {
        if (e.episode() < 0) ThrowInputError("pose", "", "call reset first");
        return e.pose();
      })
      .def_property_readonly("distance_m", [](const task::TaskEnv& e) {
        if (e.episode() < 0) ThrowInputError("distance_m", "", "call reset first");
        return e.distance();
      })
      .def_property_readonly("episode", &task::TaskEnv::episode)
      .def_property_readonly("running", &task::TaskEnv::running);

  py::class_<VectorEnv>(m, "VectorTaskEnv", "A batch of task environments (see nmc.envs).")
      .def(py::init([](SetPtr set, int n, const std::vector<std::string>& outputs,
                       py::handle rewards, int max_actions, int threads) {
        if (!set) ThrowInputError("task_set", "None", "expected a TaskSet");
        if (n < 1 || n > 65536) ThrowInputError("num_envs", std::to_string(n), "expected [1, 65536]");
        if (threads < 0 || threads > 1024)
          ThrowInputError("num_threads", std::to_string(threads), "expected [0, 1024] (0: every core)");
        auto v = std::make_unique<VectorEnv>();
        v->vec = std::make_unique<task::VectorTaskEnv>(set, n, EnvConfig(outputs, rewards, max_actions),
                                                       threads);
        return v;
      }), py::arg("task_set"), py::arg("num_envs"), py::arg("outputs"), py::arg("rewards"),
         py::arg("max_actions"), py::arg("num_threads"))
      .def("__len__", [](const VectorEnv& v) { return v.vec->size(); })
      .def("reset", [](VectorEnv& v, uint64_t seed) {
        task::VectorTaskEnv& vec = *v.vec;
        Batch b = MakeBatch(vec.env(0).set(), vec.env(0).config().outputs, vec.size(), vec.image_size());
        {
          py::gil_scoped_release release;
          std::lock_guard<std::mutex> lock(v.mu);  // taken without the GIL: no deadlock
          vec.Reset(seed, b.buffers);
          v.started = true;
        }
        return Result(b);
      }, py::arg("seed"))
      .def("step", [](VectorEnv& v, py::handle actions) {
        task::VectorTaskEnv& vec = *v.vec;
        const std::vector<int> a = IntArray(actions, vec.size(), "actions");  // a copy
        Batch b = MakeBatch(vec.env(0).set(), vec.env(0).config().outputs, vec.size(), vec.image_size());
        {
          py::gil_scoped_release release;
          std::lock_guard<std::mutex> lock(v.mu);
          if (!v.started) ThrowInputError("step", "", "call reset first");
          vec.Step(a.data(), b.buffers);
        }
        return Result(b);
      }, py::arg("actions"));
}

void BindTask(py::module_& m) {
  BindTaskSet(m);
  BindTaskEnvs(m);
}

}  // namespace nmc::python
