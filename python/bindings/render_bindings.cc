// nmc.World (a house with its navigation map and render scene) and
// nmc.Simulator (one agent in a world): rendering as NumPy arrays.
#include <memory>

#include "nmc/core/image.h"
#include "nmc/core/rng.h"
#include "nmc/env/env.h"
#include "nmc/sim/nav.h"
#include "python/bindings/common.h"

namespace nmc::python {

namespace {

using WorldPtr = std::shared_ptr<env::HouseWorld>;  // pybind11 holders are non-const

sim::AgentConfig AgentFrom(py::handle agent) {
  return sim::AgentConfigFromJson(JsonReader(ToJson(agent, "agent"), "agent"));
}

void CheckPose(const env::HouseWorld& w, const sim::Pose& p, const std::string& field) {
  CheckPoseValue(p, w.config().num_headings, field);
  if (!w.nav().IsFree(p.x, p.z))
    ThrowInputError(field, std::to_string(p.x) + ", " + std::to_string(p.z),
                    "not a free position (inside a wall or object, or outside the house)");
}

// Renders with the GIL released only for a World (immutable, safe from any
// thread); a Simulator keeps it, so two Python threads cannot race on one.
py::dict Render(const env::HouseWorld& w, const sim::Pose& pose, int outputs,
                bool release_gil = false) {
  render::Frame f;
  if (release_gil) {
    py::gil_scoped_release release;
    render::Render(w.scene(), w.CameraAt(pose), outputs, &f);
  } else {
    render::Render(w.scene(), w.CameraAt(pose), outputs, &f);
  }
  return FrameToDict(std::move(f));
}

const std::vector<std::string> kDefaultOutputs = {"rgb", "depth", "semantic"};

// One agent in a world; it renders into a fresh frame per observation so
// that arrays handed out never change under the caller.
struct Simulator {
  WorldPtr world;
  env::Env env;
  int outputs = 0;
  bool started = false;
};

// A uint8 (H, W, 3) RGB or (H, W) grey array as an Image, else ValueError
// naming `field`.
Image ImageArg(py::handle obj, const std::string& field) {
  if (!py::isinstance<py::array>(obj))
    ThrowInputError(field, py::str(obj.get_type()).cast<std::string>(), "expected a NumPy array");
  const py::array a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().is(py::dtype::of<uint8_t>()))
    ThrowInputError(field, py::str(a.dtype()).cast<std::string>(),
                    "expected dtype uint8 (frames' rgb or semantic; scale depth first)");
  const bool rgb = a.ndim() == 3 && a.shape(2) == 3;
  if (!(a.ndim() == 2 || rgb) || a.shape(0) < 1 || a.shape(1) < 1 || a.shape(0) > 16384 ||
      a.shape(1) > 16384)
    ThrowInputError(field, "shape", "expected (H, W, 3) or (H, W) with 1 <= H, W <= 16384");
  const auto c = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
  const int h = static_cast<int>(a.shape(0)), w = static_cast<int>(a.shape(1));
  Image img(w, h);
  const uint8_t* src = c.data();
  for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i)
    for (int k = 0; k < 3; ++k) img.data[i * 3 + k] = rgb ? src[i * 3 + k] : src[i];
  return img;
}

}  // namespace

void BindRender(py::module_& m) {
  m.def("png_bytes", [](py::handle image) {
    const std::string png = EncodePng(ImageArg(image, "image"));
    return py::bytes(png);
  }, py::arg("image"),
     "The PNG encoding of a uint8 image: (H, W, 3) RGB (a frame's 'rgb') or (H, W) grey.");
  m.def("save_png", [](py::handle path, py::handle image) {
    SavePng(PathArg(path, "path"), ImageArg(image, "image"));
  }, py::arg("path"), py::arg("image"),
     "Writes a uint8 image ((H, W, 3) RGB or (H, W) grey) as PNG, atomically.");

  py::class_<env::HouseWorld, WorldPtr>(
      m, "World",
      "A house with its navigation map and render scene, under an agent config. Shared "
      "read-only by any number of simulators.")
      .def(py::init([](const sim::House& house, py::handle agent) {
        sim::ValidateHouse(house, "house");
        return std::make_shared<env::HouseWorld>(house, AgentFrom(agent));
      }), py::arg("house"), py::arg("agent") = py::none(),
         "`agent` overrides agent settings, e.g. {'image_size': 128}.")
      .def_property_readonly("house", &env::HouseWorld::house)
      .def_property_readonly("agent", [](const env::HouseWorld& w) {
        return FromJson(sim::AgentConfigToJson(w.config()));
      })
      .def_property_readonly("image_size", [](const env::HouseWorld& w) { return w.config().image_size; })
      .def_property_readonly("num_headings", [](const env::HouseWorld& w) { return w.config().num_headings; })
      .def("is_free", [](const env::HouseWorld& w, double x, double z) { return w.nav().IsFree(x, z); },
           py::arg("x"), py::arg("z"), "True iff the agent's body fits at (x, z).")
      .def("step", [](const env::HouseWorld& w, const sim::Pose& pose, py::handle action) {
        const int a = IntArg(action, "action");
        if (a < 0 || a >= sim::kNumActions) ThrowInputError("action", std::to_string(a), "expected 0..3");
        CheckPose(w, pose, "pose");
        const sim::StepOutcome s = w.nav().Step(pose, a);
        return py::make_tuple(s.pose, s.collided);
      }, py::arg("pose"), py::arg("action"),
         "The simulator's dynamics: (pose after the action, collided).")
      .def("random_free_pose", [](const env::HouseWorld& w, uint64_t seed, int room) {
        Rng rng(seed);
        const sim::Rect b = w.house().Bounds();
        if (room < -1 || room >= static_cast<int>(w.house().rooms.size()))
          ThrowInputError("room", std::to_string(room), "no such room");
        for (int tries = 0; tries < 100000; ++tries) {
          const double x = rng.Uniform(b.x0, b.x1), z = rng.Uniform(b.z0, b.z1);
          if (w.nav().IsFree(x, z) && (room < 0 || w.house().RoomAt(x, z) == room))
            return sim::Pose{x, z, rng.UniformInt(0, w.config().num_headings - 1)};
        }
        ThrowInputError("room", std::to_string(room), "no free position found");
      }, py::arg("seed") = 0, py::arg("room") = -1,
         "A free pose drawn uniformly over the house (or room `room`), fixed by the seed.")
      .def("render", [](const env::HouseWorld& w, const sim::Pose& pose,
                        const std::vector<std::string>& outputs) {
        CheckPoseValue(pose, w.config().num_headings, "pose");
        return Render(w, pose, OutputMask(outputs, "outputs"), /*release_gil=*/true);
      }, py::arg("pose"), py::arg("outputs") = std::vector<std::string>{"rgb", "depth", "semantic", "instance"},
         "The first-person view at `pose`: a dict of arrays (rgb (H, W, 3) uint8, depth (H, W) "
         "float32 metres, semantic (H, W) uint8, instance (H, W) uint16), not copied.");

  py::class_<Simulator>(m, "Simulator",
                        "One agent in a World: reset to a pose, step actions, observe frames.")
      .def(py::init([](py::object world_or_house, const std::vector<std::string>& outputs,
                       py::handle agent) {
        WorldPtr w;
        if (py::isinstance<sim::House>(world_or_house)) {
          const sim::House& h = world_or_house.cast<const sim::House&>();
          sim::ValidateHouse(h, "house");
          w = std::make_shared<env::HouseWorld>(h, AgentFrom(agent));
        } else if (py::isinstance<env::HouseWorld>(world_or_house)) {
          if (!agent.is_none())
            ThrowInputError("agent", "given", "a World carries its agent config already");
          w = world_or_house.cast<WorldPtr>();
        } else {
          ThrowInputError("world", py::str(world_or_house.get_type()).cast<std::string>(),
                          "expected a World or a House");
        }
        const int mask = OutputMask(outputs, "outputs");
        return Simulator{w, env::Env(w, mask), mask};
      }), py::arg("world"), py::arg("outputs") = kDefaultOutputs, py::arg("agent") = py::none(),
         "`world`: a World, or a House (then `agent` may override agent settings, e.g. "
         "{'image_size': 128}); `outputs`: the frames observations hold.")
      .def("reset", [](Simulator& s, const sim::Pose& pose) {
        CheckPose(s.env.world(), pose, "pose");
        s.env.Reset(pose);
        s.started = true;
        py::dict info;  // the keys step's info has
        info["collided"] = false;
        info["stopped"] = false;
        return py::make_tuple(Render(s.env.world(), s.env.pose(), s.outputs), info);
      }, py::arg("pose"),
         "Puts the agent at `pose`; returns (observation, info), as step does.")
      .def("step", [](Simulator& s, py::handle action) {
        if (!s.started) ThrowInputError("step", "", "call reset first");
        const int a = IntArg(action, "action");
        if (a < 0 || a >= sim::kNumActions) ThrowInputError("action", std::to_string(a), "expected 0..3");
        const env::StepResult r = s.env.Step(a);
        py::dict info;
        info["collided"] = r.collided;
        info["stopped"] = r.stopped;
        return py::make_tuple(Render(s.env.world(), s.env.pose(), s.outputs), info);
      }, py::arg("action"),
         "Applies an action (FORWARD, TURN_LEFT, TURN_RIGHT, STOP); returns (observation, "
         "info with 'collided' and 'stopped').")
      .def("observe", [](const Simulator& s) {
        if (!s.started) ThrowInputError("observe", "", "call reset first");
        return Render(s.env.world(), s.env.pose(), s.outputs);
      }, "The current view, rendered again.")
      .def_property_readonly("pose", [](const Simulator& s) {
        if (!s.started) ThrowInputError("pose", "", "call reset first");
        return s.env.pose();
      })
      .def_property_readonly("world", [](const Simulator& s) { return s.world; });
}

}  // namespace nmc::python
