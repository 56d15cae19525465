#include "common/scene/example_scenes.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/base/error.h"

namespace ca {
namespace {

using Json = nlohmann::ordered_json;

// Geometry is laid out in integer millimetres, so that every coordinate written is the
// double nearest its decimal value and prints as that decimal (1.5, not 1.4999999999999998).
using Mm = std::int64_t;
double metres(Mm v) { return static_cast<double>(v) / 1000.0; }

// Shortest text that reads back as the same double.
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  CA_CHECK(r.ec == std::errc());
  std::string s(buf, r.ptr);
  return s == "-0" ? "0" : s;
}

// An axis-aligned rectangle of a plane, in that plane's (u, v) coordinates.
struct Hole {
  Mm u0, u1, v0, v1;
};

// Lines of `all` within [lo, hi], with lo and hi themselves.
std::vector<Mm> lines_in(const std::vector<Mm>& all, Mm lo, Mm hi) {
  std::vector<Mm> out{lo, hi};
  for (Mm v : all)
    if (v > lo && v < hi) out.push_back(v);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<Mm> sorted_unique(std::vector<Mm> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

class ModelBuilder {
 public:
  std::uint32_t material(const std::string& name, Rgb kd, Rgb ke = {}) {
    model_.materials.push_back({name, kd, ke});
    return static_cast<std::uint32_t>(model_.materials.size() - 1);
  }
  std::uint32_t group(const std::string& name) {
    model_.groups.push_back(name);
    return static_cast<std::uint32_t>(model_.groups.size() - 1);
  }

  // Cells of the grid us x vs in the plane where coordinate `axis` is `at`, facing +axis
  // (facing > 0) or -axis, except the cells inside a hole. The plane's (u, v) are the next two
  // axes in cyclic order (x: y, z; y: z, x; z: x, y), so (u, v) turning counter-clockwise is
  // seen from +axis. Splitting every face along every line of its shell keeps all edges
  // shared whole between neighbours.
  void grid(int axis, Mm at, int facing, const std::vector<Mm>& us, const std::vector<Mm>& vs,
            std::uint32_t mat, std::uint32_t grp, const std::vector<Hole>& holes = {}) {
    for (std::size_t i = 0; i + 1 < us.size(); ++i) {
      for (std::size_t j = 0; j + 1 < vs.size(); ++j) {
        const Mm u0 = us[i], u1 = us[i + 1], v0 = vs[j], v1 = vs[j + 1];
        const bool in_hole = std::any_of(holes.begin(), holes.end(), [&](const Hole& h) {
          return u0 >= h.u0 && u1 <= h.u1 && v0 >= h.v0 && v1 <= h.v1;
        });
        if (in_hole) continue;
        ExampleModel::Face f;
        f.corners = {vertex(axis, at, u0, v0), vertex(axis, at, u1, v0), vertex(axis, at, u1, v1),
                     vertex(axis, at, u0, v1)};
        if (facing < 0) std::reverse(f.corners.begin(), f.corners.end());
        f.material = mat;
        f.group = grp;
        model_.faces.push_back(std::move(f));
      }
    }
  }

  ExampleModel take() { return std::move(model_); }

 private:
  std::uint32_t vertex(int axis, Mm at, Mm u, Mm v) {
    std::array<Mm, 3> p{};
    p[axis] = at;
    p[(axis + 1) % 3] = u;
    p[(axis + 2) % 3] = v;
    const auto [it, inserted] =
        index_.try_emplace(p, static_cast<std::uint32_t>(model_.positions.size()));
    if (inserted) model_.positions.push_back({metres(p[0]), metres(p[1]), metres(p[2])});
    return it->second;
  }

  ExampleModel model_;
  std::map<std::array<Mm, 3>, std::uint32_t> index_;
};

constexpr int kX = 0, kY = 1, kZ = 2;

Json triple(Json a, Json b, Json c) {
  return Json::array({std::move(a), std::move(b), std::move(c)});
}
Json rgb_json(const Rgb& c) { return triple(c.r, c.g, c.b); }

Json weimar_site() {
  Json site;
  site["latitude"] = 50.98;
  site["longitude"] = 11.33;
  site["timezone"] = 1.0;
  site["elevation"] = 200;
  return site;
}

// The scene.json of a daylit example in Weimar: y up, north −z, metres, ground 0.2, 0.25 m
// patches; the caller adds its materials, sizes and sensors.
Json daylit_scene(const std::string& geometry_file) {
  Json j;
  j["geometry"] = geometry_file;
  j["up"] = "y";
  j["scale"] = 1.0;
  j["north"] = triple(0, 0, -1);
  j["site"] = weimar_site();
  j["ground"]["reflectance"] = 0.2;
  j["patches"]["size"] = 0.25;
  return j;
}

Json sensor(const std::string& name, double x, double y, double z) {
  Json s;
  s["name"] = name;
  s["position"] = triple(x, y, z);
  s["normal"] = triple(0, 1, 0);
  return s;
}

// Like dump(2), but arrays of numbers on one line ("rgb": [0.6, 0.08, 0.05]), as people
// write scene files.
void pretty(const Json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      if (!first) out += ",\n";
      first = false;
      out += pad + Json(key).dump() + ": ";
      pretty(value, indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (j.is_array() &&
             std::all_of(j.begin(), j.end(), [](const Json& e) { return e.is_primitive(); })) {
    out += "[";
    for (std::size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + j[i].dump();
    out += "]";
  } else if (j.is_array()) {
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out += pad;
      pretty(j[i], indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else {
    out += j.dump();
  }
}

std::string dump(const Json& j) {
  std::string out;
  pretty(j, 0, out);
  return out + "\n";
}

// The window room's colours, linear reflectance; also the MTL's Kd.
const Rgb kWall{0.80, 0.80, 0.78};
const Rgb kFloor{0.32, 0.20, 0.11};
const Rgb kCeiling{0.78, 0.80, 0.84};
const Rgb kJamb{0.60, 0.08, 0.05};
const Rgb kFacade{0.45, 0.42, 0.38};
const Rgb kDoorFrame{0.30, 0.34, 0.40};
const Rgb kCorridorWall{0.70, 0.70, 0.66};
const Rgb kCorridorFloor{0.25, 0.25, 0.25};
constexpr double kGlassTransmittance = 0.8;

Json colour(const Rgb& c) {
  Json m;
  m["rgb"] = rgb_json(c);
  return m;
}
Json glass_material() {
  Json m;
  m["kind"] = "glazing";
  m["transmittance"] = kGlassTransmittance;
  return m;
}
Json fixed_colour(const Rgb& c) {
  Json m = colour(c);
  m["editable"] = false;
  return m;
}
Json facade_material() { return fixed_colour(kFacade); }

// A window through a wall whose inner face is at `inner` and outer face at `outer` along z:
// four reveals facing into the opening and the glazing at the outer face, facing out.
void add_window(ModelBuilder& b, Mm x0, Mm x1, Mm y0, Mm y1, Mm inner, Mm outer,
                const std::vector<Mm>& xs, const std::vector<Mm>& ys, std::uint32_t jamb,
                std::uint32_t glass, std::uint32_t group, std::uint32_t glass_group) {
  const std::vector<Mm> depth = lines_in({}, std::min(inner, outer), std::max(inner, outer));
  const std::vector<Mm> across = lines_in(xs, x0, x1), up = lines_in(ys, y0, y1);
  b.grid(kY, y0, +1, depth, across, jamb, group);  // sill
  b.grid(kY, y1, -1, depth, across, jamb, group);  // head
  b.grid(kX, x0, +1, up, depth, jamb, group);      // left jamb
  b.grid(kX, x1, -1, up, depth, jamb, group);      // right jamb
  b.grid(kZ, outer, outer > inner ? +1 : -1, across, up, glass, glass_group);
}

}  // namespace

// ---- the window room ----

ExampleScene window_room_example() {
  // Inside 5 x 4 x 3 m: x east 0..5, y up 0..3, z south 0..4; walls and roof 0.3 m thick.
  constexpr Mm kW = 5000, kH = 3000, kD = 4000, kT = 300;
  constexpr Mm kWin0 = 1500, kWin1 = 3500, kSill = 900, kHead = 2400;
  ModelBuilder b;
  const std::uint32_t wall = b.material("wall", kWall), floor = b.material("floor", kFloor);
  const std::uint32_t ceiling = b.material("ceiling", kCeiling), jamb = b.material("jamb", kJamb);
  const std::uint32_t glass = b.material("glass", Rgb{});
  const std::uint32_t facade = b.material("facade", kFacade);

  const std::vector<Mm> xs{0, kWin0, kWin1, kW}, ys{0, kSill, kHead, kH}, zs{0, kD};
  const Hole window_xy{kWin0, kWin1, kSill, kHead};
  // The room, every face towards its inside.
  b.grid(kY, 0, +1, zs, xs, floor, b.group("floor"));
  b.grid(kY, kH, -1, zs, xs, ceiling, b.group("ceiling"));
  b.grid(kZ, 0, +1, xs, ys, wall, b.group("north-wall"));
  b.grid(kZ, kD, -1, xs, ys, wall, b.group("south-wall"), {window_xy});
  b.grid(kX, 0, +1, ys, zs, wall, b.group("west-wall"));
  b.grid(kX, kW, -1, ys, zs, wall, b.group("east-wall"));
  add_window(b, kWin0, kWin1, kSill, kHead, kD, kD + kT, xs, ys, jamb, glass, b.group("jamb"),
             b.group("glass"));
  // The outside of the box, every face outwards; open at the ground.
  const std::vector<Mm> oxs{-kT, kWin0, kWin1, kW + kT}, oys{0, kSill, kHead, kH + kT};
  const std::vector<Mm> ozs{-kT, kD + kT};
  const std::uint32_t outside = b.group("facade");
  b.grid(kZ, kD + kT, +1, oxs, oys, facade, outside, {window_xy});
  b.grid(kZ, -kT, -1, oxs, oys, facade, outside);
  b.grid(kX, -kT, -1, oys, ozs, facade, outside);
  b.grid(kX, kW + kT, +1, oys, ozs, facade, outside);
  b.grid(kY, kH + kT, +1, ozs, oxs, facade, outside);

  ExampleScene s;
  s.name = "window-room";
  s.geometry_file = "window-room.obj";
  s.model = b.take();
  Json j = daylit_scene(s.geometry_file);
  j["patches"]["per_material"]["jamb"] = 0.1;
  j["patches"]["per_material"]["facade"] = 0.5;
  j["materials"]["wall"] = colour(kWall);
  j["materials"]["floor"] = colour(kFloor);
  j["materials"]["ceiling"] = colour(kCeiling);
  j["materials"]["jamb"] = colour(kJamb);
  j["materials"]["jamb"]["editable"] = true;
  j["materials"]["glass"] = glass_material();
  j["materials"]["facade"] = facade_material();
  // Desk height, 1 m and 3 m from the window wall (z = 4), on the window's axis.
  j["sensors"] =
      Json::array({sensor("desk-1m", 2.5, 0.85, 3.0), sensor("desk-3m", 2.5, 0.85, 1.0)});
  s.scene_json = dump(j);
  return s;
}

// ---- the Cornell box ----

ExampleScene cornell_box_example(const std::filesystem::path& source_dir) {
  ExampleScene s;
  s.name = "cornell-box";
  s.geometry_file = "CornellBox-Original.obj";
  s.copied_files = {source_dir / "CornellBox-Original.obj", source_dir / "CornellBox-Original.mtl"};
  Json j;
  j["geometry"] = s.geometry_file;
  j["up"] = "y";
  j["scale"] = 1.0;  // model units taken as metres: a 2 m box
  j["north"] = triple(0, 0, -1);
  j["patches"]["size"] = 0.15;
  // The MTL's Ke 17 12 4 read as radiance in cd/m² (as the scene reader does): a Lambertian
  // emitter's exitance is pi * Ke lm/m². Its reflectance is the MTL's Kd 0.78.
  j["materials"]["light"]["kind"] = "emitter";
  j["materials"]["light"]["exitance"] = triple(kPi * 17, kPi * 12, kPi * 4);
  s.scene_json = dump(j);
  return s;
}

// ---- the furnace ----

ExampleScene furnace_example() {
  constexpr Mm kSide = 2000;
  ModelBuilder b;
  const std::uint32_t m = b.material("furnace", Rgb::gray(0.5));
  const std::uint32_t g = b.group("furnace");
  const std::vector<Mm> span{0, kSide};
  for (int axis : {kX, kY, kZ}) {
    b.grid(axis, 0, +1, span, span, m, g);  // faces inwards
    b.grid(axis, kSide, -1, span, span, m, g);
  }
  ExampleScene s;
  s.name = "furnace";
  s.geometry_file = "furnace.obj";
  s.model = b.take();
  Json j;
  j["geometry"] = s.geometry_file;
  j["up"] = "y";
  j["scale"] = 1.0;
  j["patches"]["size"] = 0.25;
  j["materials"]["furnace"]["kind"] = "emitter";
  j["materials"]["furnace"]["exitance"] = triple(100, 100, 100);
  j["materials"]["furnace"]["rgb"] = triple(0.5, 0.5, 0.5);
  j["materials"]["furnace"]["editable"] = true;
  s.scene_json = dump(j);
  return s;
}

// ---- the storey ----

namespace {

struct StoreyLayout {
  // Inside a room; walls; the corridor; the openings (centred on the room's width).
  static constexpr Mm kRoomW = 3000, kRoomD = 3600, kH = 2700;
  static constexpr Mm kFacadeT = 300, kPartitionT = 200, kCorridorT = 200, kCorridorW = 2000;
  static constexpr Mm kRoofT = 300;
  static constexpr Mm kWindowW = 1600, kSill = 900, kHead = 2300;
  static constexpr Mm kDoorW = 900, kDoorH = 2100;

  int north = 0, south = 0;  // rooms per row; slot i of both rows shares its x range
  Mm base = 0;               // the storey's floor level (storeys stack by kH + kRoofT)

  Mm x0(int slot) const { return kFacadeT + slot * (kRoomW + kPartitionT); }
  Mm x1(int slot) const { return x0(slot) + kRoomW; }
  Mm centre(int slot) const { return x0(slot) + kRoomW / 2; }
  Mm length() const { return x1(north - 1) + kFacadeT; }  // outside, along x
  // Along z (north is -z): façade, north rooms, corridor wall, corridor, wall, south rooms.
  Mm north_room_z0() const { return kFacadeT; }
  Mm north_room_z1() const { return north_room_z0() + kRoomD; }
  Mm corridor_z0() const { return north_room_z1() + kCorridorT; }
  Mm corridor_z1() const { return corridor_z0() + kCorridorW; }
  Mm south_room_z0() const { return corridor_z1() + kCorridorT; }
  Mm south_room_z1() const { return south_room_z0() + kRoomD; }
  Mm depth() const { return south_room_z1() + kFacadeT; }
  std::vector<Mm> levels() const {
    return {base, base + kSill, base + kDoorH, base + kHead, base + kH};
  }
  std::vector<Mm> room_xs(int slot) const {
    const Mm c = centre(slot);
    return {x0(slot), c - kWindowW / 2, c - kDoorW / 2, c + kDoorW / 2, c + kWindowW / 2, x1(slot)};
  }
};

struct StoreyMaterials {
  std::uint32_t wall, floor, ceiling, jamb, door_frame, corridor_wall, corridor_floor, glass,
      facade;
};

// The material of a room's wall towards the corridor: `wall`, or the room's own.
struct RoomMaterials {
  std::uint32_t door_wall;
};

void add_room(ModelBuilder& b, const StoreyLayout& L, const StoreyMaterials& m,
              const RoomMaterials& own, int slot, bool north_row, std::uint32_t group) {
  using S = StoreyLayout;
  const std::vector<Mm> xs = L.room_xs(slot), ys = L.levels();
  const Mm z0 = north_row ? L.north_room_z0() : L.south_room_z0();
  const Mm z1 = north_row ? L.north_room_z1() : L.south_room_z1();
  const std::vector<Mm> zs{z0, z1};
  const Mm c = L.centre(slot);
  const Mm y0 = L.base;
  const Hole window{c - S::kWindowW / 2, c + S::kWindowW / 2, y0 + S::kSill, y0 + S::kHead};
  const Hole door{c - S::kDoorW / 2, c + S::kDoorW / 2, y0, y0 + S::kDoorH};
  const Mm facade_z = north_row ? z0 : z1, corridor_z = north_row ? z1 : z0;
  b.grid(kY, y0, +1, zs, xs, m.floor, group);
  b.grid(kY, y0 + S::kH, -1, zs, xs, m.ceiling, group);
  b.grid(kZ, z0, +1, xs, ys, north_row ? m.wall : own.door_wall, group,
         {north_row ? window : door});
  b.grid(kZ, z1, -1, xs, ys, north_row ? own.door_wall : m.wall, group,
         {north_row ? door : window});
  b.grid(kX, L.x0(slot), +1, ys, zs, m.wall, group);
  b.grid(kX, L.x1(slot), -1, ys, zs, m.wall, group);
  const Mm facade_out = north_row ? 0 : L.depth();
  add_window(b, window.u0, window.u1, window.v0, window.v1, facade_z, facade_out, xs, ys, m.jamb,
             m.glass, group, group);
  // The door: a threshold, two jambs and a head through the wall, all `door-frame` (a
  // threshold of floor would join every room's floor and the corridor's into one surface).
  const Mm corridor_face = north_row ? L.corridor_z0() : L.corridor_z1();
  const std::vector<Mm> depth =
      lines_in({}, std::min(corridor_z, corridor_face), std::max(corridor_z, corridor_face));
  const std::vector<Mm> across = lines_in(xs, door.u0, door.u1),
                        up = lines_in(ys, door.v0, door.v1);
  b.grid(kY, door.v0, +1, depth, across, m.door_frame, group);
  b.grid(kY, door.v1, -1, depth, across, m.door_frame, group);
  b.grid(kX, door.u0, +1, up, depth, m.door_frame, group);
  b.grid(kX, door.u1, -1, up, depth, m.door_frame, group);
}

void add_corridor(ModelBuilder& b, const StoreyLayout& L, const StoreyMaterials& m,
                  std::uint32_t group) {
  using S = StoreyLayout;
  std::vector<Mm> xs{S::kFacadeT, L.length() - S::kFacadeT};
  std::vector<Hole> north_doors, south_doors;
  for (int slot = 0; slot < L.north; ++slot) {
    const Hole door{L.centre(slot) - S::kDoorW / 2, L.centre(slot) + S::kDoorW / 2, L.base,
                    L.base + S::kDoorH};
    xs.push_back(door.u0);
    xs.push_back(door.u1);
    north_doors.push_back(door);
    if (slot < L.south) south_doors.push_back(door);
  }
  xs = sorted_unique(xs);
  const std::vector<Mm> ys = L.levels(), zs{L.corridor_z0(), L.corridor_z1()};
  b.grid(kY, L.base, +1, zs, xs, m.corridor_floor, group);
  b.grid(kY, L.base + S::kH, -1, zs, xs, m.ceiling, group);
  b.grid(kZ, L.corridor_z0(), +1, xs, ys, m.corridor_wall, group, north_doors);
  b.grid(kZ, L.corridor_z1(), -1, xs, ys, m.corridor_wall, group, south_doors);
  b.grid(kX, xs.front(), +1, ys, zs, m.corridor_wall, group);
  b.grid(kX, xs.back(), -1, ys, zs, m.corridor_wall, group);
}

// The storey's outside; the roof only on the top storey (`roof`), the storey above standing on
// the slab otherwise.
void add_envelope(ModelBuilder& b, const StoreyLayout& L, const StoreyMaterials& m, bool roof,
                  std::uint32_t group) {
  using S = StoreyLayout;
  std::vector<Mm> xs{0, L.length()};
  std::vector<Hole> north_windows, south_windows;
  for (int slot = 0; slot < L.north; ++slot) {
    const std::vector<Mm> room = L.room_xs(slot);
    xs.insert(xs.end(), room.begin() + 1, room.end() - 1);
    const Hole w{L.centre(slot) - S::kWindowW / 2, L.centre(slot) + S::kWindowW / 2,
                 L.base + S::kSill, L.base + S::kHead};
    north_windows.push_back(w);
    if (slot < L.south) south_windows.push_back(w);
  }
  xs = sorted_unique(xs);
  std::vector<Mm> ys = L.levels();
  ys.push_back(L.base + S::kH + S::kRoofT);
  const std::vector<Mm> zs{0, L.depth()};
  b.grid(kZ, 0, -1, xs, ys, m.facade, group, north_windows);
  b.grid(kZ, L.depth(), +1, xs, ys, m.facade, group, south_windows);
  b.grid(kX, 0, -1, ys, zs, m.facade, group);
  b.grid(kX, L.length(), +1, ys, zs, m.facade, group);
  if (roof) b.grid(kY, ys.back(), +1, zs, xs, m.facade, group);
}

}  // namespace

namespace {

// `storeys` storeys of `rooms` rooms each, stacked; with `own_walls` every room's wall towards
// the corridor is its own editable material, `room-SS-RR-wall` (one-room edits).
ExampleScene stacked_storeys(int storeys, int rooms, bool own_walls, const std::string& name) {
  ModelBuilder b;
  StoreyMaterials m{};
  m.wall = b.material("wall", kWall);
  m.floor = b.material("floor", kFloor);
  m.ceiling = b.material("ceiling", kCeiling);
  m.jamb = b.material("jamb", kJamb);
  m.door_frame = b.material("door-frame", kDoorFrame);
  m.corridor_wall = b.material("corridor-wall", kCorridorWall);
  m.corridor_floor = b.material("corridor-floor", kCorridorFloor);
  m.glass = b.material("glass", Rgb{});
  m.facade = b.material("facade", kFacade);
  Json sensors = Json::array();
  std::vector<std::string> own_names;
  for (int storey = 0; storey < storeys; ++storey) {
    StoreyLayout L;
    L.north = (rooms + 1) / 2;
    L.south = rooms / 2;
    L.base = storey * (StoreyLayout::kH + StoreyLayout::kRoofT);
    int number_of_room = 0;
    for (int row = 0; row < 2; ++row) {
      const bool north_row = row == 0;
      for (int slot = 0; slot < (north_row ? L.north : L.south); ++slot) {
        char room[48];
        if (storeys == 1)
          std::snprintf(room, sizeof room, "room-%02d", ++number_of_room);
        else
          std::snprintf(room, sizeof room, "room-%02d-%02d", storey + 1, ++number_of_room);
        RoomMaterials own{m.wall};
        if (own_walls) {
          own_names.push_back(std::string(room) + "-wall");
          own.door_wall = b.material(own_names.back(), kWall);
        }
        add_room(b, L, m, own, slot, north_row, b.group(room));
        const Mm z0 = north_row ? L.north_room_z0() : L.south_room_z0();
        sensors.push_back(sensor(room, metres(L.centre(slot)), metres(L.base) + 0.85,
                                 metres(z0 + StoreyLayout::kRoomD / 2)));
      }
    }
    add_corridor(b, L, m,
                 b.group(storeys == 1 ? "corridor" : "corridor-" + std::to_string(storey + 1)));
    add_envelope(b, L, m, storey + 1 == storeys,
                 b.group(storeys == 1 ? "facade" : "facade-" + std::to_string(storey + 1)));
  }

  ExampleScene s;
  s.name = name;
  s.geometry_file = s.name + ".obj";
  s.model = b.take();
  Json j = daylit_scene(s.geometry_file);
  // Sized so that 20 rooms make about 59,000 patches; the corridor and the outside coarser.
  j["patches"]["per_material"]["ceiling"] = 0.5;
  j["patches"]["per_material"]["corridor-wall"] = 0.5;
  j["patches"]["per_material"]["corridor-floor"] = 0.5;
  j["patches"]["per_material"]["facade"] = 1.0;
  j["materials"]["wall"] = colour(kWall);
  j["materials"]["floor"] = colour(kFloor);
  j["materials"]["ceiling"] = colour(kCeiling);
  j["materials"]["jamb"] = colour(kJamb);
  for (const std::string& own : own_names) j["materials"][own] = colour(kWall);
  // Few variables: only the rooms' own surfaces and the glazing are editable.
  j["materials"]["door-frame"] = fixed_colour(kDoorFrame);
  j["materials"]["corridor-wall"] = fixed_colour(kCorridorWall);
  j["materials"]["corridor-floor"] = fixed_colour(kCorridorFloor);
  j["materials"]["glass"] = glass_material();
  j["materials"]["facade"] = facade_material();
  j["sensors"] = sensors;
  s.scene_json = dump(j);
  return s;
}

}  // namespace

ExampleScene storey_example(int rooms) {
  if (rooms < 1 || rooms > 1000)
    throw InputError("storey: the number of rooms must be 1..1000, got " + std::to_string(rooms));
  return stacked_storeys(1, rooms, false, "storey-" + std::to_string(rooms));
}

ExampleScene building_example(int storeys, int rooms) {
  if (storeys < 1 || storeys > 20)
    throw InputError("building: the number of storeys must be 1..20, got " +
                     std::to_string(storeys));
  if (rooms < 1 || rooms > 40)
    throw InputError("building: the number of rooms per storey must be 1..40, got " +
                     std::to_string(rooms));
  // Every room's own wall is a variable: at most Monomial::kMaxVariables of them.
  if (storeys * rooms > 200)
    throw InputError("building: at most 200 rooms in all (their own walls are variables), got " +
                     std::to_string(storeys * rooms));
  return stacked_storeys(storeys, rooms, true,
                         "building-" + std::to_string(storeys) + "x" + std::to_string(rooms));
}

// ---- files ----

std::string obj_text(const ExampleModel& model, const std::string& mtl_file,
                     const std::string& header) {
  std::ostringstream out;
  out << header << "mtllib " << mtl_file << "\n";
  for (const Vec3& p : model.positions)
    out << "v " << number(p.x) << ' ' << number(p.y) << ' ' << number(p.z) << "\n";
  std::uint32_t group = ~0u, material = ~0u;
  for (const ExampleModel::Face& f : model.faces) {
    if (f.group != group) {
      group = f.group;
      out << "g " << model.groups[group] << "\n";
      material = ~0u;
    }
    if (f.material != material) {
      material = f.material;
      out << "usemtl " << model.materials[material].name << "\n";
    }
    out << 'f';
    for (std::uint32_t c : f.corners) out << ' ' << c + 1;
    out << "\n";
  }
  return out.str();
}

std::string mtl_text(const ExampleModel& model, const std::string& header) {
  std::ostringstream out;
  out << header;
  for (const ExampleModel::MtlEntry& m : model.materials) {
    out << "\nnewmtl " << m.name << "\n";
    out << "Kd " << number(m.kd.r) << ' ' << number(m.kd.g) << ' ' << number(m.kd.b) << "\n";
    if (m.ke.max_component() > 0)
      out << "Ke " << number(m.ke.r) << ' ' << number(m.ke.g) << ' ' << number(m.ke.b) << "\n";
  }
  return out.str();
}

namespace {

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw InputError(FileLoc{path.string()}, "can't write the file");
}

std::string header_for(const ExampleScene& s) {
  return "# " + s.name +
         ": generated by ca-examples (common/scene/example_scenes.cpp); regenerate rather than "
         "edit.\n"
         "# Model coordinates: y up, metres, north -z; faces counter-clockwise seen from the "
         "front.\n";
}

}  // namespace

std::vector<std::filesystem::path> write_example(const ExampleScene& scene,
                                                 const std::filesystem::path& folder) {
  for (const std::filesystem::path& from : scene.copied_files) {
    if (!std::filesystem::is_regular_file(from))
      throw InputError(FileLoc{from.string()}, "missing: the " + scene.name + " example copies it");
  }
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError(FileLoc{folder.string()}, "can't create the folder: " + ec.message());
  std::vector<std::filesystem::path> written;
  if (scene.model) {
    const std::filesystem::path obj = folder / scene.geometry_file;
    const std::string mtl =
        std::filesystem::path(scene.geometry_file).replace_extension(".mtl").string();
    write_text(obj, obj_text(*scene.model, mtl, header_for(scene)));
    write_text(folder / mtl, mtl_text(*scene.model, header_for(scene)));
    written.push_back(obj);
    written.push_back(folder / mtl);
  }
  for (const std::filesystem::path& from : scene.copied_files) {
    const std::filesystem::path to = folder / from.filename();
    if (std::filesystem::exists(to) && std::filesystem::equivalent(from, to)) {
      written.push_back(to);
      continue;
    }
    std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing, ec);
    if (ec)
      throw InputError(FileLoc{to.string()}, "can't copy " + from.string() + ": " + ec.message());
    // A copy from a read-only source would stay read-only and block the next regeneration.
    std::filesystem::permissions(to, std::filesystem::perms::owner_write,
                                 std::filesystem::perm_options::add, ec);
    written.push_back(to);
  }
  write_text(folder / "scene.json", scene.scene_json);
  written.push_back(folder / "scene.json");
  return written;
}

}  // namespace ca
