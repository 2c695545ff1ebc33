// First-person rendering of a Scene: RGB with diffuse shading, depth in
// metres, semantic class and instance id per pixel.
#ifndef NMC_RENDER_RENDERER_H_
#define NMC_RENDER_RENDERER_H_

#include <cstdint>
#include <vector>

#include "nmc/core/image.h"
#include "nmc/render/scene.h"

namespace nmc::render {

// Which outputs to produce (bit mask).
enum Output : int {
  kRgb = 1,
  kDepth = 2,
  kSemantic = 4,
  kInstance = 8,
  kAllOutputs = 15,
};

// A pinhole camera with the House3D conventions: it looks along
// (cos yaw, 0, sin yaw), up is +y, the vertical field of view is fov_deg
// and pixels are square.
struct Camera {
  double x = 0, y = 1.0, z = 0;  // metres
  double yaw_rad = 0;
  double fov_deg = 60;
  int width = 64, height = 64;
  double far_m = 20;  // depth written where nothing is hit (sky)
};

// One rendered frame, row-major, top row first.
struct Frame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;        // width*height*3
  std::vector<float> depth;        // metres along the view axis
  std::vector<uint8_t> semantic;   // class (sim/types.h)
  std::vector<uint16_t> instance;  // object index + 1, 0 otherwise

  // Resizes the buffers selected by `outputs` for a w x h frame.
  void Resize(int w, int h, int outputs);
  Image ToImage() const;            // the RGB buffer as an Image
};

// Renders `scene` from `camera` into `frame` (outputs as selected). Thread
// safe: any number of threads may render the same scene at once.
void Render(const Scene& scene, const Camera& camera, int outputs,
            Frame* frame);

// Traces the same primary rays as Render but only finds the nearest hit
// (nothing is shaded or written): the raw Embree ceiling for Render.
// Returns a checksum of the hit distances so the work cannot be elided.
double TraceOnly(const Scene& scene, const Camera& camera);

// False-colour visualisations for people: depth as grey (near = white),
// classes and instances as distinct colours.
Image DepthToImage(const Frame& f, float max_m = 8.f);
Image SemanticToImage(const Frame& f);
Image InstanceToImage(const Frame& f);
// A distinct colour for label `id` (0 is black).
Rgb LabelColor(int id);

}  // namespace nmc::render

#endif  // NMC_RENDER_RENDERER_H_
