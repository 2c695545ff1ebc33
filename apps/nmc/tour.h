// A guided tour of a house: the agent walks from room to room along
// geodesic distance fields, recording every pose.
#ifndef NMC_APPS_NMC_TOUR_H_
#define NMC_APPS_NMC_TOUR_H_

#include <vector>

#include "nmc/sim/agent.h"
#include "nmc/sim/nav.h"

namespace nmc::app {

struct TourStep {
  sim::Pose pose;
  int action = -1;   // action that led here (-1 for the start)
  int room = -1;     // room being headed for (segment colour on the map)
};

// A free starting pose near the middle of the largest room.
sim::Pose TourStart(const sim::NavMap& nav);

// Walks to the centre of each room in turn (nearest unvisited first) until
// `max_steps` actions are taken or every room is visited. Greedy on the
// distance field: turn towards the heading whose forward step lowers the
// distance most, step forward when facing it.
std::vector<TourStep> PlanTour(const sim::NavMap& nav, const sim::Pose& start,
                               int max_steps);

}  // namespace nmc::app

#endif  // NMC_APPS_NMC_TOUR_H_
