// Room types, object-type ids and colour names shared by the simulator, the
// question engine and the models.
#ifndef NMC_SIM_TYPES_H_
#define NMC_SIM_TYPES_H_

#include <string>

#include "nmc/core/image.h"

namespace nmc::sim {

// The 12 room types. The first nine are the rooms EQA and the paper ask
// about; hallway, office and laundry complete the plans.
enum class RoomType : int {
  kLivingRoom = 0,
  kBedroom,
  kKitchen,
  kDiningRoom,
  kBathroom,
  kGym,
  kGarage,
  kBalcony,
  kPatio,
  kHallway,
  kOffice,
  kLaundryRoom,
};
inline constexpr int kNumRoomTypes = 12;

// "living_room", "bedroom", ... (the single-token answer form).
const char* RoomTypeName(RoomType t);
// Parses a RoomTypeName; returns false if `name` is not one.
bool ParseRoomType(const std::string& name, RoomType* t);
// Balcony and patio are open to the sky (no ceiling, low railing).
bool IsOutdoor(RoomType t);

// The 15 colour names of EQA v1's answers.
inline constexpr int kNumColors = 15;
// "black", "blue", ... in EQA's order.
const char* ColorName(int color);
// Returns the colour index of `name`, or -1.
int ParseColor(const std::string& name);
// The sRGB value that renders as colour `color`.
Rgb ColorRgb(int color);

// Semantic classes written by the renderer: 0 = nothing (sky), 1 wall,
// 2 floor, 3 ceiling, then one class per object type.
inline constexpr int kClassVoid = 0;
inline constexpr int kClassWall = 1;
inline constexpr int kClassFloor = 2;
inline constexpr int kClassCeiling = 3;
inline constexpr int kFirstObjectClass = 4;
// Semantic class of object type `type` (0-based).
inline constexpr int ObjectClass(int type) { return kFirstObjectClass + type; }

}  // namespace nmc::sim

#endif  // NMC_SIM_TYPES_H_
