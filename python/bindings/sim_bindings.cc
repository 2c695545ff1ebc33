// nmc.Pose, nmc.House and the action constants.
#include "nmc/sim/catalog.h"
#include "nmc/sim/generator.h"
#include "nmc/sim/house.h"
#include "nmc/sim/house_io.h"
#include "nmc/sim/types.h"
#include "nmc/render/topdown_map.h"
#include "python/bindings/common.h"

namespace nmc::python {

namespace {

py::tuple RectTuple(const sim::Rect& r) { return py::make_tuple(r.x0, r.z0, r.x1, r.z1); }

// A list of one dict per item of `items`, each with its "index" and the
// fields `fill` sets.
template <typename T, typename Fill>
py::list DictList(const std::vector<T>& items, Fill fill) {
  py::list out;
  for (size_t i = 0; i < items.size(); ++i) {
    py::dict d;
    d["index"] = i;
    fill(items[i], i, &d);
    out.append(d);
  }
  return out;
}

py::list Rooms(const sim::House& h) {
  return DictList(h.rooms, [&h](const sim::Room& r, size_t i, py::dict* d) {
    (*d)["type"] = sim::RoomTypeName(r.type);
    (*d)["cell"] = RectTuple(r.cell);
    (*d)["interior"] = RectTuple(h.Interior(static_cast<int>(i)));
  });
}

py::list Doors(const sim::House& h) {
  return DictList(h.doors, [](const sim::Door& door, size_t, py::dict* d) {
    (*d)["rooms"] = py::make_tuple(door.room_a, door.room_b);
    (*d)["segment"] = py::make_tuple(door.x0, door.z0, door.x1, door.z1);
  });
}

py::list Objects(const sim::House& h) {
  return DictList(h.objects, [](const sim::Object& o, size_t, py::dict* d) {
    (*d)["type"] = sim::ObjectCatalog()[o.type].name;
    (*d)["room"] = o.room;
    (*d)["position"] = py::make_tuple(o.x, o.base_y, o.z);
    (*d)["size"] = py::make_tuple(o.width_m, o.height_m, o.depth_m);
    (*d)["quarter_turns"] = o.quarter_turns;
    (*d)["color"] = sim::ColorName(o.color);
    (*d)["support"] = o.support;
    (*d)["footprint"] = RectTuple(o.Footprint());
  });
}

}  // namespace

void BindSim(py::module_& m) {
  m.attr("FORWARD") = static_cast<int>(sim::kForward);
  m.attr("TURN_LEFT") = static_cast<int>(sim::kTurnLeft);
  m.attr("TURN_RIGHT") = static_cast<int>(sim::kTurnRight);
  m.attr("STOP") = static_cast<int>(sim::kStop);
  m.attr("NUM_ACTIONS") = sim::kNumActions;
  m.def("action_name", [](py::handle a) {
    const int i = IntArg(a, "action");
    if (i < 0 || i >= sim::kNumActions) ThrowInputError("action", std::to_string(i), "expected 0..3");
    return std::string(sim::ActionName(i));
  }, "The simulator's name of action 0..3 (forward, turn-left, turn-right, stop).");

  py::class_<sim::Pose>(m, "Pose", "Position (metres) and heading index of the agent.")
      .def(py::init([](double x, double z, int heading) { return sim::Pose{x, z, heading}; }),
           py::arg("x") = 0.0, py::arg("z") = 0.0, py::arg("heading") = 0)
      .def_readwrite("x", &sim::Pose::x)
      .def_readwrite("z", &sim::Pose::z)
      .def_readwrite("heading", &sim::Pose::heading)
      .def("__eq__", [](const sim::Pose& a, const sim::Pose& b) { return a == b; })
      .def("__iter__", [](const sim::Pose& p) {
        return py::iter(py::make_tuple(p.x, p.z, p.heading));
      })
      .def("__repr__", [](const sim::Pose& p) {
        return "Pose(x=" + std::to_string(p.x) + ", z=" + std::to_string(p.z) +
               ", heading=" + std::to_string(p.heading) + ")";
      });

  py::class_<sim::House>(m, "House",
                         "A house: rooms on a floor plan, doors and objects (metres; x east, "
                         "z south, y up).")
      .def_static("generate", [](uint64_t seed, py::handle config) {
        return sim::GenerateHouse(seed, sim::GeneratorConfigFromJson(
                                            JsonReader(ToJson(config, "config"), "config")));
      }, py::arg("seed"), py::arg("config") = py::none(),
         "Generates the house of `seed`; `config` overrides generator settings "
         "(e.g. {'min_rooms': 4}).")
      .def_static("load", [](py::handle path) { return sim::LoadHouse(PathArg(path, "path")); },
                  py::arg("path"), "Loads and validates a house JSON file.")
      .def_static("from_json", [](py::handle j) {
        Json json = py::isinstance<py::str>(j) ? ParseJson(j.cast<std::string>(), "house")
                                              : ToJson(j, "house");
        return sim::HouseFromJson(json, "house");
      }, py::arg("json"), "A house from its JSON (a dict or a string), validated.")
      .def("to_json", [](const sim::House& h) { return FromJson(sim::HouseToJson(h)); },
           "The house's JSON as a dict.")
      .def("save", [](const sim::House& h, py::handle path) { sim::SaveHouse(PathArg(path, "path"), h); },
           py::arg("path"), "Writes the house JSON atomically.")
      .def_readonly("name", &sim::House::name)
      .def_readonly("seed", &sim::House::seed)
      .def_property_readonly("rooms", &Rooms)
      .def_property_readonly("doors", &Doors)
      .def_property_readonly("objects", &Objects)
      .def_property_readonly("bounds", [](const sim::House& h) { return RectTuple(h.Bounds()); })
      .def("room_at", &sim::House::RoomAt, py::arg("x"), py::arg("z"),
           "Index of the room at (x, z), or -1.")
      .def("top_down_map", [](const sim::House& h, double pixels_per_m, int margin_px,
                              bool label_rooms, bool draw_objects, py::handle path) {
        render::MapOptions o;
        if (!(pixels_per_m > 0 && pixels_per_m <= 400))
          ThrowInputError("pixels_per_m", std::to_string(pixels_per_m), "expected (0, 400]");
        if (margin_px < 0 || margin_px > 1000)
          ThrowInputError("margin_px", std::to_string(margin_px), "expected [0, 1000]");
        o.pixels_per_m = pixels_per_m;
        o.margin_px = margin_px;
        o.label_rooms = label_rooms;
        o.draw_objects = draw_objects;
        if (!path.is_none())
          for (py::handle p : path) {
            const sim::Pose pose = p.cast<sim::Pose>();
            o.path.push_back({pose.x, pose.z, pose.heading, -1});
          }
        return ImageToArray(render::RenderTopDownMap(h, o));
      }, py::arg("pixels_per_m") = 40.0, py::arg("margin_px") = 20, py::arg("label_rooms") = true,
         py::arg("draw_objects") = true, py::arg("path") = py::none(),
         "The floor plan as an (H, W, 3) uint8 array, optionally with a path of Poses.")
      .def("__repr__", [](const sim::House& h) {
        return "House('" + h.name + "', rooms=" + std::to_string(h.rooms.size()) +
               ", objects=" + std::to_string(h.objects.size()) + ")";
      });

  m.def("room_types", [] {
    std::vector<std::string> out;
    for (int i = 0; i < sim::kNumRoomTypes; ++i) out.push_back(sim::RoomTypeName(static_cast<sim::RoomType>(i)));
    return out;
  }, "Room type names, by index.");
  m.def("object_types", [] {
    std::vector<std::string> out;
    for (const auto& t : sim::ObjectCatalog()) out.push_back(t.name);
    return out;
  }, "Object type names, by index (the catalogue).");
}

}  // namespace nmc::python
