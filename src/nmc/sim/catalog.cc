#include "nmc/sim/catalog.h"

#include <unordered_map>
#include <utility>

#include "nmc/core/check.h"

namespace nmc::sim {

namespace {

using M = PartMaterial;
using P = Placement;
using R = RoomType;

// Colour indices in ColorName's order (types.h).
enum Color : int {
  kBlack = 0,
  kBlue,
  kBrown,
  kGreen,
  kGrey,
  kMaroon,
  kOrange,
  kPeach,
  kPink,
  kPurple,
  kRed,
  kTan,
  kTeal,
  kWhite,
  kYellow,
};

ShapePart Part(PrimitiveKind kind, float cx, float cy, float cz, float sx,
               float sy, float sz, M material) {
  ShapePart p;
  p.kind = kind;
  p.cx = cx;
  p.cy = cy;
  p.cz = cz;
  p.sx = sx;
  p.sy = sy;
  p.sz = sz;
  p.material = material;
  return p;
}

// A box given by its spans [x0, x1] x [y0, y1] x [z0, z1] in the unit frame.
ShapePart Box(float x0, float x1, float y0, float y1, float z0, float z1,
              M material = M::kMain) {
  return Part(PrimitiveKind::kBox, 0.5f * (x0 + x1), 0.5f * (y0 + y1),
              0.5f * (z0 + z1), x1 - x0, y1 - y0, z1 - z0, material);
}

// A vertical cylinder centred on (cx, cz) with full section extents sx, sz,
// standing from y0 to y1.
ShapePart Cyl(float cx, float cz, float sx, float sz, float y0, float y1,
              M material = M::kMain) {
  return Part(PrimitiveKind::kCylinder, cx, 0.5f * (y0 + y1), cz, sx, y1 - y0,
              sz, material);
}

// An ellipsoid centred on (cx, cy, cz) with full extents sx, sy, sz.
ShapePart Ell(float cx, float cy, float cz, float sx, float sy, float sz,
              M material = M::kMain) {
  return Part(PrimitiveKind::kSphere, cx, cy, cz, sx, sy, sz, material);
}

ObjectTypeInfo Type(const char* name, float width_m, float height_m,
                    float depth_m, Placement placement) {
  ObjectTypeInfo t;
  t.name = name;
  t.width_m = width_m;
  t.height_m = height_m;
  t.depth_m = depth_m;
  t.placement = placement;
  return t;
}

// Checks the invariants the rest of the simulator relies on.
void CheckType(const ObjectTypeInfo& t) {
  constexpr float kTol = 1e-4f;
  NMC_CHECK_MSG(t.width_m > 0 && t.height_m > 0 && t.depth_m > 0, t.name);
  NMC_CHECK_MSG(t.size_jitter >= 0 && t.size_jitter <= 0.15f, t.name);
  NMC_CHECK_MSG(!t.parts.empty() && !t.rooms.empty() && !t.colors.empty(),
                t.name);
  bool has_main = false;
  for (const ShapePart& p : t.parts) {
    NMC_CHECK_MSG(p.sx > 0 && p.sy > 0 && p.sz > 0, t.name);
    NMC_CHECK_MSG(p.cx - 0.5f * p.sx >= -0.5f - kTol &&
                      p.cx + 0.5f * p.sx <= 0.5f + kTol &&
                      p.cy - 0.5f * p.sy >= -kTol &&
                      p.cy + 0.5f * p.sy <= 1.0f + kTol &&
                      p.cz - 0.5f * p.sz >= -0.5f - kTol &&
                      p.cz + 0.5f * p.sz <= 0.5f + kTol,
                  t.name << ": a part leaves the unit box");
    if (p.material == M::kMain) has_main = true;
  }
  NMC_CHECK_MSG(has_main, t.name);
  for (int c : t.colors) NMC_CHECK_MSG(c >= 0 && c < kNumColors, t.name);
  for (const RoomPrior& r : t.rooms)
    NMC_CHECK_MSG(r.probability > 0 && r.probability <= 1 && r.max_count >= 1,
                  t.name);
  NMC_CHECK_MSG(t.placement != P::kWallMounted || t.mount_height_m > 0, t.name);
}

std::vector<ObjectTypeInfo> BuildCatalog() {
  std::vector<ObjectTypeInfo> c;
  c.reserve(kNumObjectTypes);

  {  // A free-standing pole stand: weighted base, pole, backboard and rim.
    ObjectTypeInfo t =
        Type("basketball_hoop", 1.2f, 2.5f, 1.2f, P::kAgainstWall);
    t.size_jitter = 0.05f;
    t.parts = {
        Box(-0.4f, 0.4f, 0.0f, 0.08f, -0.5f, 0.2f),
        Cyl(0.0f, -0.3f, 0.07f, 0.07f, 0.08f, 0.9f, M::kMetal),
        Box(-0.03f, 0.03f, 0.8f, 0.84f, -0.3f, -0.1f, M::kMetal),
        Box(-0.5f, 0.5f, 0.7f, 1.0f, -0.1f, -0.06f),
        Cyl(0.0f, 0.13f, 0.38f, 0.38f, 0.72f, 0.73f, M::kMetal),
        Cyl(0.0f, 0.13f, 0.3f, 0.3f, 0.64f, 0.72f, M::kLight),
    };
    t.rooms = {{R::kGarage, 0.35f, 1}, {R::kPatio, 0.4f, 1}};
    t.colors = {kBlack, kBlue, kRed, kWhite, kGrey, kOrange};
    c.push_back(std::move(t));
  }
  {  // Tub floor, four walls, drain and spout.
    ObjectTypeInfo t = Type("bathtub", 1.7f, 0.55f, 0.75f, P::kAgainstWall);
    t.size_jitter = 0.08f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.35f, -0.5f, 0.5f),
        Box(-0.5f, 0.5f, 0.35f, 1.0f, 0.42f, 0.5f),
        Box(-0.5f, 0.5f, 0.35f, 1.0f, -0.5f, -0.42f),
        Box(-0.5f, -0.44f, 0.35f, 1.0f, -0.42f, 0.42f),
        Box(0.44f, 0.5f, 0.35f, 1.0f, -0.42f, 0.42f),
        Cyl(-0.3f, 0.0f, 0.03f, 0.07f, 0.35f, 0.36f, M::kDark),
        Box(-0.44f, -0.38f, 0.8f, 0.86f, -0.02f, 0.02f, M::kMetal),
    };
    t.rooms = {{R::kBathroom, 0.5f, 1}};
    t.colors = {kWhite, kGrey, kBlack, kPink, kBlue, kPeach, kTan};
    c.push_back(std::move(t));
  }
  {  // Back, sides, bottom, top, two shelves and three rows of books.
    ObjectTypeInfo t = Type("bookshelf", 0.9f, 1.8f, 0.35f, P::kAgainstWall);
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 1.0f, -0.5f, -0.44f),
        Box(-0.5f, -0.45f, 0.0f, 1.0f, -0.44f, 0.5f),
        Box(0.45f, 0.5f, 0.0f, 1.0f, -0.44f, 0.5f),
        Box(-0.45f, 0.45f, 0.0f, 0.05f, -0.44f, 0.5f),
        Box(-0.45f, 0.45f, 0.96f, 1.0f, -0.44f, 0.5f),
        Box(-0.45f, 0.45f, 0.34f, 0.37f, -0.44f, 0.5f),
        Box(-0.45f, 0.45f, 0.66f, 0.69f, -0.44f, 0.5f),
        Box(-0.4f, 0.1f, 0.05f, 0.26f, -0.44f, 0.3f, M::kDark),
        Box(-0.1f, 0.4f, 0.37f, 0.57f, -0.44f, 0.3f, M::kWood),
        Box(-0.35f, 0.2f, 0.69f, 0.88f, -0.44f, 0.3f, M::kDark),
    };
    t.rooms = {{R::kOffice, 0.7f, 1},
               {R::kLivingRoom, 0.4f, 1},
               {R::kBedroom, 0.25f, 1},
               {R::kHallway, 0.15f, 1}};
    t.colors = {kBrown, kBlack, kWhite, kGrey, kTan, kMaroon, kBlue};
    c.push_back(std::move(t));
  }
  {  // Long side against the wall: four posts, two frames with mattresses
     // under duvets (pillow ends at +x stay light) and a front guard rail on
     // the upper bunk.
    ObjectTypeInfo t = Type("bunker_bed", 2.0f, 1.7f, 1.0f, P::kAgainstWall);
    t.size_jitter = 0.05f;
    t.parts = {
        Box(-0.5f, -0.46f, 0.0f, 1.0f, -0.5f, -0.42f),
        Box(0.46f, 0.5f, 0.0f, 1.0f, -0.5f, -0.42f),
        Box(-0.5f, -0.46f, 0.0f, 1.0f, 0.42f, 0.5f),
        Box(0.46f, 0.5f, 0.0f, 1.0f, 0.42f, 0.5f),
        Box(-0.46f, 0.46f, 0.1f, 0.2f, -0.46f, 0.46f),
        Box(-0.45f, 0.45f, 0.2f, 0.26f, -0.44f, 0.44f, M::kLight),
        Box(-0.45f, 0.28f, 0.26f, 0.28f, -0.45f, 0.45f),
        Box(-0.46f, 0.46f, 0.56f, 0.63f, -0.46f, 0.46f),
        Box(-0.45f, 0.45f, 0.63f, 0.69f, -0.44f, 0.44f, M::kLight),
        Box(-0.45f, 0.28f, 0.69f, 0.71f, -0.45f, 0.45f),
        Box(-0.46f, 0.1f, 0.8f, 0.84f, 0.43f, 0.47f),
    };
    t.rooms = {{R::kBedroom, 0.3f, 1}};
    t.colors = {kWhite, kBlack, kBrown, kBlue, kPink, kGrey, kRed, kTan};
    c.push_back(std::move(t));
  }
  {  // Seat, backrest at -z and four wooden legs.
    ObjectTypeInfo t = Type("chair", 0.45f, 0.9f, 0.5f, P::kFreeStanding);
    t.size_jitter = 0.08f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.46f, 0.52f, -0.42f, 0.5f),
        Box(-0.5f, 0.5f, 0.52f, 1.0f, -0.5f, -0.42f),
        Box(-0.46f, -0.38f, 0.0f, 0.46f, 0.38f, 0.46f, M::kWood),
        Box(0.38f, 0.46f, 0.0f, 0.46f, 0.38f, 0.46f, M::kWood),
        Box(-0.46f, -0.38f, 0.0f, 0.46f, -0.5f, -0.42f, M::kWood),
        Box(0.38f, 0.46f, 0.0f, 0.46f, -0.5f, -0.42f, M::kWood),
    };
    t.rooms = {{R::kDiningRoom, 0.85f, 4}, {R::kOffice, 0.75f, 2},
               {R::kKitchen, 0.5f, 4},     {R::kBalcony, 0.4f, 2},
               {R::kPatio, 0.45f, 4},      {R::kLivingRoom, 0.3f, 2},
               {R::kBedroom, 0.25f, 1}};
    t.colors = {kBlack,  kBlue, kBrown, kGreen, kGrey,  kMaroon,
                kOrange, kRed,  kTan,   kTeal,  kWhite, kYellow};
    c.push_back(std::move(t));
  }
  {  // A round case (flattened ellipsoid), a pale dial and two hands.
    ObjectTypeInfo t = Type("clock", 0.35f, 0.35f, 0.06f, P::kWallMounted);
    t.mount_height_m = 1.7f;
    t.parts = {
        Ell(0.0f, 0.5f, -0.1f, 1.0f, 1.0f, 0.8f),
        Ell(0.0f, 0.5f, 0.1f, 0.6f, 0.6f, 0.8f, M::kLight),
        Box(-0.02f, 0.02f, 0.5f, 0.78f, 0.25f, 0.5f, M::kDark),
        Box(0.0f, 0.2f, 0.48f, 0.52f, 0.25f, 0.5f, M::kDark),
    };
    t.rooms = {{R::kLivingRoom, 0.4f, 1}, {R::kKitchen, 0.35f, 1},
               {R::kDiningRoom, 0.3f, 1}, {R::kOffice, 0.3f, 1},
               {R::kHallway, 0.25f, 1},   {R::kBedroom, 0.2f, 1}};
    t.colors = {kBlack, kWhite, kBrown, kGrey, kRed, kBlue, kYellow, kTan};
    c.push_back(std::move(t));
  }
  {  // Drip tray, tower at the back, overhanging top, glass carafe.
    ObjectTypeInfo t =
        Type("coffee_machine", 0.25f, 0.35f, 0.3f, P::kOnSupport);
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.08f, -0.5f, 0.5f),
        Box(-0.5f, 0.5f, 0.08f, 0.75f, -0.5f, 0.0f),
        Box(-0.5f, 0.5f, 0.75f, 1.0f, -0.5f, 0.45f),
        Cyl(0.0f, 0.22f, 0.6f, 0.4f, 0.08f, 0.55f, M::kGlass),
        Cyl(0.0f, 0.22f, 0.64f, 0.44f, 0.55f, 0.6f, M::kDark),
        Box(0.1f, 0.4f, 0.84f, 0.92f, 0.45f, 0.48f, M::kDark),
    };
    t.rooms = {{R::kKitchen, 0.55f, 1},
               {R::kDiningRoom, 0.2f, 1},
               {R::kOffice, 0.15f, 1}};
    t.colors = {kBlack, kWhite, kRed, kGrey, kBlue, kTeal, kPeach};
    c.push_back(std::move(t));
  }
  {  // Top, drawer pedestal on the left, two legs on the right, modesty
     // panel and drawer handles.
    ObjectTypeInfo t = Type("desk", 1.2f, 0.75f, 0.6f, P::kAgainstWall);
    t.is_support = true;
    t.parts = {
        Box(-0.5f, 0.5f, 0.94f, 1.0f, -0.5f, 0.5f),
        Box(-0.48f, -0.15f, 0.0f, 0.94f, -0.46f, 0.46f),
        Box(0.42f, 0.48f, 0.0f, 0.94f, 0.38f, 0.46f),
        Box(0.42f, 0.48f, 0.0f, 0.94f, -0.46f, -0.38f),
        Box(-0.15f, 0.42f, 0.5f, 0.94f, -0.46f, -0.43f),
        Box(-0.36f, -0.27f, 0.8f, 0.83f, 0.46f, 0.49f, M::kMetal),
        Box(-0.36f, -0.27f, 0.5f, 0.53f, 0.46f, 0.49f, M::kMetal),
        Box(-0.36f, -0.27f, 0.2f, 0.23f, 0.46f, 0.49f, M::kMetal),
    };
    t.rooms = {{R::kOffice, 0.9f, 1},
               {R::kBedroom, 0.4f, 1},
               {R::kLivingRoom, 0.15f, 1}};
    t.colors = {kBrown, kBlack, kWhite, kGrey, kTan, kMaroon, kTeal};
    c.push_back(std::move(t));
  }
  {  // Body, door, control strip, handle and kick plate.
    ObjectTypeInfo t = Type("dishwasher", 0.6f, 0.85f, 0.6f, P::kAgainstWall);
    t.size_jitter = 0.03f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.06f, 1.0f, -0.5f, 0.47f),
        Box(-0.5f, 0.5f, 0.06f, 0.86f, 0.47f, 0.49f),
        Box(-0.5f, 0.5f, 0.86f, 1.0f, 0.47f, 0.49f, M::kDark),
        Box(-0.3f, 0.3f, 0.79f, 0.83f, 0.48f, 0.5f, M::kMetal),
        Box(-0.5f, 0.5f, 0.0f, 0.06f, -0.5f, 0.45f, M::kDark),
    };
    t.rooms = {{R::kKitchen, 0.55f, 1}};
    t.colors = {kWhite, kGrey, kBlack, kTan, kBlue};
    c.push_back(std::move(t));
  }
  {  // Carcass, three drawer fronts with handles, wooden plinth.
    ObjectTypeInfo t = Type("dresser", 1.2f, 0.85f, 0.5f, P::kAgainstWall);
    t.is_support = true;
    t.parts = {
        Box(-0.5f, 0.5f, 0.06f, 1.0f, -0.5f, 0.46f),
        Box(-0.47f, 0.47f, 0.1f, 0.36f, 0.46f, 0.49f),
        Box(-0.47f, 0.47f, 0.39f, 0.65f, 0.46f, 0.49f),
        Box(-0.47f, 0.47f, 0.68f, 0.94f, 0.46f, 0.49f),
        Box(-0.08f, 0.08f, 0.215f, 0.245f, 0.49f, 0.5f, M::kMetal),
        Box(-0.08f, 0.08f, 0.505f, 0.535f, 0.49f, 0.5f, M::kMetal),
        Box(-0.08f, 0.08f, 0.795f, 0.825f, 0.49f, 0.5f, M::kMetal),
        Box(-0.48f, 0.48f, 0.0f, 0.06f, -0.46f, 0.44f, M::kWood),
    };
    t.rooms = {{R::kBedroom, 0.75f, 1},
               {R::kHallway, 0.2f, 1},
               {R::kLivingRoom, 0.15f, 1}};
    t.colors = {kBrown, kWhite, kBlack, kGrey, kTan, kMaroon, kBlue, kPeach};
    c.push_back(std::move(t));
  }
  {  // A vanity: top, two drawer pedestals with a knee gap and a centre
     // drawer. (Its mirror is left out so that its top stays a support.)
    ObjectTypeInfo t =
        Type("dressing_table", 1.1f, 0.76f, 0.5f, P::kAgainstWall);
    t.is_support = true;
    t.parts = {
        Box(-0.5f, 0.5f, 0.93f, 1.0f, -0.5f, 0.5f),
        Box(-0.48f, -0.2f, 0.0f, 0.93f, -0.46f, 0.46f),
        Box(0.2f, 0.48f, 0.0f, 0.93f, -0.46f, 0.46f),
        Box(-0.2f, 0.2f, 0.8f, 0.93f, -0.44f, 0.46f),
        Box(-0.05f, 0.05f, 0.85f, 0.88f, 0.46f, 0.49f, M::kMetal),
        Box(-0.38f, -0.3f, 0.75f, 0.78f, 0.46f, 0.49f, M::kMetal),
        Box(0.3f, 0.38f, 0.75f, 0.78f, 0.46f, 0.49f, M::kMetal),
    };
    t.rooms = {{R::kBedroom, 0.45f, 1}, {R::kBathroom, 0.15f, 1}};
    t.colors = {kWhite, kBrown, kBlack, kPink, kTan, kPeach, kGrey};
    c.push_back(std::move(t));
  }
  {  // Body, dark control panel, round door (metal ring, tinted window).
    ObjectTypeInfo t = Type("dryer", 0.6f, 0.85f, 0.6f, P::kAgainstWall);
    t.size_jitter = 0.03f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 1.0f, -0.5f, 0.47f),
        Box(-0.5f, 0.5f, 0.84f, 1.0f, 0.47f, 0.49f, M::kDark),
        Ell(0.0f, 0.45f, 0.48f, 0.72f, 0.5f, 0.03f, M::kMetal),
        Ell(0.0f, 0.45f, 0.49f, 0.56f, 0.39f, 0.02f, M::kDark),
        Box(0.3f, 0.4f, 0.88f, 0.96f, 0.49f, 0.5f, M::kMetal),
    };
    t.rooms = {{R::kLaundryRoom, 0.65f, 1},
               {R::kGarage, 0.3f, 1},
               {R::kBathroom, 0.15f, 1}};
    t.colors = {kWhite, kGrey, kBlack, kBlue, kRed};
    c.push_back(std::move(t));
  }
  {  // Hearth, two pillars, lintel and mantel around a dark firebox with
     // logs and embers.
    ObjectTypeInfo t = Type("fireplace", 1.5f, 1.1f, 0.45f, P::kAgainstWall);
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.08f, -0.5f, 0.5f),
        Box(-0.5f, -0.3f, 0.08f, 0.85f, -0.5f, 0.4f),
        Box(0.3f, 0.5f, 0.08f, 0.85f, -0.5f, 0.4f),
        Box(-0.3f, 0.3f, 0.62f, 0.85f, -0.5f, 0.4f),
        Box(-0.5f, 0.5f, 0.85f, 1.0f, -0.5f, 0.5f),
        Box(-0.3f, 0.3f, 0.08f, 0.62f, -0.5f, -0.1f, M::kDark),
        Box(-0.2f, 0.2f, 0.08f, 0.15f, -0.3f, 0.0f, M::kWood),
        Ell(0.0f, 0.2f, -0.15f, 0.3f, 0.15f, 0.2f, M::kLight),
    };
    t.rooms = {{R::kLivingRoom, 0.45f, 1},
               {R::kDiningRoom, 0.1f, 1},
               {R::kBedroom, 0.1f, 1}};
    t.colors = {kBrown, kGrey, kWhite, kBlack, kMaroon, kRed, kTan};
    c.push_back(std::move(t));
  }
  {  // Cabinet base, hood, coloured back panel and front posts around the
     // glass.
    ObjectTypeInfo t = Type("fish_tank", 0.5f, 0.35f, 0.3f, P::kOnSupport);
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.3f, -0.5f, 0.5f),
        Box(-0.5f, 0.5f, 0.82f, 1.0f, -0.5f, 0.5f),
        Box(-0.5f, 0.5f, 0.3f, 0.82f, -0.5f, -0.46f),
        Box(-0.45f, 0.45f, 0.3f, 0.82f, -0.46f, 0.48f, M::kGlass),
        Box(-0.5f, -0.45f, 0.3f, 0.82f, 0.44f, 0.5f),
        Box(0.45f, 0.5f, 0.3f, 0.82f, 0.44f, 0.5f),
    };
    t.rooms = {{R::kLivingRoom, 0.3f, 1}, {R::kOffice, 0.2f, 1}};
    t.colors = {kBlack, kWhite, kGrey, kBrown, kBlue, kTeal};
    c.push_back(std::move(t));
  }
  {  // Base disc, thin pole, lampshade with a glowing bulb below it.
    ObjectTypeInfo t = Type("floor_lamp", 0.4f, 1.6f, 0.4f, P::kCorner);
    t.parts = {
        Cyl(0.0f, 0.0f, 0.7f, 0.7f, 0.0f, 0.02f, M::kDark),
        Cyl(0.0f, 0.0f, 0.06f, 0.06f, 0.02f, 0.78f, M::kMetal),
        Cyl(0.0f, 0.0f, 1.0f, 1.0f, 0.72f, 1.0f),
        Ell(0.0f, 0.71f, 0.0f, 0.3f, 0.04f, 0.3f, M::kLight),
    };
    t.rooms = {{R::kLivingRoom, 0.55f, 1},
               {R::kBedroom, 0.3f, 1},
               {R::kOffice, 0.3f, 1},
               {R::kHallway, 0.15f, 1}};
    t.colors = {kWhite, kBlack, kTan, kPeach, kBrown, kGrey, kYellow, kRed};
    c.push_back(std::move(t));
  }
  {  // Motor base, glass bowl, lid and feed tube.
    ObjectTypeInfo t =
        Type("food_processor", 0.22f, 0.4f, 0.22f, P::kOnSupport);
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.45f, -0.5f, 0.47f),
        Box(-0.2f, 0.2f, 0.15f, 0.25f, 0.47f, 0.5f, M::kDark),
        Cyl(0.0f, 0.0f, 0.85f, 0.85f, 0.45f, 0.82f, M::kGlass),
        Cyl(0.0f, 0.0f, 0.9f, 0.9f, 0.82f, 0.88f),
        Cyl(0.2f, 0.0f, 0.3f, 0.3f, 0.88f, 1.0f),
    };
    t.rooms = {{R::kKitchen, 0.4f, 1}, {R::kDiningRoom, 0.1f, 1}};
    t.colors = {kWhite, kBlack, kRed, kGrey, kBlue};
    c.push_back(std::move(t));
  }
  {  // Foot, bowl and three pieces of fruit.
    ObjectTypeInfo t = Type("fruit_bowl", 0.3f, 0.15f, 0.3f, P::kOnSupport);
    t.parts = {
        Cyl(0.0f, 0.0f, 0.5f, 0.5f, 0.0f, 0.1f),
        Cyl(0.0f, 0.0f, 1.0f, 1.0f, 0.1f, 0.55f),
        Ell(-0.18f, 0.62f, -0.05f, 0.32f, 0.6f, 0.32f, M::kLeaf),
        Ell(0.16f, 0.6f, 0.06f, 0.3f, 0.56f, 0.3f, M::kLight),
        Ell(0.0f, 0.7f, -0.22f, 0.3f, 0.56f, 0.3f, M::kWood),
    };
    t.rooms = {{R::kKitchen, 0.4f, 1}, {R::kDiningRoom, 0.45f, 1}};
    t.colors = {kWhite, kBlue, kRed, kGreen, kBrown, kTan, kBlack, kYellow};
    c.push_back(std::move(t));
  }
  {  // A treadmill: deck and belt, uprights, console with a display at -z
     // and handrails.
    ObjectTypeInfo t =
        Type("gym_equipment", 0.8f, 1.4f, 1.8f, P::kFreeStanding);
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.1f, -0.5f, 0.5f),
        Box(-0.4f, 0.4f, 0.1f, 0.12f, -0.42f, 0.46f, M::kDark),
        Box(-0.5f, -0.42f, 0.1f, 0.8f, -0.5f, -0.38f),
        Box(0.42f, 0.5f, 0.1f, 0.8f, -0.5f, -0.38f),
        Box(-0.5f, 0.5f, 0.8f, 0.9f, -0.5f, -0.3f),
        Box(-0.3f, 0.3f, 0.9f, 0.93f, -0.48f, -0.36f, M::kDark),
        Box(-0.5f, -0.45f, 0.68f, 0.72f, -0.38f, -0.1f, M::kMetal),
        Box(0.45f, 0.5f, 0.68f, 0.72f, -0.38f, -0.1f, M::kMetal),
    };
    t.rooms = {{R::kGym, 0.9f, 2}, {R::kGarage, 0.3f, 1}};
    t.colors = {kBlack, kGrey, kRed, kBlue, kWhite};
    c.push_back(std::move(t));
  }
  {  // A radiator: five fins between two headers, on metal feet, with a
     // valve.
    ObjectTypeInfo t = Type("heater", 0.8f, 0.6f, 0.12f, P::kAgainstWall);
    t.parts = {
        Box(-0.5f, 0.5f, 0.08f, 0.16f, -0.3f, 0.3f),
        Box(-0.5f, 0.5f, 0.9f, 0.98f, -0.3f, 0.3f),
        Box(-0.47f, -0.33f, 0.1f, 0.96f, -0.5f, 0.5f),
        Box(-0.27f, -0.13f, 0.1f, 0.96f, -0.5f, 0.5f),
        Box(-0.07f, 0.07f, 0.1f, 0.96f, -0.5f, 0.5f),
        Box(0.13f, 0.27f, 0.1f, 0.96f, -0.5f, 0.5f),
        Box(0.33f, 0.47f, 0.1f, 0.96f, -0.5f, 0.5f),
        Box(-0.45f, -0.35f, 0.0f, 0.08f, -0.3f, 0.3f, M::kMetal),
        Box(0.35f, 0.45f, 0.0f, 0.08f, -0.3f, 0.3f, M::kMetal),
        Cyl(0.47f, 0.0f, 0.06f, 0.3f, 0.0f, 0.1f, M::kMetal),
    };
    t.rooms = {{R::kLivingRoom, 0.3f, 1}, {R::kBedroom, 0.3f, 1},
               {R::kBathroom, 0.3f, 1},   {R::kOffice, 0.25f, 1},
               {R::kHallway, 0.25f, 1},   {R::kDiningRoom, 0.15f, 1}};
    t.colors = {kWhite, kGrey, kBlack, kTan, kRed};
    c.push_back(std::move(t));
  }
  {  // Board with a rounded nose at +x, four legs and two floor bars.
    ObjectTypeInfo t =
        Type("ironing_board", 1.3f, 0.9f, 0.4f, P::kFreeStanding);
    t.parts = {
        Box(-0.5f, 0.25f, 0.94f, 1.0f, -0.5f, 0.5f),
        Cyl(0.25f, 0.0f, 0.5f, 1.0f, 0.94f, 1.0f),
        Box(-0.33f, -0.3f, 0.0f, 0.94f, -0.4f, -0.3f, M::kMetal),
        Box(-0.33f, -0.3f, 0.0f, 0.94f, 0.3f, 0.4f, M::kMetal),
        Box(0.15f, 0.18f, 0.0f, 0.94f, -0.4f, -0.3f, M::kMetal),
        Box(0.15f, 0.18f, 0.0f, 0.94f, 0.3f, 0.4f, M::kMetal),
        Box(-0.36f, -0.27f, 0.0f, 0.03f, -0.45f, 0.45f, M::kDark),
        Box(0.12f, 0.21f, 0.0f, 0.03f, -0.45f, 0.45f, M::kDark),
    };
    t.rooms = {{R::kLaundryRoom, 0.6f, 1}, {R::kBedroom, 0.1f, 1}};
    t.colors = {kWhite, kBlue, kGrey, kPink, kRed, kGreen, kPurple, kYellow};
    c.push_back(std::move(t));
  }
  {  // Power base, body, lid with knob, handle at -x and spout at +x.
    ObjectTypeInfo t = Type("kettle", 0.22f, 0.24f, 0.16f, P::kOnSupport);
    t.tiny = true;
    t.parts = {
        Cyl(-0.05f, 0.0f, 0.72f, 0.97f, 0.0f, 0.08f, M::kDark),
        Cyl(-0.05f, 0.0f, 0.7f, 0.95f, 0.08f, 0.86f),
        Cyl(-0.05f, 0.0f, 0.5f, 0.65f, 0.86f, 0.92f),
        Cyl(-0.05f, 0.0f, 0.12f, 0.16f, 0.92f, 1.0f, M::kDark),
        Box(-0.5f, -0.38f, 0.25f, 0.85f, -0.1f, 0.1f),
        Box(0.26f, 0.5f, 0.5f, 0.7f, -0.08f, 0.08f),
    };
    t.rooms = {{R::kKitchen, 0.5f, 1}, {R::kDiningRoom, 0.15f, 1}};
    t.colors = {kWhite, kBlack, kRed, kGrey, kBlue, kTeal, kYellow};
    c.push_back(std::move(t));
  }
  {  // A floor-standing tower: cabinet on a plinth, two drivers, tweeter.
    ObjectTypeInfo t = Type("loudspeaker", 0.3f, 1.0f, 0.32f, P::kCorner);
    t.parts = {
        Box(-0.5f, 0.5f, 0.04f, 1.0f, -0.5f, 0.46f),
        Box(-0.5f, 0.5f, 0.0f, 0.04f, -0.5f, 0.46f, M::kDark),
        Ell(0.0f, 0.3f, 0.47f, 0.7f, 0.2f, 0.06f, M::kDark),
        Ell(0.0f, 0.55f, 0.47f, 0.7f, 0.2f, 0.06f, M::kDark),
        Ell(0.0f, 0.82f, 0.47f, 0.3f, 0.09f, 0.06f, M::kMetal),
    };
    t.rooms = {
        {R::kLivingRoom, 0.45f, 1}, {R::kGym, 0.35f, 1}, {R::kOffice, 0.2f, 1}};
    t.colors = {kBlack, kBrown, kWhite, kGrey, kMaroon, kTan};
    c.push_back(std::move(t));
  }
  {  // Body, door window, control panel with display, handle.
    ObjectTypeInfo t = Type("microwave", 0.5f, 0.3f, 0.38f, P::kOnSupport);
    t.size_jitter = 0.05f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 1.0f, -0.5f, 0.47f),
        Box(-0.42f, 0.12f, 0.22f, 0.8f, 0.47f, 0.5f, M::kDark),
        Box(0.26f, 0.46f, 0.15f, 0.85f, 0.47f, 0.49f, M::kMetal),
        Box(0.28f, 0.44f, 0.65f, 0.8f, 0.49f, 0.5f, M::kDark),
        Box(0.18f, 0.21f, 0.2f, 0.8f, 0.47f, 0.5f, M::kMetal),
    };
    t.rooms = {{R::kKitchen, 0.65f, 1}};
    t.colors = {kWhite, kBlack, kGrey, kRed, kBlue};
    c.push_back(std::move(t));
  }
  {  // A wide frame around the glass, with a crest on top.
    ObjectTypeInfo t = Type("mirror", 0.6f, 0.9f, 0.04f, P::kWallMounted);
    t.mount_height_m = 1.1f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 1.0f, -0.5f, 0.25f),
        Box(-0.3f, 0.3f, 0.16f, 0.84f, 0.25f, 0.5f, M::kGlass),
        Box(-0.12f, 0.12f, 0.9f, 0.98f, 0.25f, 0.4f),
    };
    t.rooms = {{R::kBathroom, 0.75f, 1},
               {R::kBedroom, 0.4f, 1},
               {R::kHallway, 0.35f, 1},
               {R::kGym, 0.3f, 1},
               {R::kLivingRoom, 0.15f, 1}};
    t.colors = {kBrown, kBlack, kWhite, kYellow, kGrey, kTan, kMaroon};
    c.push_back(std::move(t));
  }
  {  // Upholstered body and cushion on four wooden feet.
    ObjectTypeInfo t = Type("ottoman", 0.6f, 0.42f, 0.6f, P::kFreeStanding);
    t.parts = {
        Box(-0.5f, 0.5f, 0.12f, 0.85f, -0.5f, 0.5f),
        Box(-0.47f, 0.47f, 0.85f, 1.0f, -0.47f, 0.47f),
        Cyl(-0.4f, -0.4f, 0.1f, 0.1f, 0.0f, 0.12f, M::kWood),
        Cyl(0.4f, -0.4f, 0.1f, 0.1f, 0.0f, 0.12f, M::kWood),
        Cyl(-0.4f, 0.4f, 0.1f, 0.1f, 0.0f, 0.12f, M::kWood),
        Cyl(0.4f, 0.4f, 0.1f, 0.1f, 0.0f, 0.12f, M::kWood),
    };
    t.rooms = {{R::kLivingRoom, 0.4f, 1}, {R::kBedroom, 0.25f, 1}};
    t.colors = {kBlack, kBlue,   kBrown, kGreen, kGrey, kMaroon, kPeach,
                kPink,  kPurple, kRed,   kTan,   kTeal, kWhite};
    c.push_back(std::move(t));
  }
  {  // A lamp post: base, pole, lantern (floor, lit glass, corner posts,
     // roof, finial).
    ObjectTypeInfo t = Type("outdoor_lamp", 0.35f, 2.0f, 0.35f, P::kCorner);
    t.parts = {
        Cyl(0.0f, 0.0f, 0.7f, 0.7f, 0.0f, 0.05f),
        Cyl(0.0f, 0.0f, 0.2f, 0.2f, 0.05f, 0.8f),
        Box(-0.45f, 0.45f, 0.79f, 0.82f, -0.45f, 0.45f),
        Box(-0.38f, 0.38f, 0.82f, 0.93f, -0.38f, 0.38f, M::kLight),
        Box(-0.45f, -0.38f, 0.82f, 0.93f, -0.45f, -0.38f),
        Box(0.38f, 0.45f, 0.82f, 0.93f, -0.45f, -0.38f),
        Box(-0.45f, -0.38f, 0.82f, 0.93f, 0.38f, 0.45f),
        Box(0.38f, 0.45f, 0.82f, 0.93f, 0.38f, 0.45f),
        Box(-0.5f, 0.5f, 0.93f, 0.97f, -0.5f, 0.5f),
        Cyl(0.0f, 0.0f, 0.2f, 0.2f, 0.97f, 1.0f),
    };
    t.rooms = {
        {R::kPatio, 0.6f, 1}, {R::kBalcony, 0.45f, 1}, {R::kGarage, 0.1f, 1}};
    t.colors = {kBlack, kGrey, kWhite, kGreen, kBrown, kTeal};
    c.push_back(std::move(t));
  }
  {  // A frying pan: body, dark handle at +x and its rivet plate.
    ObjectTypeInfo t = Type("pan", 0.42f, 0.06f, 0.26f, P::kOnSupport);
    t.tiny = true;
    t.parts = {
        Cyl(-0.19f, 0.0f, 0.62f, 1.0f, 0.0f, 0.8f),
        Box(0.12f, 0.5f, 0.55f, 0.75f, -0.05f, 0.05f, M::kDark),
        Box(0.1f, 0.14f, 0.5f, 0.8f, -0.04f, 0.04f, M::kMetal),
    };
    t.rooms = {{R::kKitchen, 0.45f, 1}};
    t.colors = {kBlack, kRed, kGrey, kBlue, kOrange, kTeal};
    c.push_back(std::move(t));
  }
  {  // Base, pole, motor housing, blade guard (front) and hub.
    ObjectTypeInfo t = Type("pedestal_fan", 0.45f, 1.3f, 0.35f, P::kCorner);
    t.parts = {
        Cyl(0.0f, 0.0f, 0.8f, 1.0f, 0.0f, 0.03f),
        Cyl(0.0f, 0.0f, 0.08f, 0.1f, 0.03f, 0.66f),
        Ell(0.0f, 0.8f, -0.22f, 0.36f, 0.14f, 0.46f),
        Ell(0.0f, 0.8f, 0.12f, 1.0f, 0.34f, 0.24f),
        Ell(0.0f, 0.8f, 0.24f, 0.2f, 0.07f, 0.1f, M::kDark),
    };
    t.rooms = {{R::kBedroom, 0.3f, 1},
               {R::kGym, 0.35f, 1},
               {R::kLivingRoom, 0.25f, 1},
               {R::kOffice, 0.25f, 1}};
    t.colors = {kWhite, kBlack, kGrey, kBlue, kPink};
    c.push_back(std::move(t));
  }
  {  // An upright piano: case, keybed with white and black keys, cheeks,
     // legs and toe plinth.
    ObjectTypeInfo t = Type("piano", 1.5f, 1.25f, 0.6f, P::kAgainstWall);
    t.size_jitter = 0.05f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.04f, 1.0f, -0.5f, 0.0f),
        Box(-0.47f, 0.47f, 0.55f, 0.6f, 0.0f, 0.42f),
        Box(-0.46f, 0.46f, 0.6f, 0.62f, 0.05f, 0.4f, M::kLight),
        Box(-0.46f, 0.46f, 0.62f, 0.63f, 0.0f, 0.2f, M::kDark),
        Box(-0.5f, -0.47f, 0.04f, 0.68f, 0.0f, 0.45f),
        Box(0.47f, 0.5f, 0.04f, 0.68f, 0.0f, 0.45f),
        Box(-0.47f, -0.42f, 0.0f, 0.55f, 0.34f, 0.42f),
        Box(0.42f, 0.47f, 0.0f, 0.55f, 0.34f, 0.42f),
        Box(-0.5f, 0.5f, 0.0f, 0.04f, -0.5f, 0.05f, M::kDark),
    };
    t.rooms = {{R::kLivingRoom, 0.3f, 1}};
    t.colors = {kBlack, kWhite, kBrown, kMaroon, kTan, kGrey};
    c.push_back(std::move(t));
  }
  {  // Four frame bars, a backing board and a recessed landscape (sky,
     // ground, sun).
    ObjectTypeInfo t =
        Type("picture_frame", 0.7f, 0.5f, 0.04f, P::kWallMounted);
    t.size_jitter = 0.15f;
    t.mount_height_m = 1.3f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.78f, 1.0f, -0.5f, 0.5f),
        Box(-0.5f, 0.5f, 0.0f, 0.22f, -0.5f, 0.5f),
        Box(-0.5f, -0.32f, 0.22f, 0.78f, -0.5f, 0.5f),
        Box(0.32f, 0.5f, 0.22f, 0.78f, -0.5f, 0.5f),
        Box(-0.32f, 0.32f, 0.22f, 0.78f, -0.5f, -0.2f),
        Box(-0.32f, 0.32f, 0.45f, 0.78f, -0.2f, 0.3f, M::kGlass),
        Box(-0.32f, 0.32f, 0.22f, 0.45f, -0.2f, 0.3f, M::kLeaf),
        Ell(0.15f, 0.65f, 0.33f, 0.12f, 0.16f, 0.06f, M::kLight),
    };
    t.rooms = {{R::kLivingRoom, 0.75f, 1},
               {R::kBedroom, 0.5f, 1},
               {R::kHallway, 0.45f, 1},
               {R::kDiningRoom, 0.4f, 1},
               {R::kOffice, 0.35f, 1}};
    t.colors = {kBlack, kBrown, kWhite, kYellow, kGrey, kMaroon, kTan, kRed};
    c.push_back(std::move(t));
  }
  {  // A tall planter (the instance colour) with a rim, soil, a stem and
     // foliage.
    ObjectTypeInfo t = Type("plant", 0.45f, 1.1f, 0.45f, P::kCorner);
    t.size_jitter = 0.15f;
    t.parts = {
        Cyl(0.0f, 0.0f, 0.85f, 0.85f, 0.0f, 0.5f),
        Cyl(0.0f, 0.0f, 0.95f, 0.95f, 0.48f, 0.54f),
        Cyl(0.0f, 0.0f, 0.86f, 0.86f, 0.54f, 0.55f, M::kSoil),
        Cyl(0.0f, 0.0f, 0.06f, 0.06f, 0.54f, 0.62f, M::kWood),
        Ell(0.0f, 0.78f, 0.0f, 0.85f, 0.42f, 0.85f, M::kLeaf),
    };
    t.rooms = {{R::kLivingRoom, 0.7f, 1},  {R::kBalcony, 0.65f, 1},
               {R::kPatio, 0.65f, 1},      {R::kOffice, 0.5f, 1},
               {R::kDiningRoom, 0.35f, 1}, {R::kHallway, 0.35f, 1},
               {R::kBedroom, 0.3f, 1},     {R::kKitchen, 0.3f, 1},
               {R::kBathroom, 0.25f, 1},   {R::kGym, 0.2f, 1}};
    t.colors = {kWhite,  kBrown, kBlack, kGrey, kTan,
                kOrange, kTeal,  kBlue,  kRed};
    c.push_back(std::move(t));
  }
  {  // A short stack of plates on a foot ring.
    ObjectTypeInfo t = Type("plates", 0.24f, 0.05f, 0.24f, P::kOnSupport);
    t.size_jitter = 0.05f;
    t.tiny = true;
    t.parts = {
        Cyl(0.0f, 0.0f, 0.6f, 0.6f, 0.0f, 0.2f),
        Cyl(0.0f, 0.0f, 1.0f, 1.0f, 0.2f, 0.6f),
        Cyl(0.0f, 0.0f, 0.98f, 0.98f, 0.6f, 1.0f),
    };
    t.rooms = {{R::kKitchen, 0.4f, 1}, {R::kDiningRoom, 0.5f, 1}};
    t.colors = {kWhite, kBlue, kRed, kGreen, kTan, kBlack, kYellow, kTeal};
    c.push_back(std::move(t));
  }
  {  // Body, dark cooktop with four burners, backguard, oven window and
     // handle.
    ObjectTypeInfo t = Type("range_oven", 0.76f, 0.92f, 0.65f, P::kAgainstWall);
    t.size_jitter = 0.03f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.92f, -0.5f, 0.47f),
        Box(-0.5f, 0.5f, 0.92f, 0.95f, -0.4f, 0.5f, M::kDark),
        Box(-0.5f, 0.5f, 0.92f, 1.0f, -0.5f, -0.4f),
        Cyl(-0.24f, -0.15f, 0.3f, 0.35f, 0.95f, 0.97f, M::kMetal),
        Cyl(0.24f, -0.15f, 0.3f, 0.35f, 0.95f, 0.97f, M::kMetal),
        Cyl(-0.24f, 0.25f, 0.3f, 0.35f, 0.95f, 0.97f, M::kMetal),
        Cyl(0.24f, 0.25f, 0.3f, 0.35f, 0.95f, 0.97f, M::kMetal),
        Box(-0.4f, 0.4f, 0.25f, 0.6f, 0.47f, 0.49f, M::kDark),
        Box(-0.4f, 0.4f, 0.7f, 0.73f, 0.47f, 0.5f, M::kMetal),
    };
    t.rooms = {{R::kKitchen, 0.85f, 1}};
    t.colors = {kWhite, kBlack, kGrey, kRed, kTan};
    c.push_back(std::move(t));
  }
  {  // Body, freezer and fridge doors with the gap between them, handles
     // and kick plate.
    ObjectTypeInfo t = Type("refrigerator", 0.8f, 1.8f, 0.7f, P::kAgainstWall);
    t.size_jitter = 0.08f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.02f, 1.0f, -0.5f, 0.47f),
        Box(-0.5f, 0.5f, 0.02f, 0.64f, 0.47f, 0.49f),
        Box(-0.5f, 0.5f, 0.65f, 1.0f, 0.47f, 0.49f),
        Box(-0.5f, 0.5f, 0.64f, 0.65f, 0.47f, 0.485f, M::kDark),
        Box(0.36f, 0.41f, 0.35f, 0.6f, 0.49f, 0.5f, M::kMetal),
        Box(0.36f, 0.41f, 0.68f, 0.85f, 0.49f, 0.5f, M::kMetal),
        Box(-0.5f, 0.5f, 0.0f, 0.02f, -0.5f, 0.45f, M::kDark),
    };
    t.rooms = {{R::kKitchen, 0.9f, 1}, {R::kGarage, 0.15f, 1}};
    t.colors = {kWhite, kGrey, kBlack, kRed, kBlue};
    c.push_back(std::move(t));
  }
  {  // The rug and its two fringes.
    ObjectTypeInfo t = Type("rug", 2.0f, 0.01f, 1.4f, P::kFreeStanding);
    t.size_jitter = 0.15f;
    t.parts = {
        Box(-0.48f, 0.48f, 0.0f, 1.0f, -0.5f, 0.5f),
        Box(-0.5f, -0.48f, 0.0f, 0.6f, -0.48f, 0.48f, M::kLight),
        Box(0.48f, 0.5f, 0.0f, 0.6f, -0.48f, 0.48f, M::kLight),
    };
    t.rooms = {{R::kLivingRoom, 0.65f, 1}, {R::kBedroom, 0.45f, 1},
               {R::kDiningRoom, 0.35f, 1}, {R::kHallway, 0.3f, 1},
               {R::kBathroom, 0.25f, 1},   {R::kOffice, 0.2f, 1}};
    t.colors = {kBlack, kBlue, kBrown,  kGreen, kGrey, kMaroon, kOrange,
                kPeach, kPink, kPurple, kRed,   kTan,  kTeal,   kWhite};
    c.push_back(std::move(t));
  }
  {  // Carcass, two doors with handles, dark plinth.
    ObjectTypeInfo t =
        Type("shoes_cabinet", 0.9f, 0.95f, 0.38f, P::kAgainstWall);
    t.is_support = true;
    t.parts = {
        Box(-0.5f, 0.5f, 0.05f, 1.0f, -0.5f, 0.46f),
        Box(-0.48f, -0.01f, 0.08f, 0.97f, 0.46f, 0.49f),
        Box(0.01f, 0.48f, 0.08f, 0.97f, 0.46f, 0.49f),
        Box(-0.08f, -0.05f, 0.75f, 0.9f, 0.49f, 0.5f, M::kMetal),
        Box(0.05f, 0.08f, 0.75f, 0.9f, 0.49f, 0.5f, M::kMetal),
        Box(-0.48f, 0.48f, 0.0f, 0.05f, -0.48f, 0.44f, M::kDark),
    };
    t.rooms = {{R::kHallway, 0.65f, 1},
               {R::kGarage, 0.15f, 1},
               {R::kBedroom, 0.1f, 1}};
    t.colors = {kWhite, kBrown, kBlack, kGrey, kTan, kMaroon};
    c.push_back(std::move(t));
  }
  {  // A tiled alcove: tray, three walls, a half-width glass screen, pipe,
     // shower head and drain.
    ObjectTypeInfo t = Type("shower", 0.9f, 2.1f, 0.9f, P::kAgainstWall);
    t.size_jitter = 0.05f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.05f, -0.5f, 0.5f),
        Box(-0.5f, 0.5f, 0.05f, 1.0f, -0.5f, -0.46f),
        Box(-0.5f, -0.46f, 0.05f, 1.0f, -0.46f, 0.5f),
        Box(0.46f, 0.5f, 0.05f, 1.0f, -0.46f, 0.5f),
        Box(0.0f, 0.46f, 0.05f, 0.95f, 0.47f, 0.5f, M::kGlass),
        Cyl(0.0f, -0.44f, 0.04f, 0.04f, 0.05f, 0.9f, M::kMetal),
        Cyl(0.0f, -0.36f, 0.2f, 0.2f, 0.88f, 0.9f, M::kMetal),
        Cyl(0.0f, 0.0f, 0.08f, 0.08f, 0.05f, 0.055f, M::kDark),
    };
    t.rooms = {{R::kBathroom, 0.55f, 1}};
    t.colors = {kWhite, kGrey, kBlue, kTeal, kTan, kBlack, kPeach};
    c.push_back(std::move(t));
  }
  {  // A vanity unit: cabinet, counter, metal basin, faucet and spout, two
     // doors with handles.
    ObjectTypeInfo t = Type("sink", 0.6f, 1.0f, 0.5f, P::kAgainstWall);
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.88f, -0.5f, 0.46f),
        Box(-0.5f, 0.5f, 0.88f, 0.93f, -0.5f, 0.5f),
        Cyl(0.0f, 0.05f, 0.7f, 0.6f, 0.885f, 0.935f, M::kMetal),
        Cyl(0.0f, -0.38f, 0.05f, 0.06f, 0.93f, 1.0f, M::kMetal),
        Box(-0.02f, 0.02f, 0.97f, 0.99f, -0.38f, -0.2f, M::kMetal),
        Box(-0.47f, -0.01f, 0.04f, 0.85f, 0.46f, 0.49f),
        Box(0.01f, 0.47f, 0.04f, 0.85f, 0.46f, 0.49f),
        Box(-0.08f, -0.05f, 0.65f, 0.8f, 0.49f, 0.5f, M::kMetal),
        Box(0.05f, 0.08f, 0.65f, 0.8f, 0.49f, 0.5f, M::kMetal),
    };
    t.rooms = {{R::kKitchen, 0.85f, 1},
               {R::kBathroom, 0.85f, 1},
               {R::kLaundryRoom, 0.45f, 1},
               {R::kGarage, 0.1f, 1}};
    t.colors = {kWhite, kGrey, kBlack, kBrown, kTan, kBlue};
    c.push_back(std::move(t));
  }
  {  // Base, two seat cushions, backrest, two arms and four dark feet.
    ObjectTypeInfo t = Type("sofa", 2.0f, 0.85f, 0.9f, P::kAgainstWall);
    t.parts = {
        Box(-0.4f, 0.4f, 0.08f, 0.45f, -0.25f, 0.5f),
        Box(-0.4f, 0.0f, 0.45f, 0.57f, -0.25f, 0.48f),
        Box(0.0f, 0.4f, 0.45f, 0.57f, -0.25f, 0.48f),
        Box(-0.5f, 0.5f, 0.08f, 1.0f, -0.5f, -0.25f),
        Box(-0.5f, -0.4f, 0.08f, 0.72f, -0.5f, 0.5f),
        Box(0.4f, 0.5f, 0.08f, 0.72f, -0.5f, 0.5f),
        Box(-0.48f, -0.44f, 0.0f, 0.08f, 0.42f, 0.48f, M::kDark),
        Box(0.44f, 0.48f, 0.0f, 0.08f, 0.42f, 0.48f, M::kDark),
        Box(-0.48f, -0.44f, 0.0f, 0.08f, -0.48f, -0.42f, M::kDark),
        Box(0.44f, 0.48f, 0.0f, 0.08f, -0.48f, -0.42f, M::kDark),
    };
    t.rooms = {{R::kLivingRoom, 0.92f, 1},
               {R::kOffice, 0.15f, 1},
               {R::kBedroom, 0.1f, 1}};
    t.colors = {kBlack,  kBlue,   kBrown, kGreen, kGrey,
                kMaroon, kOrange, kPeach, kPink,  kPurple,
                kRed,    kTan,    kTeal,  kWhite, kYellow};
    c.push_back(std::move(t));
  }
  {  // A compact hi-fi: two stacked units, display, knob and disc slot.
    ObjectTypeInfo t = Type("stereo_set", 0.45f, 0.3f, 0.35f, P::kOnSupport);
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 0.46f, -0.5f, 0.47f),
        Box(-0.5f, 0.5f, 0.5f, 0.96f, -0.5f, 0.47f),
        Box(-0.46f, 0.46f, 0.46f, 0.5f, -0.46f, 0.43f, M::kDark),
        Box(-0.3f, 0.1f, 0.65f, 0.82f, 0.47f, 0.5f, M::kDark),
        Box(0.2f, 0.4f, 0.62f, 0.86f, 0.47f, 0.49f, M::kMetal),
        Box(-0.4f, 0.4f, 0.2f, 0.26f, 0.47f, 0.49f, M::kDark),
    };
    t.rooms = {{R::kLivingRoom, 0.45f, 1}, {R::kBedroom, 0.15f, 1}};
    t.colors = {kBlack, kGrey, kWhite, kBrown, kRed};
    c.push_back(std::move(t));
  }
  {  // Top, four legs and two aprons.
    ObjectTypeInfo t = Type("table", 1.6f, 0.75f, 0.9f, P::kFreeStanding);
    t.is_support = true;
    t.parts = {
        Box(-0.5f, 0.5f, 0.94f, 1.0f, -0.5f, 0.5f),
        Box(-0.47f, -0.43f, 0.0f, 0.94f, -0.46f, -0.4f),
        Box(0.43f, 0.47f, 0.0f, 0.94f, -0.46f, -0.4f),
        Box(-0.47f, -0.43f, 0.0f, 0.94f, 0.4f, 0.46f),
        Box(0.43f, 0.47f, 0.0f, 0.94f, 0.4f, 0.46f),
        Box(-0.43f, 0.43f, 0.86f, 0.94f, -0.45f, -0.42f),
        Box(-0.43f, 0.43f, 0.86f, 0.94f, 0.42f, 0.45f),
    };
    t.rooms = {{R::kDiningRoom, 0.92f, 1},
               {R::kKitchen, 0.7f, 1},
               {R::kPatio, 0.45f, 1},
               {R::kLivingRoom, 0.35f, 1},
               {R::kBalcony, 0.25f, 1}};
    t.colors = {kBrown, kBlack, kWhite, kGrey, kTan, kMaroon, kTeal};
    c.push_back(std::move(t));
  }
  {  // Base, bulbous body, metal neck, shade and the bulb's glow.
    ObjectTypeInfo t = Type("table_lamp", 0.3f, 0.5f, 0.3f, P::kOnSupport);
    t.parts = {
        Cyl(0.0f, 0.0f, 0.6f, 0.6f, 0.0f, 0.06f),
        Ell(0.0f, 0.27f, 0.0f, 0.6f, 0.42f, 0.6f),
        Cyl(0.0f, 0.0f, 0.08f, 0.08f, 0.46f, 0.62f, M::kMetal),
        Cyl(0.0f, 0.0f, 1.0f, 1.0f, 0.58f, 1.0f),
        Ell(0.0f, 0.57f, 0.0f, 0.4f, 0.04f, 0.4f, M::kLight),
    };
    t.rooms = {{R::kBedroom, 0.5f, 1},
               {R::kOffice, 0.45f, 1},
               {R::kLivingRoom, 0.4f, 1}};
    t.colors = {kWhite, kBlack, kTan,    kPeach, kBlue,
                kGreen, kRed,   kYellow, kBrown};
    c.push_back(std::move(t));
  }
  {  // A teddy bear: body, arms, head, ears, snout and eyes.
    ObjectTypeInfo t = Type("toy", 0.25f, 0.3f, 0.2f, P::kFreeStanding);
    t.tiny = true;
    t.parts = {
        Ell(0.0f, 0.25f, 0.0f, 0.8f, 0.5f, 0.8f),
        Ell(-0.36f, 0.3f, 0.1f, 0.2f, 0.3f, 0.2f),
        Ell(0.36f, 0.3f, 0.1f, 0.2f, 0.3f, 0.2f),
        Ell(0.0f, 0.68f, 0.0f, 0.6f, 0.4f, 0.6f),
        Ell(-0.22f, 0.9f, 0.0f, 0.2f, 0.16f, 0.16f),
        Ell(0.22f, 0.9f, 0.0f, 0.2f, 0.16f, 0.16f),
        Ell(0.0f, 0.64f, 0.3f, 0.2f, 0.14f, 0.2f, M::kLight),
        Ell(-0.1f, 0.75f, 0.26f, 0.06f, 0.05f, 0.06f, M::kDark),
        Ell(0.1f, 0.75f, 0.26f, 0.06f, 0.05f, 0.06f, M::kDark),
    };
    t.rooms = {{R::kBedroom, 0.35f, 1}, {R::kLivingRoom, 0.25f, 1}};
    t.colors = {kBrown,  kTan,   kPink,   kBlue,  kRed,
                kYellow, kWhite, kPurple, kGreen, kOrange};
    c.push_back(std::move(t));
  }
  {  // A pedal bin: body, lid with a handle, pedal.
    ObjectTypeInfo t = Type("trash_can", 0.3f, 0.5f, 0.3f, P::kCorner);
    t.parts = {
        Cyl(0.0f, 0.0f, 0.92f, 0.92f, 0.0f, 0.9f),
        Cyl(0.0f, 0.0f, 1.0f, 1.0f, 0.9f, 0.97f),
        Box(-0.08f, 0.08f, 0.97f, 1.0f, -0.2f, 0.2f, M::kDark),
        Box(-0.15f, 0.15f, 0.0f, 0.05f, 0.4f, 0.5f, M::kMetal),
    };
    t.rooms = {{R::kKitchen, 0.7f, 1},      {R::kOffice, 0.5f, 1},
               {R::kBathroom, 0.45f, 1},    {R::kGarage, 0.35f, 1},
               {R::kLaundryRoom, 0.25f, 1}, {R::kBedroom, 0.15f, 1}};
    t.colors = {kBlack, kGrey, kWhite, kBlue, kGreen, kRed, kTeal};
    c.push_back(std::move(t));
  }
  {  // A low media cabinet: carcass, two doors with handles, a smoked glass
     // centre door and metal legs.
    ObjectTypeInfo t = Type("tv_stand", 1.4f, 0.55f, 0.45f, P::kAgainstWall);
    t.is_support = true;
    t.parts = {
        Box(-0.5f, 0.5f, 0.08f, 1.0f, -0.5f, 0.46f),
        Box(-0.46f, -0.16f, 0.14f, 0.94f, 0.46f, 0.49f),
        Box(0.16f, 0.46f, 0.14f, 0.94f, 0.46f, 0.49f),
        Box(-0.14f, 0.14f, 0.14f, 0.94f, 0.46f, 0.48f, M::kDark),
        Box(-0.2f, -0.18f, 0.45f, 0.65f, 0.49f, 0.5f, M::kMetal),
        Box(0.18f, 0.2f, 0.45f, 0.65f, 0.49f, 0.5f, M::kMetal),
        Box(-0.48f, -0.44f, 0.0f, 0.08f, -0.46f, -0.4f, M::kMetal),
        Box(0.44f, 0.48f, 0.0f, 0.08f, -0.46f, -0.4f, M::kMetal),
        Box(-0.48f, -0.44f, 0.0f, 0.08f, 0.4f, 0.46f, M::kMetal),
        Box(0.44f, 0.48f, 0.0f, 0.08f, 0.4f, 0.46f, M::kMetal),
    };
    t.rooms = {{R::kLivingRoom, 0.8f, 1}, {R::kBedroom, 0.25f, 1}};
    t.colors = {kBlack, kBrown, kWhite, kGrey, kTan, kMaroon};
    c.push_back(std::move(t));
  }
  {  // An upright vacuum: floor head on wheels, body, clear dust bin, handle
     // pole and grip.
    ObjectTypeInfo t = Type("vacuum_cleaner", 0.3f, 1.1f, 0.3f, P::kCorner);
    t.parts = {
        Box(-0.5f, 0.5f, 0.02f, 0.1f, -0.2f, 0.5f),
        Cyl(-0.4f, -0.35f, 0.2f, 0.25f, 0.0f, 0.08f, M::kDark),
        Cyl(0.4f, -0.35f, 0.2f, 0.25f, 0.0f, 0.08f, M::kDark),
        Box(-0.3f, 0.3f, 0.1f, 0.6f, -0.45f, 0.05f),
        Cyl(0.0f, 0.2f, 0.45f, 0.45f, 0.3f, 0.56f, M::kGlass),
        Cyl(0.0f, -0.2f, 0.1f, 0.1f, 0.6f, 0.94f, M::kMetal),
        Box(-0.15f, 0.15f, 0.94f, 1.0f, -0.28f, -0.12f, M::kDark),
    };
    t.rooms = {{R::kHallway, 0.3f, 1},
               {R::kLaundryRoom, 0.3f, 1},
               {R::kGarage, 0.2f, 1},
               {R::kLivingRoom, 0.15f, 1},
               {R::kBedroom, 0.1f, 1}};
    t.colors = {kBlue,  kRed,    kGreen, kPurple, kGrey,
                kBlack, kYellow, kTeal,  kOrange};
    c.push_back(std::move(t));
  }
  {  // Foot, round body, neck and lip.
    ObjectTypeInfo t = Type("vase", 0.2f, 0.35f, 0.2f, P::kOnSupport);
    t.parts = {
        Cyl(0.0f, 0.0f, 0.5f, 0.5f, 0.0f, 0.05f),
        Ell(0.0f, 0.38f, 0.0f, 1.0f, 0.66f, 1.0f),
        Cyl(0.0f, 0.0f, 0.4f, 0.4f, 0.65f, 0.94f),
        Cyl(0.0f, 0.0f, 0.56f, 0.56f, 0.92f, 1.0f),
    };
    t.rooms = {{R::kLivingRoom, 0.5f, 1},
               {R::kDiningRoom, 0.4f, 1},
               {R::kHallway, 0.3f, 1},
               {R::kBedroom, 0.15f, 1}};
    t.colors = {kWhite, kBlue,   kRed,    kGreen, kBlack,
                kTeal,  kYellow, kPurple, kTan,   kOrange};
    c.push_back(std::move(t));
  }
  {  // A sconce: backplate, arm, shade and the bulb below it.
    ObjectTypeInfo t = Type("wall_lamp", 0.2f, 0.3f, 0.18f, P::kWallMounted);
    t.mount_height_m = 1.7f;
    t.parts = {
        Box(-0.25f, 0.25f, 0.2f, 0.8f, -0.5f, -0.42f),
        Box(-0.05f, 0.05f, 0.3f, 0.38f, -0.42f, -0.1f, M::kMetal),
        Cyl(0.0f, 0.15f, 1.0f, 0.7f, 0.35f, 1.0f),
        Ell(0.0f, 0.32f, 0.15f, 0.36f, 0.14f, 0.3f, M::kLight),
    };
    t.rooms = {{R::kHallway, 0.4f, 1},  {R::kLivingRoom, 0.35f, 1},
               {R::kBedroom, 0.35f, 1}, {R::kBathroom, 0.3f, 1},
               {R::kBalcony, 0.3f, 1},  {R::kPatio, 0.3f, 1}};
    t.colors = {kWhite, kBlack, kYellow, kBrown, kGrey, kTan, kGreen};
    c.push_back(std::move(t));
  }
  {  // Carcass, two doors with handles, cornice and plinth.
    ObjectTypeInfo t =
        Type("wardrobe_cabinet", 1.2f, 2.0f, 0.6f, P::kAgainstWall);
    t.size_jitter = 0.08f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.04f, 0.96f, -0.5f, 0.46f),
        Box(-0.48f, -0.005f, 0.06f, 0.94f, 0.46f, 0.49f),
        Box(0.005f, 0.48f, 0.06f, 0.94f, 0.46f, 0.49f),
        Box(-0.06f, -0.03f, 0.45f, 0.6f, 0.49f, 0.5f, M::kMetal),
        Box(0.03f, 0.06f, 0.45f, 0.6f, 0.49f, 0.5f, M::kMetal),
        Box(-0.5f, 0.5f, 0.96f, 1.0f, -0.5f, 0.5f),
        Box(-0.48f, 0.48f, 0.0f, 0.04f, -0.48f, 0.44f, M::kDark),
    };
    t.rooms = {{R::kBedroom, 0.8f, 1}, {R::kHallway, 0.2f, 1}};
    t.colors = {kBrown, kWhite, kBlack, kGrey, kTan, kMaroon, kPeach};
    c.push_back(std::move(t));
  }
  {  // Body, detergent drawer, display and knob, round door (metal ring,
     // glass window).
    ObjectTypeInfo t = Type("washer", 0.6f, 0.85f, 0.6f, P::kAgainstWall);
    t.size_jitter = 0.03f;
    t.parts = {
        Box(-0.5f, 0.5f, 0.0f, 1.0f, -0.5f, 0.47f),
        Box(-0.45f, -0.1f, 0.86f, 0.96f, 0.47f, 0.49f, M::kMetal),
        Box(0.1f, 0.3f, 0.87f, 0.95f, 0.47f, 0.49f, M::kDark),
        Box(0.35f, 0.45f, 0.87f, 0.95f, 0.47f, 0.5f, M::kMetal),
        Ell(0.0f, 0.45f, 0.48f, 0.72f, 0.5f, 0.03f, M::kMetal),
        Ell(0.0f, 0.45f, 0.49f, 0.56f, 0.39f, 0.02f, M::kGlass),
    };
    t.rooms = {{R::kLaundryRoom, 0.85f, 1},
               {R::kGarage, 0.3f, 1},
               {R::kBathroom, 0.25f, 1},
               {R::kKitchen, 0.15f, 1}};
    t.colors = {kWhite, kGrey, kBlack, kBlue, kRed};
    c.push_back(std::move(t));
  }

  NMC_CHECK_MSG(static_cast<int>(c.size()) == kNumObjectTypes,
                "the catalogue has " << c.size() << " types");
  for (const ObjectTypeInfo& t : c) CheckType(t);
  return c;
}

}  // namespace

Rgb MaterialRgb(PartMaterial m) {
  switch (m) {
    case PartMaterial::kMain:
      break;
    case PartMaterial::kDark:
      return {30, 30, 32};
    case PartMaterial::kMetal:
      return {170, 172, 178};
    case PartMaterial::kWood:
      return {130, 90, 55};
    case PartMaterial::kGlass:
      return {170, 200, 215};
    case PartMaterial::kLight:
      return {250, 240, 210};
    case PartMaterial::kSoil:
      return {70, 50, 35};
    case PartMaterial::kLeaf:
      return {60, 130, 50};
  }
  NMC_CHECK_MSG(false, "material " << static_cast<int>(m)
                                   << " has no fixed colour (kMain takes the "
                                      "instance's colour)");
  return {};
}

const std::vector<ObjectTypeInfo>& ObjectCatalog() {
  static const std::vector<ObjectTypeInfo> catalog = BuildCatalog();
  return catalog;
}

int ObjectTypeId(const std::string& name) {
  static const std::unordered_map<std::string, int> ids = [] {
    std::unordered_map<std::string, int> m;
    const std::vector<ObjectTypeInfo>& catalog = ObjectCatalog();
    for (int i = 0; i < static_cast<int>(catalog.size()); ++i)
      m.emplace(catalog[i].name, i);
    return m;
  }();
  const auto it = ids.find(name);
  return it == ids.end() ? -1 : it->second;
}

}  // namespace nmc::sim
