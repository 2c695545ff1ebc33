#include "nmc/sim/types.h"

#include "nmc/core/check.h"

namespace nmc::sim {

namespace {
const char* const kRoomNames[kNumRoomTypes] = {
    "living_room", "bedroom", "kitchen", "dining_room", "bathroom", "gym",
    "garage",      "balcony", "patio",   "hallway",     "office",   "laundry_room"};

const char* const kColorNames[kNumColors] = {
    "black", "blue", "brown", "green", "grey",  "maroon", "orange", "peach",
    "pink",  "purple", "red", "tan",   "teal", "white",  "yellow"};

// Chosen so that each stays nearest to its own name under the renderer's
// shading (faces keep 75% to 100% of their albedo); peach and tan are kept
// apart in blue for that reason.
const Rgb kColorRgb[kNumColors] = {
    {25, 25, 28},    {40, 80, 205},   {115, 70, 35},  {50, 150, 55},
    {135, 135, 135}, {120, 20, 45},   {240, 130, 20}, {255, 212, 182},
    {245, 140, 190}, {125, 55, 170},  {210, 30, 30},  {192, 152, 96},
    {20, 140, 140},  {240, 240, 240}, {240, 215, 40}};
}  // namespace

const char* RoomTypeName(RoomType t) {
  const int i = static_cast<int>(t);
  NMC_CHECK(i >= 0 && i < kNumRoomTypes);
  return kRoomNames[i];
}

bool ParseRoomType(const std::string& name, RoomType* t) {
  for (int i = 0; i < kNumRoomTypes; ++i)
    if (name == kRoomNames[i]) {
      *t = static_cast<RoomType>(i);
      return true;
    }
  return false;
}

bool IsOutdoor(RoomType t) {
  return t == RoomType::kBalcony || t == RoomType::kPatio;
}

const char* ColorName(int color) {
  NMC_CHECK(color >= 0 && color < kNumColors);
  return kColorNames[color];
}

int ParseColor(const std::string& name) {
  for (int i = 0; i < kNumColors; ++i)
    if (name == kColorNames[i]) return i;
  return -1;
}

Rgb ColorRgb(int color) {
  NMC_CHECK(color >= 0 && color < kNumColors);
  return kColorRgb[color];
}

}  // namespace nmc::sim
