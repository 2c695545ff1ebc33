#include "nmc/sim/generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/house_io.h"
#include "nmc/sim/nav.h"

namespace nmc::sim {
namespace {

constexpr double kEps = 1e-9;

// The houses of seeds 1..1000, generated once for the tests that sweep them.
const std::vector<House>& Houses() {
  static const std::vector<House>* houses = [] {
    auto* v = new std::vector<House>;
    for (uint64_t seed = 1; seed <= 1000; ++seed)
      v->push_back(GenerateHouse(seed));
    return v;
  }();
  return *houses;
}
const House& HouseOfSeed(uint64_t seed) { return Houses().at(seed - 1); }

bool Inside(const Rect& inner, const Rect& outer, double eps) {
  return inner.x0 >= outer.x0 - eps && inner.x1 <= outer.x1 + eps &&
         inner.z0 >= outer.z0 - eps && inner.z1 <= outer.z1 + eps;
}

TEST(GeneratorTest, SameSeedGivesTheSameHouse) {
  for (uint64_t seed : {1ull, 7ull, 123456789ull}) {
    const std::string a = HouseToJson(GenerateHouse(seed)).dump();
    const std::string b = HouseToJson(GenerateHouse(seed)).dump();
    EXPECT_EQ(a, b) << seed;
    if (seed <= 1000) {  // and the same as generated earlier in the run
      EXPECT_EQ(HouseToJson(HouseOfSeed(seed)).dump(), a) << seed;
    }
  }
}

TEST(GeneratorTest, DifferentSeedsGiveDifferentHouses) {
  std::set<std::string> dumps;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Json j = HouseToJson(GenerateHouse(seed));
    j.erase("name");  // the name and seed always differ; compare the rest
    j.erase("seed");
    dumps.insert(j.dump());
  }
  EXPECT_EQ(dumps.size(), 20u);
}

TEST(GeneratorTest, NameAndSeedAreRecorded) {
  const House h = GenerateHouse(17);
  EXPECT_EQ(h.seed, 17u);
  EXPECT_FALSE(h.name.empty());
  EXPECT_NE(h.name.find("17"), std::string::npos) << h.name;
  const GeneratorConfig cfg;
  EXPECT_DOUBLE_EQ(h.wall_height_m, cfg.wall_height_m);
  EXPECT_DOUBLE_EQ(h.wall_thickness_m, cfg.wall_thickness_m);
}

TEST(GeneratorTest, ConfigChangesTheHouse) {
  GeneratorConfig few;
  few.min_rooms = few.max_rooms = 3;
  GeneratorConfig more;
  more.min_rooms = more.max_rooms = 6;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    EXPECT_EQ(GenerateHouse(seed, few).rooms.size(), 3u) << seed;
    EXPECT_EQ(GenerateHouse(seed, more).rooms.size(), 6u) << seed;
  }
  GeneratorConfig empty;
  empty.object_density = 0;
  EXPECT_TRUE(GenerateHouse(5, empty).objects.empty());
}

// The big sweep: 1000 houses with their navigation maps and a distance
// field each.
TEST(GeneratorTest, ThousandHousesAreValidConnectedAndReachable) {
  const auto start = std::chrono::steady_clock::now();
  Houses();  // generates the 1000 houses unless an earlier test did
  const AgentConfig agent;
  int with_four = 0, dead_end = 0, junction = 0;
  for (uint64_t seed = 1; seed <= 1000; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const House& h = HouseOfSeed(seed);
    // Every generated house must load back: objects fit under the ceiling,
    // rooms don't overlap, doors lie on shared walls.
    EXPECT_NO_THROW(ValidateHouse(h, h.name));
    const int n = static_cast<int>(h.rooms.size());
    EXPECT_GE(n, GeneratorConfig{}.min_rooms);
    EXPECT_LE(n, GeneratorConfig{}.max_rooms);
    const RoomGraph g = BuildRoomGraph(h);
    EXPECT_TRUE(g.Connected());

    // Door rules and rooms that must touch the outside.
    const Rect bounds = h.Bounds();
    EXPECT_NEAR(bounds.x0, 0, kEps);
    EXPECT_NEAR(bounds.z0, 0, kEps);
    double cells_area = 0;
    for (int r = 0; r < n; ++r) {
      const Room& room = h.rooms[r];
      cells_area += room.cell.Area();
      if (room.type == RoomType::kBathroom) {
        for (const RoomGraph::Edge& e : g.neighbours[r]) {
          const RoomType other = h.rooms[e.room].type;
          EXPECT_TRUE(other == RoomType::kHallway ||
                      other == RoomType::kBedroom)
              << "bathroom " << r << " opens to " << RoomTypeName(other);
        }
      }
      if (room.type == RoomType::kGarage || room.type == RoomType::kBalcony ||
          room.type == RoomType::kPatio) {
        const Rect& c = room.cell;
        EXPECT_TRUE(std::abs(c.x0 - bounds.x0) < kEps ||
                    std::abs(c.z0 - bounds.z0) < kEps ||
                    std::abs(c.x1 - bounds.x1) < kEps ||
                    std::abs(c.z1 - bounds.z1) < kEps)
            << RoomTypeName(room.type) << " " << r << " is inside the house";
      }
    }
    // The rooms tile the (rectangular) footprint.
    EXPECT_NEAR(cells_area, bounds.Area(), 1e-6);
    if (n >= 4) {
      ++with_four;
      bool has_dead_end = false, has_junction = false;
      for (int r = 0; r < n; ++r) {
        const size_t doors = h.DoorsOf(r).size();
        has_dead_end |= doors == 1;
        has_junction |= doors >= 2;
      }
      dead_end += has_dead_end;
      junction += has_junction;
    }

    // Every room and every object can be reached on the agent's grid.
    const NavMap nav(h, agent);
    const std::vector<int> room0 = nav.CellsInRoom(0);
    ASSERT_FALSE(room0.empty());
    const DistanceField f = nav.DistanceTo(room0);
    for (int r = 0; r < n; ++r) {
      bool reached = false;
      for (int c : nav.CellsInRoom(r))
        if (std::isfinite(f.metres[c])) {
          reached = true;
          break;
        }
      EXPECT_TRUE(reached) << "room " << r << " ("
                           << RoomTypeName(h.rooms[r].type) << ")";
    }
    for (size_t k = 0; k < h.objects.size(); ++k) {
      const Object& o = h.objects[k];
      bool reached = false;
      for (int c : nav.CellsNear(o.Footprint(), 1.0))
        if (std::isfinite(f.metres[c])) {
          reached = true;
          break;
        }
      EXPECT_TRUE(reached) << "object " << k << " ("
                           << ObjectCatalog()[o.type].name << ") in room "
                           << o.room;
    }
  }
  ASSERT_GT(with_four, 500);
  EXPECT_GE(2 * dead_end, with_four) << dead_end << " of " << with_four;
  EXPECT_GE(2 * junction, with_four) << junction << " of " << with_four;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  RecordProperty("seconds", std::to_string(seconds));
  // Release builds take a few seconds; the bound only catches a blow-up
  // (sanitizer builds are slower).
  EXPECT_LT(seconds, 300);
}

TEST(GeneratorTest, AllRoomAndObjectTypesAppearIn200Houses) {
  std::set<int> room_types, object_types;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const House& h = HouseOfSeed(seed);
    for (const Room& r : h.rooms) room_types.insert(static_cast<int>(r.type));
    for (const Object& o : h.objects) object_types.insert(o.type);
  }
  EXPECT_EQ(static_cast<int>(room_types.size()), kNumRoomTypes);
  for (int t = 0; t < kNumObjectTypes; ++t)
    EXPECT_EQ(object_types.count(t), 1u) << ObjectCatalog()[t].name;
}

TEST(GeneratorTest, ObjectsStandOnTheirSupports) {
  int on_support = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const House& h = HouseOfSeed(seed);
    for (size_t k = 0; k < h.objects.size(); ++k) {
      const Object& o = h.objects[k];
      if (o.support < 0) continue;
      ++on_support;
      ASSERT_LT(o.support, static_cast<int>(h.objects.size()));
      const Object& s = h.objects[o.support];
      SCOPED_TRACE("seed " + std::to_string(seed) + " object " +
                   std::to_string(k) + " (" + ObjectCatalog()[o.type].name +
                   " on " + ObjectCatalog()[s.type].name + ")");
      EXPECT_TRUE(ObjectCatalog()[s.type].is_support);
      EXPECT_EQ(s.support, -1);  // no stacks
      EXPECT_EQ(o.room, s.room);
      EXPECT_NEAR(o.base_y, s.TopY(), 1e-9);
      EXPECT_TRUE(Inside(o.Footprint(), s.Footprint(), 1e-9));
    }
  }
  EXPECT_GT(on_support, 50);
}

TEST(GeneratorTest, ObjectsFitTheirRooms) {
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const House& h = HouseOfSeed(seed);
    for (size_t k = 0; k < h.objects.size(); ++k) {
      const Object& o = h.objects[k];
      SCOPED_TRACE("seed " + std::to_string(seed) + " object " +
                   std::to_string(k) + " (" + ObjectCatalog()[o.type].name +
                   ")");
      EXPECT_TRUE(Inside(o.Footprint(), h.Interior(o.room), 1e-6));
      EXPECT_GE(o.base_y, 0);
      // Outdoor rooms have no ceiling, and objects there may be taller than
      // the railing: only the house's wall height bounds them. (Basketball
      // hoops break this bound; ObjectsFitUnderTheCeiling covers them.)
      if (o.type != ObjectTypeId("basketball_hoop")) {
        EXPECT_LE(o.TopY(), h.wall_height_m + 1e-9);
      }
      const ObjectTypeInfo& info = ObjectCatalog()[o.type];
      EXPECT_NE(std::find(info.colors.begin(), info.colors.end(), o.color),
                info.colors.end());
      bool allowed_room = false;
      for (const RoomPrior& p : info.rooms)
        allowed_room |= p.room == h.rooms[o.room].type;
      EXPECT_TRUE(allowed_room) << RoomTypeName(h.rooms[o.room].type);
    }
  }
}

TEST(GeneratorTest, ObjectsFitUnderTheCeiling) {
  // Regression: the generator once let a basketball_hoop (2.6 m, 5% size
  // jitter) stand taller than the 2.7 m ceiling, so about 1% of houses
  // failed ValidateHouse. Every floor object must fit under the ceiling.
  std::vector<uint64_t> bad;
  for (uint64_t seed = 1; seed <= 1000; ++seed) {
    const House& h = HouseOfSeed(seed);
    for (size_t k = 0; k < h.objects.size(); ++k)
      if (h.objects[k].TopY() > h.wall_height_m) {
        if (bad.size() < 5)
          ADD_FAILURE() << "seed " << seed << " object " << k << " ("
                        << ObjectCatalog()[h.objects[k].type].name << ") is "
                        << h.objects[k].TopY() << " m tall, wall "
                        << h.wall_height_m << " m";
        bad.push_back(seed);
      }
  }
  EXPECT_TRUE(bad.empty()) << bad.size() << " of 1000 houses";
}

TEST(GeneratorTest, RoomCountsAreDrawnUniformly) {
  // GeneratorConfig documents the number of rooms as "drawn uniformly from
  // [min_rooms, max_rooms]". Each count of 6..12 should then hold about
  // 143 of 1000 houses; allow 60% of that (86), far outside chance. (The
  // original generator redrew the count after every failed floor plan and
  // larger plans fail more often: it gave only 50 ten-room houses of 3..10.)
  const GeneratorConfig cfg;
  const int counts = cfg.max_rooms - cfg.min_rooms + 1;
  std::vector<int> count(cfg.max_rooms + 1, 0);
  for (const House& h : Houses()) {
    const int n = static_cast<int>(h.rooms.size());
    ASSERT_GE(n, cfg.min_rooms);
    ASSERT_LE(n, cfg.max_rooms);
    ++count[n];
  }
  for (int n = cfg.min_rooms; n <= cfg.max_rooms; ++n)
    EXPECT_GE(count[n], 0.6 * 1000 / counts) << n << " rooms";
}

TEST(GeneratorTest, HousesHaveAPlausibleSize) {
  double total = 0;
  double smallest = 1e30, largest = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const double a = HouseOfSeed(seed).Bounds().Area();
    total += a;
    smallest = std::min(smallest, a);
    largest = std::max(largest, a);
  }
  const double mean = total / 200;
  EXPECT_GT(mean, 40);
  EXPECT_LT(mean, 400);
  EXPECT_GT(smallest, 20);
  EXPECT_LT(largest, 800);
}

}  // namespace
}  // namespace nmc::sim
