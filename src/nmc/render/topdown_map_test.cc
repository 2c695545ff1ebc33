#include "nmc/render/topdown_map.h"

#include <gtest/gtest.h>

#include <cmath>

#include "nmc/core/check.h"

namespace nmc::render {
namespace {

constexpr int kRed = 10;     // colour index of "red" (types.h order)
constexpr int kYellow = 14;  // "yellow"

// Two rooms side by side: a 4 x 3 m living room and a 3 x 3 m kitchen, a
// door on x = 4 from z = 1 to z = 2, and a red table in the living room.
sim::House TwoRoomHouse() {
  sim::House h;
  h.name = "test_house";
  h.rooms.push_back({sim::RoomType::kLivingRoom, {0, 0, 4, 3}});
  h.rooms.push_back({sim::RoomType::kKitchen, {4, 0, 7, 3}});
  sim::Door d;
  d.room_a = 0;
  d.room_b = 1;
  d.x0 = d.x1 = 4;
  d.z0 = 1;
  d.z1 = 2;
  h.doors.push_back(d);
  sim::Object table;
  table.type = 0;
  table.room = 0;
  table.x = 1.2;
  table.z = 2.2;
  table.width_m = 1.0;
  table.depth_m = 0.6;
  table.height_m = 0.75;
  table.color = kRed;
  h.objects.push_back(table);
  return h;
}

MapOptions PlainOptions() {
  MapOptions o;
  o.label_rooms = false;
  return o;
}

// The map pixel that holds world point (x, z).
Rgb PixelAt(const Image& img, const MapProjection& proj, double x, double z) {
  double px, py;
  proj.ToPixel(x, z, &px, &py);
  return img.Get(static_cast<int>(std::floor(px)),
                 static_cast<int>(std::floor(py)));
}

bool Same(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
bool Dark(Rgb c) { return c.r < 80 && c.g < 80 && c.b < 80; }

TEST(TopDownMapTest, ImageSizeMatchesFormula) {
  const sim::House h = TwoRoomHouse();
  MapOptions o = PlainOptions();
  Image img = RenderTopDownMap(h, o);
  EXPECT_EQ(img.width, 7 * 40 + 2 * 20);
  EXPECT_EQ(img.height, 3 * 40 + 2 * 20);

  o.pixels_per_m = 25.5;  // 7 m -> 178.5 px, rounded up
  o.margin_px = 5;
  img = RenderTopDownMap(h, o);
  EXPECT_EQ(img.width, 179 + 10);
  EXPECT_EQ(img.height, 77 + 10);
  const MapProjection p = MakeMapProjection(h, o);
  EXPECT_EQ(p.width, img.width);
  EXPECT_EQ(p.height, img.height);
}

TEST(TopDownMapTest, ProjectionMapsBoundsCornerToMargin) {
  sim::House h = TwoRoomHouse();
  for (sim::Room& r : h.rooms) {  // shift the house: bounds start at (-2, 1)
    r.cell.x0 -= 2;
    r.cell.x1 -= 2;
    r.cell.z0 += 1;
    r.cell.z1 += 1;
  }
  MapOptions o;
  o.pixels_per_m = 50;
  o.margin_px = 7;
  const MapProjection p = MakeMapProjection(h, o);
  double px, py;
  p.ToPixel(-2, 1, &px, &py);
  EXPECT_DOUBLE_EQ(px, 7);
  EXPECT_DOUBLE_EQ(py, 7);
  p.ToPixel(1, 2.5, &px, &py);
  EXPECT_DOUBLE_EQ(px, 3 * 50 + 7);
  EXPECT_DOUBLE_EQ(py, 1.5 * 50 + 7);
  double x, z;
  p.ToWorld(px, py, &x, &z);
  EXPECT_NEAR(x, 1, 1e-12);
  EXPECT_NEAR(z, 2.5, 1e-12);
}

TEST(TopDownMapTest, RoomsAreFilledByType) {
  const sim::House h = TwoRoomHouse();
  const MapOptions o = PlainOptions();
  const Image img = RenderTopDownMap(h, o);
  const MapProjection p = MakeMapProjection(h, o);
  const Rgb living = PixelAt(img, p, 2.5, 1.0);
  const Rgb kitchen = PixelAt(img, p, 5.5, 1.5);
  EXPECT_TRUE(Same(living, RoomFillColor(sim::RoomType::kLivingRoom)));
  EXPECT_TRUE(Same(kitchen, RoomFillColor(sim::RoomType::kKitchen)));
  EXPECT_FALSE(Same(living, kitchen));
}

TEST(TopDownMapTest, RoomFillColorsAreDistinctPastels) {
  for (int a = 0; a < sim::kNumRoomTypes; ++a) {
    const Rgb ca = RoomFillColor(static_cast<sim::RoomType>(a));
    EXPECT_GT(ca.r + ca.g + ca.b, 3 * 160) << a;  // light
    for (int b = 0; b < a; ++b) {
      const Rgb cb = RoomFillColor(static_cast<sim::RoomType>(b));
      const int d = std::abs(ca.r - cb.r) + std::abs(ca.g - cb.g) +
                    std::abs(ca.b - cb.b);
      EXPECT_GE(d, 30) << a << " vs " << b;
    }
  }
}

TEST(TopDownMapTest, WallsAreDarkExceptInDoorOpenings) {
  const sim::House h = TwoRoomHouse();
  const MapOptions o = PlainOptions();
  const Image img = RenderTopDownMap(h, o);
  const MapProjection p = MakeMapProjection(h, o);
  EXPECT_TRUE(Dark(PixelAt(img, p, 4.0, 0.5)));  // shared wall, no door
  EXPECT_TRUE(Dark(PixelAt(img, p, 4.0, 2.6)));
  EXPECT_TRUE(Dark(PixelAt(img, p, 0.0, 1.5)));  // exterior walls
  EXPECT_TRUE(Dark(PixelAt(img, p, 2.0, 3.0)));
  EXPECT_FALSE(Dark(PixelAt(img, p, 4.0, 1.5)));  // the door opening
  EXPECT_FALSE(Dark(PixelAt(img, p, 3.99, 1.5)));
  EXPECT_FALSE(Dark(PixelAt(img, p, 4.01, 1.5)));
}

// Path points and markers may come from a trace file or Python: a point far
// outside the house (53687090.625 m made the dot fill loop hang) or not
// finite is refused, naming it.
TEST(TopDownMapTest, PathPointsAndMarkersOutsideTheHouseAreRefused) {
  const sim::House h = TwoRoomHouse();
  MapOptions o = PlainOptions();
  o.path = {{2.5, 0.8, 0, 0}, {53687090.625, 1, 0, 0}};
  try {
    RenderTopDownMap(h, o);
    ADD_FAILURE() << "a far path point was drawn";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("path point 1"), std::string::npos) << e.what();
  }
  o.path = {{std::nan(""), 1, 0, 0}};
  EXPECT_THROW(RenderTopDownMap(h, o), InputError);
  o.path = {{2.5, 0.8, 0, 0}};
  o.markers = {{1, 1e20}};
  EXPECT_THROW(RenderTopDownMap(h, o), InputError);
  o.markers = {{1, 1}};
  EXPECT_NO_THROW(RenderTopDownMap(h, o));
}

TEST(TopDownMapTest, WallsAreAtLeastTwoPixelsThick) {
  sim::House h = TwoRoomHouse();
  h.wall_thickness_m = 0.01;
  MapOptions o = PlainOptions();
  o.pixels_per_m = 20;
  const Image img = RenderTopDownMap(h, o);
  const MapProjection p = MakeMapProjection(h, o);
  double px, py;
  p.ToPixel(4.0, 0.5, &px, &py);
  const int y = static_cast<int>(py);
  const int x = static_cast<int>(std::lround(px));
  int dark = 0;
  for (int i = x - 3; i <= x + 3; ++i) dark += Dark(img.Get(i, y)) ? 1 : 0;
  EXPECT_GE(dark, 2);
}

TEST(TopDownMapTest, ObjectFootprintHasItsColour) {
  const sim::House h = TwoRoomHouse();
  MapOptions o = PlainOptions();
  Image img = RenderTopDownMap(h, o);
  const MapProjection p = MakeMapProjection(h, o);
  EXPECT_TRUE(Same(PixelAt(img, p, 1.2, 2.2), sim::ColorRgb(kRed)));

  o.draw_objects = false;
  img = RenderTopDownMap(h, o);
  EXPECT_TRUE(Same(PixelAt(img, p, 1.2, 2.2),
                   RoomFillColor(sim::RoomType::kLivingRoom)));
}

TEST(TopDownMapTest, ObjectOnSupportAndSupportStayVisible) {
  sim::House h = TwoRoomHouse();
  sim::Object vase;  // smaller than the table, standing on it off-centre
  vase.type = 0;
  vase.room = 0;
  vase.x = 1.45;
  vase.z = 2.2;
  vase.width_m = vase.depth_m = 0.3;
  vase.base_y = 0.75;
  vase.color = kYellow;
  vase.support = 1;  // the table, once the vase is inserted before it
  // Listed before its support: it must still be drawn on top.
  h.objects.insert(h.objects.begin(), vase);
  const MapOptions o = PlainOptions();
  const Image img = RenderTopDownMap(h, o);
  const MapProjection p = MakeMapProjection(h, o);
  EXPECT_TRUE(Same(PixelAt(img, p, 1.45, 2.2), sim::ColorRgb(kYellow)));
  EXPECT_TRUE(Same(PixelAt(img, p, 0.95, 2.2), sim::ColorRgb(kRed)));
}

TEST(TopDownMapTest, PathStartIsGreenAndEndIsRed) {
  const sim::House h = TwoRoomHouse();
  MapOptions o = PlainOptions();
  o.path = {{2.5, 0.8, 0, 0}, {3.5, 1.5, 0, 0}, {4.5, 1.5, 0, 1},
            {5.5, 2.0, 10, 1}};
  o.segment_labels = {"go to door", "go to kitchen"};
  o.markers = {{6.2, 0.6}};
  const Image img = RenderTopDownMap(h, o);
  const MapProjection p = MakeMapProjection(h, o);
  const Rgb start = PixelAt(img, p, 2.5, 0.8);
  EXPECT_GT(start.g, start.r + 60);
  EXPECT_GT(start.g, start.b + 60);
  const Rgb end = PixelAt(img, p, 5.5, 2.0);
  EXPECT_GT(end.r, end.g + 100);
  EXPECT_GT(end.r, end.b + 100);
  // Somewhere on the line between the middle poses: a segment colour.
  const Rgb mid = PixelAt(img, p, 4.2, 1.5);
  EXPECT_TRUE(Same(mid, SegmentColor(1))) << int(mid.r) << "," << int(mid.g)
                                          << "," << int(mid.b);
}

TEST(TopDownMapTest, SegmentColorsAreDistinctAndCycle) {
  for (int a = -1; a < 8; ++a)
    for (int b = -1; b < a; ++b) {
      const Rgb ca = SegmentColor(a), cb = SegmentColor(b);
      EXPECT_FALSE(Same(ca, cb)) << a << " vs " << b;
    }
  EXPECT_TRUE(Same(SegmentColor(0), SegmentColor(8)));
  EXPECT_TRUE(Same(SegmentColor(-1), SegmentColor(-5)));
}

TEST(TopDownMapTest, RoomLabelsDrawDarkText) {
  const sim::House h = TwoRoomHouse();
  MapOptions o;
  o.draw_objects = false;
  const MapProjection p = MakeMapProjection(h, o);
  auto dark_near_centre = [&](const Image& img) {
    double cx, cy;
    p.ToPixel(5.5, 1.5, &cx, &cy);  // the kitchen's centre
    int dark = 0;
    for (int y = static_cast<int>(cy) - 8; y <= cy + 8; ++y)
      for (int x = static_cast<int>(cx) - 30; x <= cx + 30; ++x)
        dark += Dark(img.Get(x, y)) ? 1 : 0;
    return dark;
  };
  EXPECT_GT(dark_near_centre(RenderTopDownMap(h, o)), 10);
  o.label_rooms = false;
  EXPECT_EQ(dark_near_centre(RenderTopDownMap(h, o)), 0);
}

TEST(TopDownMapTest, RejectsBadOptions) {
  const sim::House h = TwoRoomHouse();
  MapOptions o;
  o.pixels_per_m = 0;
  EXPECT_THROW(RenderTopDownMap(h, o), InternalError);
  o = MapOptions();
  o.margin_px = -1;
  EXPECT_THROW(RenderTopDownMap(h, o), InternalError);
  o = MapOptions();
  o.num_headings = 0;
  EXPECT_THROW(RenderTopDownMap(h, o), InternalError);
}

}  // namespace
}  // namespace nmc::render
