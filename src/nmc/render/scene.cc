#include "nmc/render/scene.h"

#include <embree3/rtcore.h>

#include <array>
#include <cmath>
#include <mutex>

#include "nmc/core/check.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/walls.h"

namespace nmc::render {

using sim::RoomType;

namespace {

RTCDevice Device() {
  // One device for the process; Embree devices are thread-safe.
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice("threads=1,set_affinity=0");
    NMC_CHECK_MSG(d != nullptr, "Embree device creation failed: error "
                                    << rtcGetDeviceError(nullptr));
    return d;
  }();
  return device;
}

struct V3 {
  float x, y, z;
};
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 Cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Fixed directional light plus a strong ambient term; faces keep a constant
// colour. The range is narrow (0.84 .. 1.0) on purpose: an object's colour
// must still read as its name (the answer to "what color is the X?") on
// every face.
float Shade(V3 n) {
  const float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  if (len <= 0) return 0.9f;
  const float lx = 0.36f, ly = 0.80f, lz = 0.48f;  // normalised
  const float d = (n.x * lx + n.y * ly + n.z * lz) / len;
  return std::min(1.f, 0.84f + 0.16f * std::max(0.f, d) +
                           0.06f * std::abs(n.x / len));
}

class MeshBuilder {
 public:
  void Tri(V3 a, V3 b, V3 c, Rgb color, uint8_t semantic, uint16_t instance,
           Pattern pattern = Pattern::kPlain) {
    const uint32_t base = static_cast<uint32_t>(verts.size());
    verts.push_back(a);
    verts.push_back(b);
    verts.push_back(c);
    tris.push_back({base, base + 1, base + 2});
    const float s = Shade(Cross(b - a, c - a));
    info.push_back({color.r * s, color.g * s, color.b * s, semantic,
                    static_cast<uint8_t>(pattern), instance});
  }
  // Quad a-b-c-d (counter-clockwise seen from the front).
  void Quad(V3 a, V3 b, V3 c, V3 d, Rgb color, uint8_t semantic,
            uint16_t instance, Pattern pattern = Pattern::kPlain) {
    Tri(a, b, c, color, semantic, instance, pattern);
    Tri(a, c, d, color, semantic, instance, pattern);
  }

  std::vector<V3> verts;
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<TriangleInfo> info;
};

// An axis-aligned box with a colour per face: order -x, +x, -z, +z, top.
// The bottom face is never visible (everything stands on something).
void AddBox(MeshBuilder* m, V3 lo, V3 hi, const Rgb face_color[5],
            uint8_t semantic, uint16_t instance, bool bottom = false) {
  const V3 p000{lo.x, lo.y, lo.z}, p100{hi.x, lo.y, lo.z},
      p010{lo.x, hi.y, lo.z}, p110{hi.x, hi.y, lo.z}, p001{lo.x, lo.y, hi.z},
      p101{hi.x, lo.y, hi.z}, p011{lo.x, hi.y, hi.z}, p111{hi.x, hi.y, hi.z};
  m->Quad(p000, p001, p011, p010, face_color[0], semantic, instance);  // -x
  m->Quad(p100, p110, p111, p101, face_color[1], semantic, instance);  // +x
  m->Quad(p000, p010, p110, p100, face_color[2], semantic, instance);  // -z
  m->Quad(p001, p101, p111, p011, face_color[3], semantic, instance);  // +z
  m->Quad(p010, p011, p111, p110, face_color[4], semantic, instance);  // top
  if (bottom)
    m->Quad(p000, p100, p101, p001, face_color[4], semantic, instance);
}

constexpr int kCylinderSegments = 12;

// Maps unit-frame (ux, y, uz) of object o to world.
V3 ObjPoint(const sim::Object& o, float ux, float uy, float uz) {
  double x, z;
  sim::ObjectToWorld(o, ux, uz, &x, &z);
  return {static_cast<float>(x), static_cast<float>(o.base_y + uy * o.height_m),
          static_cast<float>(z)};
}

void AddPart(MeshBuilder* m, const sim::Object& o, const sim::ShapePart& p,
             Rgb color, uint8_t semantic, uint16_t instance) {
  const float x0 = p.cx - 0.5f * p.sx, x1 = p.cx + 0.5f * p.sx;
  const float y0 = p.cy - 0.5f * p.sy, y1 = p.cy + 0.5f * p.sy;
  const float z0 = p.cz - 0.5f * p.sz, z1 = p.cz + 0.5f * p.sz;
  auto P = [&](float ux, float uy, float uz) { return ObjPoint(o, ux, uy, uz); };
  switch (p.kind) {
    case sim::PrimitiveKind::kBox: {
      // Build in unit frame so rotation is handled per vertex; winding may
      // flip under rotation, which Embree does not care about, and the
      // shading uses |normal| via a fixed light so only sign of n.y matters:
      // compute the normal orientation explicitly from the face centre.
      const V3 c = P(p.cx, p.cy, p.cz);
      auto quad = [&](V3 a, V3 b, V3 cc, V3 d) {
        V3 n = Cross(b - a, cc - a);
        const V3 mid{(a.x + cc.x) / 2 - c.x, (a.y + cc.y) / 2 - c.y,
                     (a.z + cc.z) / 2 - c.z};
        if (n.x * mid.x + n.y * mid.y + n.z * mid.z < 0) std::swap(b, d);
        m->Quad(a, b, cc, d, color, semantic, instance);
      };
      quad(P(x0, y0, z0), P(x0, y0, z1), P(x0, y1, z1), P(x0, y1, z0));
      quad(P(x1, y0, z0), P(x1, y1, z0), P(x1, y1, z1), P(x1, y0, z1));
      quad(P(x0, y0, z0), P(x0, y1, z0), P(x1, y1, z0), P(x1, y0, z0));
      quad(P(x0, y0, z1), P(x1, y0, z1), P(x1, y1, z1), P(x0, y1, z1));
      quad(P(x0, y1, z0), P(x0, y1, z1), P(x1, y1, z1), P(x1, y1, z0));
      if (y0 > 1e-3f || o.base_y > 1e-3)
        quad(P(x0, y0, z0), P(x1, y0, z0), P(x1, y0, z1), P(x0, y0, z1));
      break;
    }
    case sim::PrimitiveKind::kCylinder: {
      const float rx = 0.5f * p.sx, rz = 0.5f * p.sz;
      V3 top_c = P(p.cx, y1, p.cz), bot_c = P(p.cx, y0, p.cz);
      for (int s = 0; s < kCylinderSegments; ++s) {
        const float a0 = 2 * static_cast<float>(M_PI) * s / kCylinderSegments;
        const float a1 = 2 * static_cast<float>(M_PI) * (s + 1) / kCylinderSegments;
        const float ux0 = p.cx + rx * std::cos(a0), uz0 = p.cz + rz * std::sin(a0);
        const float ux1 = p.cx + rx * std::cos(a1), uz1 = p.cz + rz * std::sin(a1);
        const V3 b0 = P(ux0, y0, uz0), b1 = P(ux1, y0, uz1);
        const V3 t0 = P(ux0, y1, uz0), t1 = P(ux1, y1, uz1);
        // Outward side normal: orient by the midpoint direction.
        V3 n = Cross(b1 - b0, t0 - b0);
        const V3 out{(b0.x + b1.x) / 2 - bot_c.x, 0, (b0.z + b1.z) / 2 - bot_c.z};
        if (n.x * out.x + n.z * out.z >= 0)
          m->Quad(b0, b1, t1, t0, color, semantic, instance);
        else
          m->Quad(b0, t0, t1, b1, color, semantic, instance);
        // Caps: top faces up, bottom faces down.
        V3 tn = Cross(t0 - top_c, t1 - top_c);
        if (tn.y >= 0) m->Tri(top_c, t0, t1, color, semantic, instance);
        else m->Tri(top_c, t1, t0, color, semantic, instance);
        if (y0 > 1e-3f || o.base_y > 1e-3) {
          V3 bn = Cross(b0 - bot_c, b1 - bot_c);
          if (bn.y <= 0) m->Tri(bot_c, b0, b1, color, semantic, instance);
          else m->Tri(bot_c, b1, b0, color, semantic, instance);
        }
      }
      break;
    }
    case sim::PrimitiveKind::kSphere: {
      const int kLat = 6, kLon = 10;
      const V3 c = P(p.cx, p.cy, p.cz);
      auto S = [&](int i, int j) {
        const float th = static_cast<float>(M_PI) * i / kLat;  // 0 top
        const float ph = 2 * static_cast<float>(M_PI) * j / kLon;
        return P(p.cx + 0.5f * p.sx * std::sin(th) * std::cos(ph),
                 p.cy + 0.5f * p.sy * std::cos(th),
                 p.cz + 0.5f * p.sz * std::sin(th) * std::sin(ph));
      };
      for (int i = 0; i < kLat; ++i)
        for (int j = 0; j < kLon; ++j) {
          V3 a = S(i, j), b = S(i + 1, j), cc = S(i + 1, j + 1), d = S(i, j + 1);
          auto tri = [&](V3 u, V3 v, V3 w) {
            V3 n = Cross(v - u, w - u);
            const V3 mid{(u.x + v.x + w.x) / 3 - c.x, (u.y + v.y + w.y) / 3 - c.y,
                         (u.z + v.z + w.z) / 3 - c.z};
            if (n.x * mid.x + n.y * mid.y + n.z * mid.z < 0) std::swap(v, w);
            m->Tri(u, v, w, color, semantic, instance);
          };
          if (i > 0) tri(a, b, cc);
          if (i < kLat - 1) tri(a, cc, d);
        }
      break;
    }
  }
}

}  // namespace

Rgb WallColor(RoomType t) {
  switch (t) {
    case RoomType::kLivingRoom: return {226, 208, 172};
    case RoomType::kBedroom: return {178, 188, 228};
    case RoomType::kKitchen: return {214, 226, 160};
    case RoomType::kDiningRoom: return {222, 164, 132};
    case RoomType::kBathroom: return {160, 214, 222};
    case RoomType::kGym: return {150, 160, 178};
    case RoomType::kGarage: return {150, 148, 140};
    case RoomType::kBalcony: return {236, 236, 236};
    case RoomType::kPatio: return {150, 110, 75};
    case RoomType::kHallway: return {188, 216, 182};
    case RoomType::kOffice: return {206, 204, 196};
    case RoomType::kLaundryRoom: return {228, 196, 206};
  }
  return {200, 200, 200};
}

Rgb FloorColor(RoomType t) {
  switch (t) {
    case RoomType::kLivingRoom: return {150, 104, 64};
    case RoomType::kBedroom: return {170, 130, 96};
    case RoomType::kKitchen: return {215, 215, 210};
    case RoomType::kDiningRoom: return {112, 74, 46};
    case RoomType::kBathroom: return {200, 222, 235};
    case RoomType::kGym: return {62, 64, 70};
    case RoomType::kGarage: return {118, 118, 112};
    case RoomType::kBalcony: return {140, 122, 100};
    case RoomType::kPatio: return {176, 164, 140};
    case RoomType::kHallway: return {194, 182, 158};
    case RoomType::kOffice: return {96, 108, 132};
    case RoomType::kLaundryRoom: return {205, 205, 190};
  }
  return {150, 150, 150};
}

Rgb CeilingColor(RoomType t) {
  switch (t) {
    case RoomType::kGarage: return {170, 170, 165};
    case RoomType::kGym: return {200, 205, 215};
    case RoomType::kBathroom: return {235, 245, 245};
    default: return {242, 240, 232};
  }
}

Pattern FloorPattern(RoomType t) {
  switch (t) {
    case RoomType::kKitchen:
    case RoomType::kLaundryRoom:
    case RoomType::kHallway: return Pattern::kTiles;
    case RoomType::kBathroom: return Pattern::kSmallTiles;
    case RoomType::kLivingRoom:
    case RoomType::kBedroom:
    case RoomType::kDiningRoom:
    case RoomType::kBalcony: return Pattern::kPlanks;
    case RoomType::kPatio: return Pattern::kStone;
    default: return Pattern::kPlain;
  }
}

Rgb ExteriorWallColor() { return {205, 198, 186}; }
Rgb SkyColor() { return {150, 190, 235}; }

Scene::Scene(const sim::House& house) : ceiling_m_(house.wall_height_m) {
  MeshBuilder m;
  // Floors and ceilings.
  for (const sim::Room& r : house.rooms) {
    const float x0 = static_cast<float>(r.cell.x0), x1 = static_cast<float>(r.cell.x1);
    const float z0 = static_cast<float>(r.cell.z0), z1 = static_cast<float>(r.cell.z1);
    m.Quad({x0, 0, z0}, {x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}, FloorColor(r.type),
           sim::kClassFloor, 0, FloorPattern(r.type));
    if (!sim::IsOutdoor(r.type)) {
      const float h = static_cast<float>(house.wall_height_m);
      m.Quad({x0, h, z0}, {x1, h, z0}, {x1, h, z1}, {x0, h, z1},
             CeilingColor(r.type), sim::kClassCeiling, 0);
    }
  }
  // Walls: each face takes the colour of the room it faces.
  auto face_room_color = [&](double x, double z) {
    const int room = house.RoomAt(x, z);
    return room < 0 ? ExteriorWallColor() : WallColor(house.rooms[room].type);
  };
  for (const sim::WallBox& w : sim::BuildWalls(house)) {
    const sim::Rect& f = w.footprint;
    const double cx = f.CenterX(), cz = f.CenterZ(), e = 0.02;
    Rgb colors[5];
    colors[0] = face_room_color(f.x0 - e, cz);
    colors[1] = face_room_color(f.x1 + e, cz);
    colors[2] = face_room_color(cx, f.z0 - e);
    colors[3] = face_room_color(cx, f.z1 + e);
    colors[4] = w.room_neg >= 0 ? WallColor(house.rooms[w.room_neg].type)
                                : w.room_pos >= 0
                                      ? WallColor(house.rooms[w.room_pos].type)
                                      : ExteriorWallColor();
    AddBox(&m, {static_cast<float>(f.x0), static_cast<float>(w.y0), static_cast<float>(f.z0)},
           {static_cast<float>(f.x1), static_cast<float>(w.y1), static_cast<float>(f.z1)},
           colors, sim::kClassWall, 0, /*bottom=*/w.y0 > 0);
  }
  // Objects.
  const auto& catalog = sim::ObjectCatalog();
  for (size_t i = 0; i < house.objects.size(); ++i) {
    const sim::Object& o = house.objects[i];
    const sim::ObjectTypeInfo& info = catalog.at(o.type);
    const uint8_t semantic = static_cast<uint8_t>(sim::ObjectClass(o.type));
    const uint16_t instance = static_cast<uint16_t>(i + 1);
    for (const sim::ShapePart& p : info.parts) {
      const Rgb color = p.material == sim::PartMaterial::kMain
                            ? sim::ColorRgb(o.color)
                            : sim::MaterialRgb(p.material);
      AddPart(&m, o, p, color, semantic, instance);
    }
  }
  NMC_CHECK(house.objects.size() < 65535);

  RTCScene scene = rtcNewScene(Device());
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_NONE);
  RTCGeometry geom = rtcNewGeometry(Device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
      m.verts.size()));
  for (size_t i = 0; i < m.verts.size(); ++i) {
    vb[3 * i] = m.verts[i].x;
    vb[3 * i + 1] = m.verts[i].y;
    vb[3 * i + 2] = m.verts[i].z;
  }
  auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
      m.tris.size()));
  for (size_t i = 0; i < m.tris.size(); ++i)
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = m.tris[i][k];
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  const RTCError err = rtcGetDeviceError(Device());
  NMC_CHECK_MSG(err == RTC_ERROR_NONE, "Embree scene build failed: " << err);
  scene_ = scene;
  info_ = std::move(m.info);
}

Scene::~Scene() {
  if (scene_) rtcReleaseScene(static_cast<RTCScene>(scene_));
}

}  // namespace nmc::render
