#include "nmc/render/renderer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"
#include "nmc/sim/types.h"

namespace nmc::render {

namespace {

constexpr int kTile = 4;  // 4x4 pixels = one 16-wide ray packet
constexpr float kNear = 0.02f;

// Camera-space ray offsets (u right, v up) for every pixel; rays are
// forward + u * right + v * up, so the hit distance t is already the depth
// along the view axis.
struct RayBasis {
  float fx, fz;  // forward (y component 0)
  float rx, rz;  // right
  float tan_v, tan_h;
};

RayBasis MakeBasis(const Camera& c) {
  RayBasis b;
  b.fx = static_cast<float>(std::cos(c.yaw_rad));
  b.fz = static_cast<float>(std::sin(c.yaw_rad));
  // Right of forward (fx, fz) in the x-z plane with y up: (-fz, fx).
  b.rx = -b.fz;
  b.rz = b.fx;
  b.tan_v = static_cast<float>(std::tan(c.fov_deg * M_PI / 360.0));
  b.tan_h = b.tan_v * static_cast<float>(c.width) / static_cast<float>(c.height);
  return b;
}

// Fills a 16-ray packet for the tile at (tx, ty); returns the lane count.
inline void FillPacket(const Camera& c, const RayBasis& b, int tx, int ty,
                       RTCRayHit16* rh, int valid[16]) {
  const float ox = static_cast<float>(c.x), oy = static_cast<float>(c.y),
              oz = static_cast<float>(c.z);
  const float inv_w = 2.f / c.width, inv_h = 2.f / c.height;
  for (int k = 0; k < 16; ++k) {
    const int px = tx + (k & 3), py = ty + (k >> 2);
    valid[k] = (px < c.width && py < c.height) ? -1 : 0;
    const float u = ((px + 0.5f) * inv_w - 1.f) * b.tan_h;
    const float v = (1.f - (py + 0.5f) * inv_h) * b.tan_v;
    rh->ray.org_x[k] = ox;
    rh->ray.org_y[k] = oy;
    rh->ray.org_z[k] = oz;
    rh->ray.dir_x[k] = b.fx + u * b.rx;
    rh->ray.dir_y[k] = v;
    rh->ray.dir_z[k] = b.fz + u * b.rz;
    rh->ray.tnear[k] = kNear;
    rh->ray.tfar[k] = static_cast<float>(c.far_m);
    rh->ray.time[k] = 0;
    rh->ray.mask[k] = 0xFFFFFFFFu;
    rh->ray.id[k] = k;
    rh->ray.flags[k] = 0;
    rh->hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
  }
}

// floor() for the coordinates of a house (|v| < 2^20), without the libm
// call: truncation of a shifted positive value.
inline int FastFloor(float v) {
  return static_cast<int>(v + 1048576.f) - 1048576;
}

// Floor patterns: a brightness factor from the hit point.
inline float PatternFactor(uint8_t pattern, float x, float z) {
  switch (static_cast<Pattern>(pattern)) {
    case Pattern::kPlain:
      return 1.f;
    case Pattern::kTiles: {
      const int i = (FastFloor(x * (1 / 0.4f))) +
                    (FastFloor(z * (1 / 0.4f)));
      return (i & 1) ? 0.80f : 1.f;
    }
    case Pattern::kSmallTiles: {
      const int i = (FastFloor(x * (1 / 0.2f))) +
                    (FastFloor(z * (1 / 0.2f)));
      return (i & 1) ? 0.84f : 1.f;
    }
    case Pattern::kPlanks: {
      const int row = (FastFloor(z * (1 / 0.18f)));
      const int col = (FastFloor(x * (1 / 1.2f) + 0.37f * row));
      const unsigned h = static_cast<unsigned>(row) * 73856093u ^
                         static_cast<unsigned>(col) * 19349663u;
      return 0.82f + 0.18f * ((h >> 4) & 7) / 7.f;
    }
    case Pattern::kStone: {
      const int i = (FastFloor(x * (1 / 0.6f)));
      const int j = (FastFloor(z * (1 / 0.6f) + 0.5f * i));
      const unsigned h = static_cast<unsigned>(i) * 83492791u ^
                         static_cast<unsigned>(j) * 2654435761u;
      return 0.80f + 0.2f * ((h >> 5) & 3) / 3.f;
    }
  }
  return 1.f;
}

}  // namespace

void Frame::Resize(int w, int h, int outputs) {
  width = w;
  height = h;
  const size_t n = static_cast<size_t>(w) * h;
  rgb.resize((outputs & kRgb) ? 3 * n : 0);
  depth.resize((outputs & kDepth) ? n : 0);
  semantic.resize((outputs & kSemantic) ? n : 0);
  instance.resize((outputs & kInstance) ? n : 0);
}

Image Frame::ToImage() const {
  NMC_CHECK(!rgb.empty());
  Image img(width, height);
  img.data = rgb;
  return img;
}

void Render(const Scene& scene, const Camera& c, int outputs, Frame* f) {
  NMC_CHECK(c.width > 0 && c.height > 0);
  f->Resize(c.width, c.height, outputs);
  const RayBasis b = MakeBasis(c);
  RTCScene rs = static_cast<RTCScene>(scene.rtc_scene());
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const TriangleInfo* info = scene.triangle_info().data();
  const Rgb sky = SkyColor();
  const float far = static_cast<float>(c.far_m);
  // Mild distance falloff (1% per metre, at most 10%): a depth cue that
  // leaves colours readable.
  const float falloff = 0.01f;
  const bool want_rgb = outputs & kRgb, want_depth = outputs & kDepth,
             want_sem = outputs & kSemantic, want_inst = outputs & kInstance;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int ty = 0; ty < c.height; ty += kTile) {
    for (int tx = 0; tx < c.width; tx += kTile) {
      FillPacket(c, b, tx, ty, &rh, valid);
      rtcIntersect16(valid, rs, &ctx, &rh);
      for (int k = 0; k < 16; ++k) {
        if (!valid[k]) continue;
        const int px = tx + (k & 3), py = ty + (k >> 2);
        const size_t p = static_cast<size_t>(py) * c.width + px;
        const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
        const float t = hit ? rh.ray.tfar[k] : far;
        if (want_depth) f->depth[p] = t;
        if (!hit) {
          if (want_rgb) {
            f->rgb[3 * p] = sky.r;
            f->rgb[3 * p + 1] = sky.g;
            f->rgb[3 * p + 2] = sky.b;
          }
          if (want_sem) f->semantic[p] = sim::kClassVoid;
          if (want_inst) f->instance[p] = 0;
          continue;
        }
        const TriangleInfo& ti = info[rh.hit.primID[k]];
        if (want_rgb) {
          float s = 1.f - std::min(0.1f, falloff * t);
          if (ti.pattern)
            s *= PatternFactor(ti.pattern, rh.ray.org_x[k] + t * rh.ray.dir_x[k],
                               rh.ray.org_z[k] + t * rh.ray.dir_z[k]);
          f->rgb[3 * p] = static_cast<uint8_t>(std::min(255.f, ti.r * s));
          f->rgb[3 * p + 1] = static_cast<uint8_t>(std::min(255.f, ti.g * s));
          f->rgb[3 * p + 2] = static_cast<uint8_t>(std::min(255.f, ti.b * s));
        }
        if (want_sem) f->semantic[p] = ti.semantic;
        if (want_inst) f->instance[p] = ti.instance;
      }
    }
  }
}

double TraceOnly(const Scene& scene, const Camera& c) {
  const RayBasis b = MakeBasis(c);
  RTCScene rs = static_cast<RTCScene>(scene.rtc_scene());
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  double sum = 0;
  for (int ty = 0; ty < c.height; ty += kTile)
    for (int tx = 0; tx < c.width; tx += kTile) {
      FillPacket(c, b, tx, ty, &rh, valid);
      rtcIntersect16(valid, rs, &ctx, &rh);
      sum += rh.ray.tfar[0] + rh.ray.tfar[15];
    }
  return sum;
}

Rgb LabelColor(int id) {
  if (id == 0) return {0, 0, 0};
  uint32_t h = static_cast<uint32_t>(id) * 2654435761u;
  h ^= h >> 15;
  return {static_cast<uint8_t>(64 + (h & 0xBF)),
          static_cast<uint8_t>(64 + ((h >> 8) & 0xBF)),
          static_cast<uint8_t>(64 + ((h >> 16) & 0xBF))};
}

Image DepthToImage(const Frame& f, float max_m) {
  NMC_CHECK(!f.depth.empty());
  Image img(f.width, f.height);
  for (int i = 0; i < f.width * f.height; ++i) {
    const float v = 1.f - std::min(1.f, f.depth[i] / max_m);
    const uint8_t g = static_cast<uint8_t>(255 * v);
    img.data[3 * i] = img.data[3 * i + 1] = img.data[3 * i + 2] = g;
  }
  return img;
}

Image SemanticToImage(const Frame& f) {
  NMC_CHECK(!f.semantic.empty());
  Image img(f.width, f.height);
  for (int i = 0; i < f.width * f.height; ++i) {
    const Rgb c = LabelColor(f.semantic[i]);
    img.data[3 * i] = c.r;
    img.data[3 * i + 1] = c.g;
    img.data[3 * i + 2] = c.b;
  }
  return img;
}

Image InstanceToImage(const Frame& f) {
  NMC_CHECK(!f.instance.empty());
  Image img(f.width, f.height);
  for (int i = 0; i < f.width * f.height; ++i) {
    const Rgb c = LabelColor(f.instance[i] * 7 + 3 * (f.instance[i] > 0));
    img.data[3 * i] = c.r;
    img.data[3 * i + 1] = c.g;
    img.data[3 * i + 2] = c.b;
  }
  return img;
}

}  // namespace nmc::render
