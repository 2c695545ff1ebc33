#include "nmc/core/test_files.h"
#include "nmc/sim/house_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/sim/generator.h"
#include "nmc/sim/test_houses.h"

namespace nmc::sim {
namespace {

namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  return nmc::testing::FreshDir("house_io_test", name);
}

using nmc::testing::WriteBytes;

// TwoRooms with one object in each room: valid, small, and every field of
// the format is present.
House SmallHouse() {
  House h = testing::TwoRooms();
  h.objects.push_back(testing::MakeObject("refrigerator", 1, 7.5, 1.5, 1, 0.8,
                                          1.8, 0.7, /*white*/ 13));
  h.objects.push_back(
      testing::MakeObject("sofa", 0, 2.0, 2.4, 2, 2.0, 0.85, 0.9, /*red*/ 10));
  return h;
}

TEST(HouseIoTest, JsonRoundTripOfGeneratedHouses) {
  for (uint64_t seed : {1ull, 2ull, 3ull, 42ull, 1000ull}) {
    const House h = GenerateHouse(seed);
    const Json j = HouseToJson(h);
    const std::string text = j.dump();
    const House back = HouseFromJson(ParseJson(text, "mem"), "mem");
    EXPECT_EQ(HouseToJson(back), j) << seed;
    EXPECT_EQ(HouseToJson(back).dump(), text) << seed;
    EXPECT_EQ(back.name, h.name);
    EXPECT_EQ(back.seed, h.seed);
    ASSERT_EQ(back.objects.size(), h.objects.size());
    // Doubles survive exactly.
    for (size_t k = 0; k < h.objects.size(); ++k) {
      EXPECT_EQ(back.objects[k].x, h.objects[k].x);
      EXPECT_EQ(back.objects[k].width_m, h.objects[k].width_m);
    }
  }
}

TEST(HouseIoTest, JsonHasTheDocumentedLayout) {
  const Json j = HouseToJson(SmallHouse());
  EXPECT_EQ(j["format"], "nmc-house");
  EXPECT_EQ(j["version"], kHouseFormatVersion);
  EXPECT_EQ(j["rooms"][1]["type"], "kitchen");
  EXPECT_EQ(j["rooms"][1]["cell"], Json({4.0, 0.0, 8.0, 3.0}));
  EXPECT_EQ(j["doors"][0]["rooms"], Json({0, 1}));
  EXPECT_EQ(j["doors"][0]["segment"], Json({4.0, 1.0, 4.0, 2.0}));
  EXPECT_EQ(j["objects"][0]["type"], "refrigerator");
  EXPECT_EQ(j["objects"][0]["color"], "white");
  EXPECT_EQ(j["objects"][0]["position"], Json({7.5, 0.0, 1.5}));
  EXPECT_EQ(j["objects"][0]["size"], Json({0.8, 1.8, 0.7}));
  EXPECT_EQ(j["objects"][0]["quarter_turns"], 1);
  EXPECT_EQ(j["objects"][1]["support"], -1);
}

TEST(HouseIoTest, SaveAndLoadRoundTrip) {
  const std::string dir = FreshDir("round_trip");
  for (uint64_t seed : {5ull, 77ull}) {
    const House h = GenerateHouse(seed);
    const std::string path = dir + "/house_" + std::to_string(seed) + ".json";
    SaveHouse(path, h);
    ASSERT_TRUE(fs::exists(path));
    const House back = LoadHouse(path);
    EXPECT_EQ(HouseToJson(back), HouseToJson(h)) << seed;
    // Saving again over the file gives the same bytes.
    const std::string first = ReadFile(path);
    SaveHouse(path, back);
    EXPECT_EQ(ReadFile(path), first);
  }
  const House small = SmallHouse();
  SaveHouse(dir + "/small.json", small);
  EXPECT_EQ(HouseToJson(LoadHouse(dir + "/small.json")), HouseToJson(small));
}

TEST(HouseIoTest, SaveCreatesMissingDirectories) {
  const std::string dir = FreshDir("nested");
  const std::string path = dir + "/a/b/house.json";
  SaveHouse(path, SmallHouse());
  EXPECT_EQ(HouseToJson(LoadHouse(path)), HouseToJson(SmallHouse()));
}

TEST(HouseIoTest, SaveLeavesNoTemporaryFile) {
  const std::string dir = FreshDir("atomic");
  SaveHouse(dir + "/h.json", GenerateHouse(3));
  SaveHouse(dir + "/h.json", SmallHouse());  // over an existing file
  SaveHouse(dir + "/g.json", SmallHouse());
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
  }
  EXPECT_EQ(files, 2);
  EXPECT_EQ(HouseToJson(LoadHouse(dir + "/h.json")), HouseToJson(SmallHouse()));
}

TEST(HouseIoTest, GeneratedHousesSurviveTheRoundTrip) {
  // Every generated house survives HouseToJson -> HouseFromJson, and the
  // first through SaveHouse/LoadHouse too (once, ~1% failed: see
  // GeneratorTest.ObjectsFitUnderTheCeiling).
  int failures = 0;
  uint64_t first_bad = 0;
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    const House h = GenerateHouse(seed);
    try {
      const House back = HouseFromJson(HouseToJson(h), h.name);
      EXPECT_EQ(HouseToJson(back), HouseToJson(h)) << seed;
    } catch (const InputError& e) {
      if (failures++ == 0) {
        first_bad = seed;
        ADD_FAILURE() << "seed " << seed << ": " << e.what();
      }
    }
  }
  EXPECT_EQ(failures, 0) << "of 300 houses; first seed " << first_bad;
  if (first_bad != 0) {
    // The same through a file.
    const std::string dir = FreshDir("bad_seed");
    SaveHouse(dir + "/h.json", GenerateHouse(first_bad));
    EXPECT_NO_THROW(LoadHouse(dir + "/h.json"));
  }
}

TEST(HouseIoTest, MissingFileNamesThePath) {
  const std::string path = FreshDir("missing") + "/no_such_house.json";
  try {
    LoadHouse(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(HouseIoTest, NotJsonIsRejectedNamingTheFile) {
  const std::string path = FreshDir("not_json") + "/garbage.json";
  WriteBytes(path, "this is { not json");
  try {
    LoadHouse(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("JSON"), std::string::npos) << msg;
  }
}

TEST(HouseIoTest, NonObjectRootIsRejected) {
  const std::string path = FreshDir("array") + "/array.json";
  WriteBytes(path, "[1, 2, 3]");
  try {
    LoadHouse(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

struct BadCase {
  const char* name;
  std::function<void(Json*)> spoil;
  const char* field;  // must appear in the message
};

// Each case spoils one field of a valid house file; loading must throw
// InputError naming the file and the field.
// 1e400 overflows a double while parsing: an InputError naming the file,
// not nlohmann's out_of_range.
TEST(HouseIoTest, NumberOutOfRangeIsRejectedNamingTheFile) {
  const std::string dir = FreshDir("out_of_range");
  std::string text = HouseToJson(SmallHouse()).dump();
  text.replace(text.find("\"wall_height_m\":") + 16, 3, "1e400");
  WriteBytes(dir + "/h.json", text);
  try {
    LoadHouse(dir + "/h.json");
    ADD_FAILURE() << "accepted 1e400";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/h.json"), std::string::npos) << e.what();
  }
}

TEST(HouseIoTest, MalformedFilesAreRejectedNamingFileAndField) {
  const std::string dir = FreshDir("malformed");
  const Json good = HouseToJson(SmallHouse());
  ASSERT_NO_THROW(HouseFromJson(good, "good"));
  const std::vector<BadCase> cases = {
      {"wrong_format", [](Json* j) { (*j)["format"] = "house3d"; }, "format"},
      {"format_not_string", [](Json* j) { (*j)["format"] = 7; }, "format"},
      {"wrong_version", [](Json* j) { (*j)["version"] = 2; }, "version"},
      {"missing_version", [](Json* j) { j->erase("version"); }, "version"},
      {"missing_rooms", [](Json* j) { j->erase("rooms"); }, "rooms"},
      {"rooms_not_array", [](Json* j) { (*j)["rooms"] = "many"; }, "rooms"},
      {"unknown_room_type",
       [](Json* j) { (*j)["rooms"][0]["type"] = "ballroom"; }, "rooms[0].type"},
      {"cell_x0_ge_x1",
       [](Json* j) {
         (*j)["rooms"][1]["cell"] = {8, 0, 4, 3};
       },
       "rooms[1].cell"},
      {"cell_x0_eq_x1",
       [](Json* j) {
         (*j)["rooms"][1]["cell"] = {4, 0, 4, 3};
       },
       "rooms[1].cell"},
      {"cell_three_numbers",
       [](Json* j) {
         (*j)["rooms"][0]["cell"] = {0, 0, 4};
       },
       "rooms[0].cell"},
      {"cell_not_numbers",
       [](Json* j) {
         (*j)["rooms"][0]["cell"] = {0, 0, "4", 3};
       },
       "rooms[0].cell[2]"},
      {"overlapping_rooms",
       [](Json* j) {
         (*j)["rooms"][1]["cell"] = {3, 0, 8, 3};
       },
       "rooms[1].cell"},
      {"door_to_itself",
       [](Json* j) {
         (*j)["doors"][0]["rooms"] = {1, 1};
       },
       "doors[0]"},
      {"door_to_no_room",
       [](Json* j) {
         (*j)["doors"][0]["rooms"] = {0, 5};
       },
       "doors[0]"},
      {"door_off_the_shared_wall",
       [](Json* j) {
         (*j)["doors"][0]["segment"] = {0, 1, 0, 2};
       },
       "doors[0]"},
      {"door_past_the_wall_end",
       [](Json* j) {
         (*j)["doors"][0]["segment"] = {4, 2.5, 4, 3.5};
       },
       "doors[0]"},
      {"door_not_axis_aligned",
       [](Json* j) {
         (*j)["doors"][0]["segment"] = {4, 1, 4.5, 2};
       },
       "doors[0]"},
      {"unknown_object_type",
       [](Json* j) { (*j)["objects"][1]["type"] = "hovercraft"; },
       "objects[1].type"},
      {"chartreuse",
       [](Json* j) { (*j)["objects"][1]["color"] = "chartreuse"; },
       "objects[1].color"},
      {"object_outside_its_room",
       [](Json* j) {
         (*j)["objects"][0]["position"] = {2.0, 0.0, 1.5};
       },
       "objects[0].room"},
      {"object_room_out_of_range",
       [](Json* j) { (*j)["objects"][0]["room"] = 9; }, "objects[0].room"},
      {"quarter_turns_4",
       [](Json* j) { (*j)["objects"][0]["quarter_turns"] = 4; },
       "objects[0].quarter_turns"},
      {"negative_size",
       [](Json* j) {
         (*j)["objects"][0]["size"] = {0.8, -1.8, 0.7};
       },
       "objects[0].size"},
      {"support_is_itself", [](Json* j) { (*j)["objects"][0]["support"] = 0; },
       "objects[0].support"},
      // Each would overflow a map, allocate a huge grid, wrap an index or
      // leave rooms unreachable if it were accepted.
      {"object_of_1e30_m", [](Json* j) { (*j)["objects"][0]["size"] = {1e30, 1.8, 0.7}; },
       "objects[0].size"},
      {"rooms_scaled_1e4",
       [](Json* j) {
         (*j)["rooms"][0]["cell"] = {0, 0, 4e4, 3e4};
         (*j)["rooms"][1]["cell"] = {4e4, 0, 8e4, 3e4};
       },
       "rooms[0].cell"},
      {"object_room_2_to_the_32",
       [](Json* j) { (*j)["objects"][0]["room"] = 4294967297ll; }, "objects[0].room"},
      {"no_doors", [](Json* j) { (*j)["doors"] = Json::array(); }, "doors"},
      {"negative_seed", [](Json* j) { (*j)["seed"] = -3; }, "seed"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    Json j = good;
    c.spoil(&j);
    const std::string path = dir + "/" + c.name + ".json";
    WriteBytes(path, j.dump(1));
    try {
      LoadHouse(path);
      ADD_FAILURE() << c.name << ": expected InputError";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(std::string("'") + c.field + "'"), std::string::npos)
          << "expected field '" << c.field << "' in: " << msg;
    } catch (const std::exception& e) {
      ADD_FAILURE() << c.name << ": wrong exception type: " << e.what();
    }
  }
}

TEST(HouseIoTest, HouseFromJsonNamesTheSource) {
  Json j = HouseToJson(SmallHouse());
  j["objects"][0]["color"] = "chartreuse";
  try {
    HouseFromJson(j, "my_source.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("my_source.json", 0), 0u) << msg;
    EXPECT_NE(msg.find("objects[0].color"), std::string::npos) << msg;
    EXPECT_NE(msg.find("chartreuse"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace nmc::sim
