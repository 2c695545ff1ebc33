// Top-down floor-plan maps of a house: room fills by type, walls with door
// openings, object footprints, room and object labels, and an optional agent
// path with a legend. Used for debugging, dataset previews and figures.
//
// Map frame: world x runs to the right and world z downwards (north up), so
// a map reads like the floor plan seen from above.
#ifndef NMC_RENDER_TOPDOWN_MAP_H_
#define NMC_RENDER_TOPDOWN_MAP_H_

#include <string>
#include <utility>
#include <vector>

#include "nmc/core/image.h"
#include "nmc/sim/house.h"
#include "nmc/sim/types.h"

namespace nmc::render {

// One agent pose on a drawn path.
struct MapPathPoint {
  double x = 0, z = 0;    // position (metres, world frame)
  int heading_index = 0;  // yaw = heading_index * 360 / num_headings degrees
  int segment = -1;       // colour group (e.g. subgoal index); -1 = default
};

// What RenderTopDownMap draws and at which scale.
struct MapOptions {
  double pixels_per_m = 40;  // scale; must be > 0
  int margin_px = 20;        // blank border around the house; must be >= 0
  bool label_rooms = true;   // room type name ("living room") at its centre
  bool label_objects = false;  // small object type names next to objects
  bool draw_objects = true;
  // Optional agent path: a polyline with a dot per pose; the start is marked
  // by a green dot, the end by a red dot, both with a heading tick. The line
  // into point i takes SegmentColor(path[i].segment).
  std::vector<MapPathPoint> path;
  // Turns heading_index into a yaw: yaw = heading_index * 360 / num_headings
  // degrees, facing direction (cos yaw, sin yaw) in (x, z). Must be > 0.
  int num_headings = 40;
  // Optional legend (top-left corner): entry i names SegmentColor(i).
  std::vector<std::string> segment_labels;
  // Optional extra marked points (x, z), e.g. a navigation target; drawn as
  // magenta bullseyes under the path.
  std::vector<std::pair<double, double>> markers;
  // Text scale for labels and the legend; 0 picks one from pixels_per_m.
  int text_scale = 0;
};

// The affine map from world (x, z) to map pixels used by RenderTopDownMap,
// so that callers can draw more on a rendered map. Pixel (i, j) covers the
// continuous square [i, i + 1) x [j, j + 1).
struct MapProjection {
  double x0 = 0, z0 = 0;      // world point drawn at (margin_px, margin_px)
  double pixels_per_m = 40;
  int margin_px = 20;
  int width = 0, height = 0;  // the map's size in pixels

  // Continuous pixel coordinates of world point (x, z):
  // px = (x - x0) * pixels_per_m + margin_px, likewise py from z.
  void ToPixel(double x, double z, double* px, double* py) const;
  // The inverse of ToPixel.
  void ToWorld(double px, double py, double* x, double* z) const;
};

// The projection RenderTopDownMap(house, options) uses: x0, z0 are the
// corner of house.Bounds(); width = ceil(bounds width * pixels_per_m) +
// 2 * margin_px and likewise height from the bounds' depth. Checks that
// pixels_per_m > 0 and margin_px >= 0 (InternalError otherwise).
MapProjection MakeMapProjection(const sim::House& house,
                                const MapOptions& options);

// Draws `house` seen from above (x to the right, z downwards) at the size
// MakeMapProjection gives: each room cell filled with RoomFillColor of its
// type, walls as dark lines of the house's wall thickness (at least 2 px)
// along every cell edge except door openings, which stay open with a brown
// jamb tick at each end (outdoor rooms get lighter, thinner railings);
// objects as footprints in their colour with a dark outline and a bar on
// their front side, objects on supports drawn after and inside their
// supports with a light halo; then the labels, markers, path and legend that
// `options` ask for. Throws InternalError on invalid options.
Image RenderTopDownMap(const sim::House& house, const MapOptions& options);

// Distinct saturated colour for path segment `segment` (cycles through an
// 8-colour palette); any negative value gives the default path colour.
Rgb SegmentColor(int segment);

// The light fill colour of rooms of type `t`: 12 distinct pastels, with
// green/grey outdoor tints for balconies and patios.
Rgb RoomFillColor(sim::RoomType t);

}  // namespace nmc::render

#endif  // NMC_RENDER_TOPDOWN_MAP_H_
