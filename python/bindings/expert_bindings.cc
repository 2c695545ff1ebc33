// nmc.shortest_path: the expert's A* over the simulator's own dynamics.
#include <memory>

#include "nmc/env/env.h"
#include "nmc/expert/lifting.h"
#include "nmc/expert/planner.h"
#include "python/bindings/common.h"

namespace nmc::python {

void BindExpert(py::module_& m) {
  m.attr("NUM_SUBGOALS") = expert::kNumSubgoals;
  m.def("subgoal_name", [](py::handle id) {
    const int i = IntArg(id, "subgoal");
    if (i < 0 || i >= expert::kNumSubgoals)
      ThrowInputError("subgoal", std::to_string(i), "expected 0.." + std::to_string(expert::kNumSubgoals - 1));
    return expert::SubgoalName(i);
  }, py::arg("subgoal"), "The name of subgoal id `subgoal` (exit-room, find-room[kitchen], ...).");
  m.def("shortest_path", [](std::shared_ptr<env::HouseWorld> world, const sim::Pose& start,
                            const sim::Pose& goal, double radius_m,
                            int max_expansions) -> py::object {
    if (!world) ThrowInputError("world", "None", "expected a World");
    const env::HouseWorld& w = *world;
    const int headings = w.config().num_headings;
    CheckPoseValue(start, headings, "start");
    CheckPoseValue(goal, headings, "goal");
    if (!w.nav().IsFree(start.x, start.z))
      ThrowInputError("start", std::to_string(start.x) + ", " + std::to_string(start.z),
                      "not a free position");
    if (!(radius_m > 0 && radius_m <= 10))
      ThrowInputError("radius_m", std::to_string(radius_m), "expected (0, 10]");
    if (max_expansions < 1)
      ThrowInputError("max_expansions", std::to_string(max_expansions), "expected >= 1");
    expert::Goal g{goal.x, goal.z, goal.heading, radius_m};
    expert::PlannerConfig config;
    config.max_expansions = max_expansions;
    expert::ExpertPath path;
    bool found;
    {
      py::gil_scoped_release release;
      found = expert::PlanPath(w.nav(), start, g, config, &path);
    }
    if (!found) return py::none();
    return PathArrays(path);
  }, py::arg("world"), py::arg("start"), py::arg("goal"), py::arg("radius_m") = 0.3,
     py::arg("max_expansions") = 4000000,
     "The fewest actions from `start` to a pose within radius_m of goal's (x, z) with goal's "
     "heading: (poses (n, 3) float64, actions (n,) int32, the last one stop), or None if "
     "there is no path.");
}

}  // namespace nmc::python
