#include "nmc/sim/catalog.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "nmc/core/check.h"

namespace nmc::sim {
namespace {

// Surface area (square metres) of `p` once the unit frame is scaled to the
// type's nominal size. Cylinders use Ramanujan's ellipse perimeter, and
// ellipsoids Knud Thomsen's approximation (within about 1%).
double PartArea(const ObjectTypeInfo& t, const ShapePart& p) {
  const double x = p.sx * t.width_m;
  const double y = p.sy * t.height_m;
  const double z = p.sz * t.depth_m;
  switch (p.kind) {
    case PrimitiveKind::kBox:
      return 2 * (x * y + x * z + y * z);
    case PrimitiveKind::kCylinder: {
      const double a = 0.5 * x, b = 0.5 * z;
      const double perimeter =
          M_PI * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));
      return perimeter * y + 2 * M_PI * a * b;
    }
    case PrimitiveKind::kSphere: {
      const double a = 0.5 * x, b = 0.5 * y, c = 0.5 * z;
      const double k = 1.6075;
      const double mean =
          (std::pow(a * b, k) + std::pow(a * c, k) + std::pow(b * c, k)) / 3;
      return 4 * M_PI * std::pow(mean, 1 / k);
    }
  }
  return 0;
}

TEST(CatalogTest, HasFiftyTypesWithUniqueNames) {
  const auto& catalog = ObjectCatalog();
  ASSERT_EQ(static_cast<int>(catalog.size()), kNumObjectTypes);
  std::set<std::string> names;
  for (const auto& t : catalog) {
    EXPECT_FALSE(t.name.empty());
    EXPECT_EQ(t.name.find(' '), std::string::npos) << t.name;
    EXPECT_TRUE(names.insert(t.name).second) << "duplicate " << t.name;
  }
  EXPECT_EQ(catalog.front().name, "basketball_hoop");
  EXPECT_EQ(catalog.back().name, "washer");
  EXPECT_TRUE(std::is_sorted(
      catalog.begin(), catalog.end(),
      [](const auto& a, const auto& b) { return a.name < b.name; }));
}

TEST(CatalogTest, ObjectTypeIdRoundTrips) {
  const auto& catalog = ObjectCatalog();
  for (int i = 0; i < static_cast<int>(catalog.size()); ++i)
    EXPECT_EQ(ObjectTypeId(catalog[i].name), i) << catalog[i].name;
  EXPECT_EQ(ObjectTypeId("unicorn"), -1);
  EXPECT_EQ(ObjectTypeId(""), -1);
  EXPECT_EQ(ObjectTypeId("sofa"), 38);
}

TEST(CatalogTest, PartsLieInsideTheUnitBox) {
  constexpr float kTol = 1e-4f;
  for (const auto& t : ObjectCatalog()) {
    EXPECT_GE(t.parts.size(), 3u) << t.name;
    EXPECT_LE(t.parts.size(), 12u) << t.name;
    for (const auto& p : t.parts) {
      EXPECT_GT(p.sx, 0) << t.name;
      EXPECT_GT(p.sy, 0) << t.name;
      EXPECT_GT(p.sz, 0) << t.name;
      EXPECT_GE(p.cx - 0.5f * p.sx, -0.5f - kTol) << t.name;
      EXPECT_LE(p.cx + 0.5f * p.sx, 0.5f + kTol) << t.name;
      EXPECT_GE(p.cy - 0.5f * p.sy, -kTol) << t.name;
      EXPECT_LE(p.cy + 0.5f * p.sy, 1.0f + kTol) << t.name;
      EXPECT_GE(p.cz - 0.5f * p.sz, -0.5f - kTol) << t.name;
      EXPECT_LE(p.cz + 0.5f * p.sz, 0.5f + kTol) << t.name;
    }
  }
}

TEST(CatalogTest, EveryTypeHasMainPartsColoursAndSize) {
  for (const auto& t : ObjectCatalog()) {
    EXPECT_TRUE(std::any_of(
        t.parts.begin(), t.parts.end(),
        [](const ShapePart& p) { return p.material == PartMaterial::kMain; }))
        << t.name;
    EXPECT_GE(t.colors.size(), 4u) << t.name;
    EXPECT_EQ(std::set<int>(t.colors.begin(), t.colors.end()).size(),
              t.colors.size())
        << t.name << ": repeated colour";
    for (int c : t.colors) {
      EXPECT_GE(c, 0) << t.name;
      EXPECT_LT(c, kNumColors) << t.name;
    }
    EXPECT_GT(t.width_m, 0) << t.name;
    EXPECT_GT(t.height_m, 0) << t.name;
    EXPECT_GT(t.depth_m, 0) << t.name;
    EXPECT_GE(t.size_jitter, 0) << t.name;
    EXPECT_LE(t.size_jitter, 0.15f) << t.name;
    if (t.placement == Placement::kWallMounted) {
      EXPECT_GT(t.mount_height_m, 0) << t.name;
    }
  }
}

TEST(CatalogTest, OnSupportTypesFitOnSupports) {
  bool any_support = false;
  for (const auto& t : ObjectCatalog()) {
    if (t.is_support) {
      any_support = true;
      EXPECT_NE(t.placement, Placement::kOnSupport) << t.name;
      EXPECT_NE(t.placement, Placement::kWallMounted) << t.name;
    }
    if (t.placement != Placement::kOnSupport) continue;
    // Even at the largest jitter, in either orientation.
    const float grow = 1 + t.size_jitter;
    const float longer = std::max(t.width_m, t.depth_m) * grow;
    const float shorter = std::min(t.width_m, t.depth_m) * grow;
    EXPECT_LE(longer, 0.6f) << t.name;
    EXPECT_LE(shorter, 0.5f) << t.name;
  }
  EXPECT_TRUE(any_support);
}

TEST(CatalogTest, EveryTypeIsLikelySomewhere) {
  for (const auto& t : ObjectCatalog()) {
    float best = 0;
    for (const auto& r : t.rooms) {
      EXPECT_GT(r.probability, 0) << t.name;
      EXPECT_LE(r.probability, 1) << t.name;
      EXPECT_GE(r.max_count, 1) << t.name;
      best = std::max(best, r.probability);
    }
    EXPECT_GE(best, 0.25f) << t.name;
  }
}

TEST(CatalogTest, EveryRoomTypeHasObjects) {
  int per_room[kNumRoomTypes] = {};
  for (const auto& t : ObjectCatalog()) {
    std::set<int> rooms;
    for (const auto& r : t.rooms) {
      const int room = static_cast<int>(r.room);
      ASSERT_GE(room, 0);
      ASSERT_LT(room, kNumRoomTypes);
      EXPECT_TRUE(rooms.insert(room).second)
          << t.name << " lists " << RoomTypeName(r.room) << " twice";
    }
    for (int room : rooms) ++per_room[room];
  }
  for (int i = 0; i < kNumRoomTypes; ++i)
    EXPECT_GE(per_room[i], 3) << RoomTypeName(static_cast<RoomType>(i));
}

TEST(CatalogTest, FewTinyTypes) {
  int tiny = 0;
  for (const auto& t : ObjectCatalog()) tiny += t.tiny;
  EXPECT_GE(tiny, 1);
  EXPECT_LE(tiny, 8);
}

TEST(CatalogTest, MainPartsDominateTheSurface) {
  for (const auto& t : ObjectCatalog()) {
    double main = 0, total = 0;
    for (const auto& p : t.parts) {
      const double a = PartArea(t, p);
      total += a;
      if (p.material == PartMaterial::kMain) main += a;
    }
    ASSERT_GT(total, 0) << t.name;
    EXPECT_GT(main / total, 0.5) << t.name << ": main covers " << main / total;
  }
}

TEST(CatalogTest, MaterialRgb) {
  EXPECT_THROW(MaterialRgb(PartMaterial::kMain), InternalError);
  const Rgb dark = MaterialRgb(PartMaterial::kDark);
  EXPECT_LT(dark.r + dark.g + dark.b, 150);
  const Rgb leaf = MaterialRgb(PartMaterial::kLeaf);
  EXPECT_GT(leaf.g, leaf.r);
  EXPECT_GT(leaf.g, leaf.b);
  for (PartMaterial m :
       {PartMaterial::kMetal, PartMaterial::kWood, PartMaterial::kGlass,
        PartMaterial::kLight, PartMaterial::kSoil})
    EXPECT_NO_THROW(MaterialRgb(m));
}

}  // namespace
}  // namespace nmc::sim
