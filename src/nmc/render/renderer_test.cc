#include "nmc/render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/render/scene.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/test_houses.h"
#include "nmc/sim/types.h"

namespace nmc::render {
namespace {

using sim::testing::MakeObject;

constexpr int kWhite = 13;  // colour indices (types.h order)
constexpr int kRed = 10;
constexpr float kCm = 0.01f;

// The refrigerator's front door panels span the unit frame's full width
// (x in [-0.5, 0.5]) and face +z at uz = 0.49 (catalog.cc); its handles
// stick out to 0.5 only at x in [0.36, 0.41].
constexpr double kFridgeFrontUz = 0.49;

// A refrigerator standing at (x, z) with its front turned west (quarter
// turn 1, FrontDirection (-1, 0)): unit +z maps to world -x, unit x to world
// +z. Its door face is the plane x = x - 0.49 * depth, spanning z in
// [z - 0.4, z + 0.4] and y in [0.036, 1.152] (lower door) and up to 1.8.
sim::Object WestFacingFridge(double x, double z, int color) {
  return MakeObject("refrigerator", 0, x, z, /*quarter_turns=*/1, 0.8, 1.8, 0.7,
                    color);
}

Camera EastCamera(int size = 64) {
  Camera c;
  c.x = 0.6;
  c.y = 1.0;
  c.z = 1.5;
  c.yaw_rad = 0;
  c.fov_deg = 60;
  c.width = c.height = size;
  return c;
}

size_t Pixel(const Frame& f, int x, int y) {
  return static_cast<size_t>(y) * f.width + x;
}
size_t Centre(const Frame& f) { return Pixel(f, f.width / 2, f.height / 2); }

Rgb RgbAt(const Frame& f, size_t p) {
  return {f.rgb[3 * p], f.rgb[3 * p + 1], f.rgb[3 * p + 2]};
}

double Dist2(Rgb a, double r, double g, double b) {
  return (a.r - r) * (a.r - r) + (a.g - g) * (a.g - g) + (a.b - b) * (a.b - b);
}

// Index of the palette colour nearest to `c` in RGB.
int NearestColor(Rgb c) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < sim::kNumColors; ++k) {
    const Rgb p = sim::ColorRgb(k);
    const double d = Dist2(c, p.r, p.g, p.b);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

// Index of the palette colour that, darkened by some factor in [lo, 1],
// comes nearest to `c`.
int NearestShadedColor(Rgb c, double lo) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < sim::kNumColors; ++k) {
    const Rgb p = sim::ColorRgb(k);
    for (double s = lo; s <= 1.0 + 1e-9; s += 0.0025) {
      const double d = Dist2(c, s * p.r, s * p.g, s * p.b);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
  }
  return best;
}

TEST(RendererTest, BoxInFrontGivesDepthClassAndInstance) {
  sim::House h = sim::testing::OneRoom();
  // A rug first, so that the fridge is object 1 (instance 2).
  h.objects.push_back(MakeObject("rug", 0, 1.6, 1.0, 0, 1.2, 0.01, 0.8, kRed));
  h.objects.push_back(WestFacingFridge(2.5, 1.5, kWhite));
  ASSERT_NO_THROW(sim::ValidateHouse(h, h.name));
  const Scene scene(h);
  EXPECT_GT(scene.num_triangles(), 0);
  Frame f;
  const Camera cam = EastCamera();
  Render(scene, cam, kAllOutputs, &f);
  const size_t p = Centre(f);
  const double face_x = 2.5 - kFridgeFrontUz * 0.7;  // 2.157
  EXPECT_NEAR(f.depth[p], face_x - cam.x, kCm);
  EXPECT_EQ(f.semantic[p], sim::ObjectClass(sim::ObjectTypeId("refrigerator")));
  EXPECT_EQ(f.instance[p], 2);
  // Depth is along the view axis: the same plane gives the same depth a few
  // pixels off centre (still on the door, away from the handles).
  for (int dx : {-4, 4}) {
    const size_t q = Pixel(f, f.width / 2 + dx, f.height / 2 + 2);
    EXPECT_NEAR(f.depth[q], face_x - cam.x, kCm) << dx;
    EXPECT_EQ(f.instance[q], 2) << dx;
  }
  // Moving the camera back by 0.4 m adds 0.4 m of depth.
  Camera back = cam;
  back.x -= 0.4;
  Frame g;
  Render(scene, back, kDepth, &g);
  EXPECT_NEAR(g.depth[Centre(g)], face_x - back.x, kCm);
  EXPECT_TRUE(g.rgb.empty());
  EXPECT_TRUE(g.semantic.empty());
}

TEST(RendererTest, BareWallDepthIsToTheWallFace) {
  const sim::House h = sim::testing::OneRoom();
  const Scene scene(h);
  const double half = 0.5 * h.wall_thickness_m;
  struct Case {
    double yaw;
    double expected;
  };
  // East wall at x = 4, west at x = 0, south at z = 3, north at z = 0.
  const Case cases[] = {{0, 4 - half - 0.6},
                        {M_PI, 0.6 - half},
                        {M_PI / 2, 3 - half - 1.5},
                        {-M_PI / 2, 1.5 - half}};
  for (const Case& c : cases) {
    Camera cam = EastCamera();
    cam.yaw_rad = c.yaw;
    Frame f;
    Render(scene, cam, kAllOutputs, &f);
    const size_t p = Centre(f);
    EXPECT_NEAR(f.depth[p], c.expected, kCm) << c.yaw;
    EXPECT_EQ(f.semantic[p], sim::kClassWall) << c.yaw;
    EXPECT_EQ(f.instance[p], 0) << c.yaw;
    // The wall's face takes the living room's wall colour (shaded).
    const Rgb px = RgbAt(f, p);
    const Rgb wall = WallColor(sim::RoomType::kLivingRoom);
    EXPECT_LE(px.r, wall.r);
    EXPECT_GT(px.r, 0.4 * wall.r);
  }
}

TEST(RendererTest, BottomRowSeesTheFloorAndTopRowTheCeiling) {
  const sim::House h = sim::testing::OneRoom();
  const Scene scene(h);
  const Camera cam = EastCamera();
  Frame f;
  Render(scene, cam, kAllOutputs, &f);
  // The bottom row's rays point down by (1 - 1/64) * tan(30 deg) per metre
  // forward: they meet the floor (y = 0) 1.7595 m ahead, before the wall.
  const double slope = (1 - 1.0 / cam.height) * std::tan(M_PI / 6);
  const size_t bottom = Pixel(f, f.width / 2, f.height - 1);
  EXPECT_EQ(f.semantic[bottom], sim::kClassFloor);
  EXPECT_NEAR(f.depth[bottom], cam.y / slope, kCm);
  EXPECT_EQ(f.instance[bottom], 0);
  const size_t top = Pixel(f, f.width / 2, 0);
  EXPECT_EQ(f.semantic[top], sim::kClassCeiling);
  EXPECT_NEAR(f.depth[top], (h.wall_height_m - cam.y) / slope, kCm);
  // The whole bottom row is floor; the top row is ceiling except near the
  // corners, where its rays reach the side walls first.
  for (int x = 0; x < f.width; ++x)
    EXPECT_EQ(f.semantic[Pixel(f, x, f.height - 1)], sim::kClassFloor) << x;
  for (int x = f.width / 4; x < 3 * f.width / 4; ++x)
    EXPECT_EQ(f.semantic[Pixel(f, x, 0)], sim::kClassCeiling) << x;
  EXPECT_EQ(f.semantic[Pixel(f, 0, 0)], sim::kClassWall);
  // Looking down-ish: a camera pitched down is not available, but a low
  // camera sees floor over the whole lower half.
  Camera low = cam;
  low.y = 0.3;
  Render(scene, low, kSemantic, &f);
  EXPECT_EQ(f.semantic[Pixel(f, f.width / 2, 3 * f.height / 4)],
            sim::kClassFloor);
}

TEST(RendererTest, OutdoorRoomShowsTheSky) {
  const sim::House h = sim::testing::OneBalcony();
  const Scene scene(h);
  Camera cam = EastCamera();
  cam.far_m = 20;
  Frame f;
  Render(scene, cam, kAllOutputs, &f);
  const size_t top = Pixel(f, f.width / 2, 0);
  EXPECT_EQ(f.semantic[top], sim::kClassVoid);
  EXPECT_FLOAT_EQ(f.depth[top], 20.f);
  EXPECT_EQ(f.instance[top], 0);
  const Rgb sky = SkyColor();
  const Rgb px = RgbAt(f, top);
  EXPECT_EQ(px.r, sky.r);
  EXPECT_EQ(px.g, sky.g);
  EXPECT_EQ(px.b, sky.b);
  // The whole top row is sky (no ceiling; railings are 1 m tall and the
  // camera is at 1 m), the bottom row floor.
  for (int x = 0; x < f.width; ++x) {
    EXPECT_EQ(f.semantic[Pixel(f, x, 0)], sim::kClassVoid) << x;
    EXPECT_EQ(f.semantic[Pixel(f, x, f.height - 1)], sim::kClassFloor) << x;
  }
  // The railing is below the camera: straight ahead and slightly down sees
  // it at its face (x = 3.925).
  const size_t below = Pixel(f, f.width / 2, f.height / 2 + 3);
  EXPECT_EQ(f.semantic[below], sim::kClassWall);
  EXPECT_NEAR(f.depth[below], 3.925 - cam.x, kCm);
  // far_m is what the sky's depth says.
  cam.far_m = 7.5;
  Render(scene, cam, kDepth, &f);
  EXPECT_FLOAT_EQ(f.depth[top], 7.5f);
}

TEST(RendererTest, BufferSizesFollowTheFrameSize) {
  sim::House h = sim::testing::OneRoom();
  h.objects.push_back(WestFacingFridge(2.5, 1.5, kWhite));
  const Scene scene(h);
  struct Size {
    int w, h;
  };
  for (const Size s : {Size{64, 64}, Size{224, 224}, Size{120, 90}}) {
    Camera cam = EastCamera();
    cam.width = s.w;
    cam.height = s.h;
    Frame f;
    Render(scene, cam, kAllOutputs, &f);
    const size_t n = static_cast<size_t>(s.w) * s.h;
    EXPECT_EQ(f.width, s.w);
    EXPECT_EQ(f.height, s.h);
    EXPECT_EQ(f.rgb.size(), 3 * n);
    EXPECT_EQ(f.depth.size(), n);
    EXPECT_EQ(f.semantic.size(), n);
    EXPECT_EQ(f.instance.size(), n);
    // In a closed room every pixel hits something, so every depth is
    // written (the buffers start at zero) and no pixel is sky.
    for (size_t i = 0; i < n; ++i) {
      ASSERT_GT(f.depth[i], 0.f) << s.w << "x" << s.h << " pixel " << i;
      ASSERT_LT(f.depth[i], 6.f) << s.w << "x" << s.h << " pixel " << i;
      ASSERT_NE(f.semantic[i], sim::kClassVoid) << s.w << "x" << s.h;
    }
    // The fridge is in the middle of every frame whatever its size.
    EXPECT_EQ(f.instance[Centre(f)], 1) << s.w << "x" << s.h;
    const Image img = f.ToImage();
    EXPECT_EQ(img.width, s.w);
    EXPECT_EQ(img.height, s.h);
    EXPECT_EQ(img.data, f.rgb);
    // Only the selected outputs.
    Frame g;
    Render(scene, cam, kRgb | kInstance, &g);
    EXPECT_EQ(g.rgb.size(), 3 * n);
    EXPECT_TRUE(g.depth.empty());
    EXPECT_TRUE(g.semantic.empty());
    EXPECT_EQ(g.instance.size(), n);
    EXPECT_EQ(g.rgb, f.rgb);
    EXPECT_EQ(g.instance, f.instance);
  }
}

TEST(RendererTest, RenderingIsDeterministic) {
  sim::House h = sim::testing::TwoRooms();
  h.objects.push_back(WestFacingFridge(2.5, 1.5, kRed));
  const Scene scene(h);
  Camera cam = EastCamera(96);
  cam.yaw_rad = 0.3;
  Frame a, b;
  Render(scene, cam, kAllOutputs, &a);
  Render(scene, cam, kAllOutputs, &b);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.semantic, b.semantic);
  EXPECT_EQ(a.instance, b.instance);
  // A second scene of the same house renders the same frame.
  const Scene again(h);
  Frame c;
  Render(again, cam, kAllOutputs, &c);
  EXPECT_EQ(a.rgb, c.rgb);
  EXPECT_EQ(a.depth, c.depth);
  // Reusing a frame of another size gives the same result as a fresh one.
  Frame reused;
  Camera small = cam;
  small.width = small.height = 32;
  Render(scene, small, kAllOutputs, &reused);
  Render(scene, cam, kAllOutputs, &reused);
  EXPECT_EQ(reused.rgb, a.rgb);
  EXPECT_EQ(reused.depth, a.depth);
  // And a different pose gives a different frame.
  Camera turned = cam;
  turned.yaw_rad += 0.5;
  Frame d;
  Render(scene, turned, kAllOutputs, &d);
  EXPECT_NE(a.rgb, d.rgb);
}

TEST(RendererTest, CentrePixelColourIsTheObjectColourUnderShading) {
  // Faces are shaded by a fixed light (ambient 0.62 and up) and a distance
  // falloff (3% per metre): within 2 m of the camera a face keeps at least
  // 55% of its albedo. The centre pixel's colour must be the object's
  // colour darkened by a factor in [0.55, 1], not any other colour's, for
  // each of the four faces the camera can look at.
  for (int turns = 0; turns < 4; ++turns) {
    for (int color = 0; color < sim::kNumColors; ++color) {
      sim::House h = sim::testing::OneRoom();
      h.objects.push_back(
          MakeObject("refrigerator", 0, 2.0, 1.5, turns, 0.8, 1.8, 0.7, color));
      const Scene scene(h);
      double fx, fz;
      sim::FrontDirection(turns, &fx, &fz);
      Camera cam = EastCamera();
      cam.x = 2.0 + 1.5 * fx;
      cam.z = 1.5 + 1.2 * fz;
      cam.yaw_rad = std::atan2(-fz, -fx);  // facing the fridge's front
      Frame f;
      Render(scene, cam, kAllOutputs, &f);
      const size_t p = Centre(f);
      ASSERT_EQ(f.instance[p], 1) << turns;
      const Rgb px = RgbAt(f, p);
      EXPECT_EQ(NearestShadedColor(px, 0.55), color)
          << "turns " << turns << " " << sim::ColorName(color)
          << " renders as (" << int(px.r) << ", " << int(px.g) << ", "
          << int(px.b) << ")";
    }
  }
}

TEST(RendererTest, CentrePixelColourIsNearestToTheObjectColour) {
  // The centre pixel of an object is nearest (in RGB) to its own palette
  // colour: shading keeps faces at 75-100% of their albedo and the palette
  // keeps neighbours (peach/tan, white/grey, red/maroon) apart under it.
  // (Regression: with the first shading, 9 of 15 colours read as another.)
  for (int color :
       sim::ObjectCatalog()[sim::ObjectTypeId("refrigerator")].colors) {
    sim::House h = sim::testing::OneRoom();
    h.objects.push_back(WestFacingFridge(2.5, 1.5, color));
    const Scene scene(h);
    Frame f;
    Render(scene, EastCamera(), kRgb | kInstance, &f);
    const size_t p = Centre(f);
    ASSERT_EQ(f.instance[p], 1);
    const Rgb px = RgbAt(f, p);
    EXPECT_EQ(NearestColor(px), color)
        << sim::ColorName(color) << " renders as (" << int(px.r) << ", "
        << int(px.g) << ", " << int(px.b) << "), nearest to "
        << sim::ColorName(NearestColor(px));
  }
}

TEST(RendererTest, PatternedFloorsFarFromTheOrigin) {
  // Patterns far from the origin (the plank and stone hashes once
  // overflowed signed ints there; they are unsigned now: run the debug
  // preset's UBSan to check).
  sim::House h = sim::testing::EmptyHouse("far_floors");
  h.rooms.push_back({sim::RoomType::kLivingRoom, {20, 10, 24, 16}});  // planks
  h.rooms.push_back({sim::RoomType::kPatio, {24, 10, 28, 16}});       // stone
  h.doors.push_back(sim::testing::MakeDoor(0, 1, 24, 11, 24, 12));
  ASSERT_NO_THROW(sim::ValidateHouse(h, h.name));
  const Scene scene(h);
  struct Case {
    double x;
    sim::RoomType type;
  };
  for (const Case c : {Case{22, sim::RoomType::kLivingRoom},
                       Case{26, sim::RoomType::kPatio}}) {
    Camera cam;
    cam.x = c.x;
    cam.z = 10.6;
    cam.y = 1.0;
    cam.yaw_rad = M_PI / 2;  // south, along the floor
    cam.width = cam.height = 64;
    Frame f;
    Render(scene, cam, kAllOutputs, &f);
    const Rgb floor = FloorColor(c.type);
    int floor_pixels = 0;
    std::vector<int> reds;
    // The lower rows, away from the side walls.
    for (int y = f.height - 12; y < f.height; ++y)
      for (int x = 8; x < f.width - 8; ++x) {
        const size_t p = Pixel(f, x, y);
        ASSERT_EQ(f.semantic[p], sim::kClassFloor) << x << " " << y;
        ++floor_pixels;
        const Rgb px = RgbAt(f, p);
        // Albedo x top-face light x falloff x pattern factor (>= 0.8).
        EXPECT_LE(px.r, floor.r);
        EXPECT_GE(px.r, 0.5 * floor.r) << sim::RoomTypeName(c.type);
        reds.push_back(px.r);
      }
    EXPECT_EQ(floor_pixels, 12 * 48);
    // The pattern shows: the floor is not one flat colour.
    const auto [lo, hi] = std::minmax_element(reds.begin(), reds.end());
    EXPECT_GT(*hi - *lo, 0.08 * floor.r) << sim::RoomTypeName(c.type);
  }
}

TEST(RendererTest, TraceOnlyReturnsAPositiveChecksum) {
  sim::House h = sim::testing::OneRoom();
  h.objects.push_back(WestFacingFridge(2.5, 1.5, kWhite));
  const Scene scene(h);
  const Camera cam = EastCamera();
  const double a = TraceOnly(scene, cam);
  EXPECT_GT(a, 0);
  EXPECT_TRUE(std::isfinite(a));
  EXPECT_EQ(TraceOnly(scene, cam), a);
  // 256 packets of 16 rays, two hit distances each, all between the near
  // plane and the farthest corner of the room.
  EXPECT_LT(a, 256 * 2 * 6.0);
  Camera turned = cam;
  turned.yaw_rad = M_PI;
  EXPECT_NE(TraceOnly(scene, turned), a);
}

TEST(RendererTest, VisualisationsHaveTheFrameSize) {
  const sim::House h = sim::testing::OneRoom();
  const Scene scene(h);
  Camera cam = EastCamera();
  cam.width = 40;
  cam.height = 24;
  Frame f;
  Render(scene, cam, kAllOutputs, &f);
  for (const Image& img :
       {DepthToImage(f), SemanticToImage(f), InstanceToImage(f)}) {
    EXPECT_EQ(img.width, 40);
    EXPECT_EQ(img.height, 24);
    EXPECT_EQ(img.data.size(), 40u * 24u * 3u);
  }
  const Rgb zero = LabelColor(0);
  EXPECT_EQ(zero.r + zero.g + zero.b, 0);
  Frame rgb_only;
  Render(scene, cam, kRgb, &rgb_only);
  EXPECT_THROW(DepthToImage(rgb_only), InternalError);
}

}  // namespace
}  // namespace nmc::render
