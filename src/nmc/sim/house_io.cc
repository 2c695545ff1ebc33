#include "nmc/sim/house_io.h"

#include "nmc/sim/catalog.h"

namespace nmc::sim {

namespace {

Json Quad(double a, double b, double c, double d) { return Json{a, b, c, d}; }

// Reads a fixed-length array of numbers.
std::vector<double> Numbers(const JsonReader& r, size_t n) {
  if (r.ArraySize() != n)
    r.Fail("expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = r.At(i).GetDouble();
  return v;
}

}  // namespace

Json HouseToJson(const House& h) {
  Json j;
  j["format"] = "nmc-house";
  j["version"] = kHouseFormatVersion;
  j["name"] = h.name;
  j["seed"] = h.seed;
  j["wall_height_m"] = h.wall_height_m;
  j["wall_thickness_m"] = h.wall_thickness_m;
  j["door_height_m"] = h.door_height_m;
  j["railing_height_m"] = h.railing_height_m;
  Json rooms = Json::array();
  for (const Room& r : h.rooms)
    rooms.push_back({{"type", RoomTypeName(r.type)},
                     {"cell", Quad(r.cell.x0, r.cell.z0, r.cell.x1, r.cell.z1)}});
  j["rooms"] = rooms;
  Json doors = Json::array();
  for (const Door& d : h.doors)
    doors.push_back({{"rooms", {d.room_a, d.room_b}},
                     {"segment", Quad(d.x0, d.z0, d.x1, d.z1)}});
  j["doors"] = doors;
  Json objects = Json::array();
  const auto& catalog = ObjectCatalog();
  for (const Object& o : h.objects)
    objects.push_back({{"type", catalog.at(o.type).name},
                       {"room", o.room},
                       {"position", {o.x, o.base_y, o.z}},
                       {"quarter_turns", o.quarter_turns},
                       {"size", {o.width_m, o.height_m, o.depth_m}},
                       {"color", ColorName(o.color)},
                       {"support", o.support}});
  j["objects"] = objects;
  return j;
}

House HouseFromJson(const Json& j, const std::string& source) {
  const JsonReader r(j, source);
  if (!j.is_object()) r.Fail("expected a JSON object");
  if (r.String("format") != "nmc-house")
    r.Field("format").Fail("expected \"nmc-house\"");
  const int64_t version = r.Int("version");
  if (version != kHouseFormatVersion)
    r.Field("version").Fail("unsupported version " + std::to_string(version) +
                            " (this build reads version " +
                            std::to_string(kHouseFormatVersion) + ")");
  House h;
  h.name = r.String("name");
  const JsonReader seed = r.Field("seed");
  if (!seed.json().is_number_unsigned() && !seed.json().is_number_integer())
    seed.Fail("expected a non-negative integer");
  if (seed.json().is_number_integer() && seed.json().get<int64_t>() < 0)
    seed.Fail("expected a non-negative integer");
  h.seed = seed.json().get<uint64_t>();
  h.wall_height_m = r.Double("wall_height_m");
  h.wall_thickness_m = r.Double("wall_thickness_m");
  h.door_height_m = r.Double("door_height_m");
  h.railing_height_m = r.Double("railing_height_m");

  const JsonReader rooms = r.Field("rooms");
  for (size_t i = 0; i < rooms.ArraySize(); ++i) {
    const JsonReader jr = rooms.At(i);
    Room room;
    if (!ParseRoomType(jr.String("type"), &room.type))
      jr.Field("type").Fail("unknown room type '" + jr.String("type") + "'");
    const auto c = Numbers(jr.Field("cell"), 4);
    room.cell = {c[0], c[1], c[2], c[3]};
    if (!(room.cell.x0 < room.cell.x1 && room.cell.z0 < room.cell.z1))
      jr.Field("cell").Fail("expected [x0, z0, x1, z1] with x0 < x1, z0 < z1");
    h.rooms.push_back(room);
  }
  const JsonReader doors = r.Field("doors");
  for (size_t i = 0; i < doors.ArraySize(); ++i) {
    const JsonReader jd = doors.At(i);
    Door d;
    const JsonReader pair = jd.Field("rooms");
    if (pair.ArraySize() != 2) pair.Fail("expected [room_a, room_b]");
    d.room_a = pair.At(0).GetInt32();
    d.room_b = pair.At(1).GetInt32();
    const auto s = Numbers(jd.Field("segment"), 4);
    d.x0 = s[0];
    d.z0 = s[1];
    d.x1 = s[2];
    d.z1 = s[3];
    h.doors.push_back(d);
  }
  const JsonReader objects = r.Field("objects");
  for (size_t i = 0; i < objects.ArraySize(); ++i) {
    const JsonReader jo = objects.At(i);
    Object o;
    o.type = ObjectTypeId(jo.String("type"));
    if (o.type < 0)
      jo.Field("type").Fail("unknown object type '" + jo.String("type") + "'");
    o.room = jo.Int32("room");
    const auto p = Numbers(jo.Field("position"), 3);
    o.x = p[0];
    o.base_y = p[1];
    o.z = p[2];
    o.quarter_turns = jo.Int32("quarter_turns");
    const auto s = Numbers(jo.Field("size"), 3);
    o.width_m = s[0];
    o.height_m = s[1];
    o.depth_m = s[2];
    o.color = ParseColor(jo.String("color"));
    if (o.color < 0)
      jo.Field("color").Fail("unknown colour '" + jo.String("color") + "'");
    o.support = jo.Int32("support");
    h.objects.push_back(o);
  }
  ValidateHouse(h, source);
  return h;
}

void SaveHouse(const std::string& path, const House& house) {
  SaveJsonFile(path, HouseToJson(house));
}

House LoadHouse(const std::string& path) {
  return HouseFromJson(LoadJsonFile(path), path);
}

}  // namespace nmc::sim
