#include "common/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <span>

#include "common/base/messages.h"
#include "common/colour/colour.h"
#include "common/file/json_reader.h"
#include "common/file/text_file.h"
#include "common/scene/gltf_reader.h"
#include "common/scene/grids.h"
#include "common/scene/ifc/ifc_import.h"
#include "common/scene/obj_reader.h"
#include "common/scene/triangulate.h"

namespace ca {

const char* to_string(MaterialKind kind) {
  switch (kind) {
    case MaterialKind::Diffuse:
      return "diffuse";
    case MaterialKind::Glazing:
      return "glazing";
    case MaterialKind::Emitter:
      return "emitter";
  }
  return "?";
}

std::optional<MaterialId> Scene::find_material(const std::string& name) const {
  for (std::size_t i = 0; i < materials.size(); ++i) {
    if (materials[i].name == name) return MaterialId(static_cast<MaterialId::Value>(i));
  }
  return std::nullopt;
}

double Scene::patch_size(MaterialId m) const {
  CA_CHECK_LT(m.value, materials.size());
  return materials[m.value].patch_size.value_or(patches.size);
}

namespace {

// ---- the model frame ----

// Model axes as world axes: world = scale * (p.east, p.north, p.up). east = north x up makes
// (east, north, up) right-handed, so the transform is a rotation, never a mirror.
struct ModelFrame {
  Vec3 east, north, up;
  double scale = 1;

  Vec3 point(const Vec3& p) const {
    return scale * Vec3(glm::dot(p, east), glm::dot(p, north), glm::dot(p, up));
  }
  Vec3 direction(const Vec3& d) const {
    return glm::normalize(Vec3(glm::dot(d, east), glm::dot(d, north), glm::dot(d, up)));
  }
};

Vec3 up_axis(const std::string& up) { return up == "z" ? Vec3(0, 0, 1) : Vec3(0, 1, 0); }

ModelFrame frame_of(const Scene& scene) {
  ModelFrame f;
  f.up = up_axis(scene.up);
  const Vec3 n = scene.north_model - glm::dot(scene.north_model, f.up) * f.up;
  f.north = glm::normalize(n);
  f.east = glm::cross(f.north, f.up);
  f.scale = scene.scale;
  return f;
}

// ---- scene.json ----

constexpr const char* kChannel[3] = {"red", "green", "blue"};

Vec3 to_vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
Rgb to_rgb(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

std::string format_triple(const std::array<double, 3>& a, int digits = 10) {
  return "[" + format_number(a[0], digits) + ", " + format_number(a[1], digits) + ", " +
         format_number(a[2], digits) + "]";
}
std::string format_rgb(const Rgb& c, int digits = 10) {
  return format_triple({c.r, c.g, c.b}, digits);
}

// Reflectance and transmittance channels lie in [0, 1]: "reflectance 1.3 (green) is above 1".
void check_unit_rgb(const JsonNode& node, const Rgb& c, const std::string& quantity) {
  for (int i = 0; i < 3; ++i) {
    if (c[i] < 0 || c[i] > 1) {
      node.fail(node.owner_prefix() + quantity + " " + format_number(c[i]) + " (" + kChannel[i] +
                ") is " + (c[i] < 0 ? "below 0" : "above 1"));
    }
  }
}

// What scene.json says about one material; unset fields fall back to the MTL or defaults.
struct MaterialSpec {
  std::string name;
  FileLoc at;
  std::optional<Rgb> reflectance;
  std::optional<bool> editable;
  std::optional<MaterialKind> kind;
  std::optional<double> transmittance;
  FileLoc transmittance_at;
  std::optional<Rgb> exitance;
  FileLoc exitance_at;
  std::optional<double> patch_size;
  FileLoc patch_size_at;
};

struct PatchSizeSpec {
  double size = 0;
  FileLoc at;
};

Rgb read_hex(const JsonNode& node) {
  const std::string text = node.string();
  try {
    return parse_hex_colour(text);
  } catch (const InputError& e) {
    node.fail(node.label() + ": " + e.what());
  }
}

Rgb read_lab(const JsonNode& node) {
  const std::array<double, 3> v = node.triple();
  if (v[0] < 0 || v[0] > 100) {
    node.fail(node.label() + ": L must be in 0..100, got " + format_number(v[0]));
  }
  const Lab lab{v[0], v[1], v[2]};
  if (std::optional<Rgb> rho = lab_to_reflectance(lab)) return *rho;
  const Rgb linear = lab_to_linear(lab);
  std::vector<std::string> outside;
  for (int i = 0; i < 3; ++i) {
    if (linear[i] < 0 || linear[i] > 1) {
      outside.push_back("linear " + std::string(kChannel[i]) + " " + format_number(linear[i], 4));
    }
  }
  node.fail(node.owner_prefix() + "lab " + format_triple(v) +
            " is outside the sRGB gamut (it would need " + join(outside) +
            "), and a reflectance must lie in 0..1 in every channel; lower its chroma (a, b)");
}

Rgb read_rgb_reflectance(const JsonNode& node) {
  const Rgb c = to_rgb(node.triple());
  check_unit_rgb(node, c, "reflectance");
  return c;
}

MaterialSpec read_material_spec(const std::string& name, const JsonNode& raw) {
  const JsonNode node = raw.owned_by("material " + quote(name));
  const std::string what = "material " + quote(name);
  node.expect_fields(
      {"hex", "rgb", "lab", "editable", "kind", "transmittance", "exitance", "patch_size"}, what);
  MaterialSpec spec;
  spec.name = name;
  spec.at = node.loc();
  std::optional<std::string> colour_field;
  for (const char* field : {"hex", "rgb", "lab"}) {
    const std::optional<JsonNode> c = node.find(field);
    if (!c) continue;
    if (colour_field) {
      c->fail(what + ": give one colour, not both " + quote(*colour_field) + " and " +
              quote(field));
    }
    colour_field = field;
    spec.reflectance = field == std::string_view("hex")   ? read_hex(*c)
                       : field == std::string_view("rgb") ? read_rgb_reflectance(*c)
                                                          : read_lab(*c);
  }
  if (auto n = node.find("editable")) spec.editable = n->boolean();
  if (auto n = node.find("kind")) {
    const std::string kind = n->one_of({"diffuse", "glazing", "emitter"});
    spec.kind = kind == "glazing"   ? MaterialKind::Glazing
                : kind == "emitter" ? MaterialKind::Emitter
                                    : MaterialKind::Diffuse;
  }
  if (auto n = node.find("transmittance")) {
    const double t = n->number();
    if (t < 0 || t > 1) {
      n->fail(what + ": transmittance " + format_number(t) + " is " +
              (t < 0 ? "below 0" : "above 1"));
    }
    spec.transmittance = t;
    spec.transmittance_at = n->loc();
  }
  if (auto n = node.find("exitance")) {
    const Rgb e = to_rgb(n->triple());
    for (int i = 0; i < 3; ++i) {
      if (e[i] < 0) {
        n->fail(what + ": exitance " + format_number(e[i]) + " (" + kChannel[i] +
                ") is negative; emitted light is 0 or more lm/m²");
      }
    }
    spec.exitance = e;
    spec.exitance_at = n->loc();
  }
  if (auto n = node.find("patch_size")) {
    spec.patch_size = n->positive();
    spec.patch_size_at = n->loc();
  }
  return spec;
}

std::map<std::string, MaterialSpec> read_material_specs(const JsonNode& root) {
  std::map<std::string, MaterialSpec> specs;
  if (auto materials = root.find("materials")) {
    for (const auto& [name, node] : materials->members()) {
      specs.emplace(name, read_material_spec(name, node));
    }
  }
  return specs;
}

// Reads up, scale and north into the scene; they define how every model position is read.
// An IFC geometry brings its own: z up, metres, and its true north as the default.
void read_frame(const JsonNode& root, const IfcImport* ifc, Scene* scene) {
  if (auto n = root.find("up")) scene->up = n->one_of({"y", "z"});
  if (auto n = root.find("scale")) scene->scale = n->positive();
  if (ifc) {
    if (auto n = root.find("up"); n && scene->up != "z")
      n->fail(n->label() + ": an IFC geometry is z up; leave \"up\" out or give \"z\"");
    if (auto n = root.find("scale"))
      n->fail(n->label() + ": an IFC geometry is read in metres from its own length unit (" +
              ifc->length_unit + "); leave \"scale\" out");
    scene->up = "z";
  }
  const Vec3 up = up_axis(scene->up);
  scene->north_model = ifc ? ifc->north : scene->up == "z" ? Vec3(0, 1, 0) : Vec3(0, 0, -1);
  if (auto n = root.find("north")) {
    const Vec3 north = to_vec3(n->triple());
    const double length = glm::length(north);
    if (!(length > 0)) n->fail(n->label() + " must not be zero");
    if (std::abs(glm::dot(north, up)) > 1e-6 * length) {
      n->fail(n->label() + " " + format_triple({north.x, north.y, north.z}) +
              " must be horizontal: its " + scene->up + " component must be 0, since up is " +
              quote(scene->up));
    }
    scene->north_model = north;
  }
}

void read_site(const JsonNode& root, const IfcImport* ifc, Scene* scene) {
  if (ifc) {
    scene->site.latitude = ifc->latitude.value_or(0);
    scene->site.longitude = ifc->longitude.value_or(0);
    scene->site.elevation = ifc->elevation.value_or(0);
  }
  const std::optional<JsonNode> site = root.find("site");
  if (!site) return;
  site->expect_fields({"latitude", "longitude", "timezone", "elevation"}, quote("site"));
  if (auto n = site->find("latitude")) scene->site.latitude = n->number_in(-90, 90);
  if (auto n = site->find("longitude")) scene->site.longitude = n->number_in(-180, 180);
  if (auto n = site->find("timezone")) scene->site.timezone = n->number_in(-12, 14);
  if (auto n = site->find("elevation")) scene->site.elevation = n->number();
}

void read_ground(const JsonNode& root, Scene* scene) {
  const std::optional<JsonNode> ground = root.find("ground");
  if (!ground) return;
  ground->expect_fields({"reflectance"}, quote("ground"));
  if (auto n = ground->find("reflectance")) scene->ground_reflectance = n->number_in(0, 1);
}

std::map<std::string, PatchSizeSpec> read_patches(const JsonNode& root, Scene* scene) {
  std::map<std::string, PatchSizeSpec> per_material;
  const std::optional<JsonNode> patches = root.find("patches");
  if (!patches) return per_material;
  patches->expect_fields({"size", "per_material"}, quote("patches"));
  if (auto n = patches->find("size")) scene->patches.size = n->positive();
  if (auto sizes = patches->find("per_material")) {
    for (const auto& [name, node] : sizes->members()) {
      per_material.emplace(name, PatchSizeSpec{node.positive(), node.loc()});
    }
  }
  return per_material;
}

// How messages name a light or sensor: `light "pendant"`, or "lights[2]" when it has no name.
std::string item_label(const JsonNode& raw, const std::string& kind) {
  if (raw.json().is_object()) {
    const auto it = raw.json().find("name");
    if (it != raw.json().end() && it->is_string())
      return kind + " " + quote(it->get<std::string>());
  }
  return raw.label();
}

std::string read_item_name(const JsonNode& item, const std::string& kind,
                           std::map<std::string, int>* seen) {
  const std::string name = item.required("name").string();
  const JsonNode name_node = item.required("name");
  if (name.empty()) name_node.fail(name_node.label() + " must not be empty");
  auto [it, inserted] = seen->emplace(name, name_node.loc().line);
  if (!inserted) {
    name_node.fail(kind + " " + quote(name) + " is named twice (also at line " +
                   std::to_string(it->second) + ")");
  }
  return name;
}

// A light's photometry: its file (relative to scene.json), its nadir and C0 directions.
std::shared_ptr<const LuminaireDistribution> read_luminaire(
    const JsonNode& node, const ModelFrame& frame, const std::filesystem::path& scene_file) {
  const JsonNode file_node = node.required("photometry");
  const std::filesystem::path given(file_node.string());
  if (given.empty()) file_node.fail(file_node.label() + " must name an .ies or .ldt file");
  const std::filesystem::path file = given.is_absolute() ? given : scene_file.parent_path() / given;
  Photometry table = [&] {
    try {
      return Photometry::read(file);
    } catch (const InputError& e) {
      // The photometry file's own place and message, and where scene.json names it.
      std::string message = e.what();
      const std::string prefix = e.loc().str() + ": ";
      if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
      throw InputError(e.loc(),
                       message + " (" + file_node.label() + ", " + file_node.loc().str() + ")");
    }
  }();
  if (!(table.luminaire_flux_lm() > 0))
    file_node.fail(file_node.label() + ": " + quote(file.string()) + " emits no light");
  auto direction = [&](std::string_view key, const Vec3& fallback) {
    const std::optional<JsonNode> n = node.find(key);
    if (!n) return fallback;
    const Vec3 d = to_vec3(n->triple());
    if (!(glm::length(d) > 0)) n->fail(n->label() + " must not be zero");
    return frame.direction(d);
  };
  const Vec3 nadir = direction("aim", Vec3(0, 0, -1));
  // C0 east unless the luminaire points east or west.
  const Vec3 east_or_north = std::abs(nadir.x) > 0.999 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
  const Vec3 c0 = direction("c0", east_or_north);
  if (glm::length(glm::cross(c0, nadir)) < 1e-6) {
    const JsonNode n = node.required("c0");
    n.fail(n.label() + " must not be parallel to \"aim\"");
  }
  return std::make_shared<const LuminaireDistribution>(std::move(table), nadir, c0);
}

void read_lights(const JsonNode& root, const ModelFrame& frame,
                 const std::filesystem::path& scene_file, Scene* scene) {
  const std::optional<JsonNode> lights = root.find("lights");
  if (!lights) return;
  std::map<std::string, int> seen;
  for (const JsonNode& raw : lights->elements()) {
    raw.expect_fields({"name", "kind", "position", "flux_lm", "rgb", "photometry", "aim", "c0"},
                      item_label(raw, "light"));
    PointLight light;
    light.name = read_item_name(raw, "light", &seen);
    const JsonNode node = raw.owned_by("light " + quote(light.name));
    if (auto n = node.find("kind")) n->one_of({"point"});
    light.position = frame.point(to_vec3(node.required("position").triple()));
    if (node.find("photometry")) {
      light.distribution = read_luminaire(node, frame, scene_file);
      light.flux_lm = light.distribution->table().luminaire_flux_lm();
    } else {
      for (const char* key : {"aim", "c0"})
        if (auto n = node.find(key)) n->fail(n->label() + " needs \"photometry\"");
    }
    const std::optional<JsonNode> flux = light.distribution
                                             ? node.find("flux_lm")
                                             : std::optional<JsonNode>(node.required("flux_lm"));
    if (flux) {
      light.flux_lm = flux->number();
      if (light.flux_lm < 0)
        flux->fail(flux->label() + " must be 0 or more, got " + format_number(light.flux_lm));
    }
    if (auto n = node.find("rgb")) {
      light.colour = to_rgb(n->triple());
      if (std::min({light.colour.r, light.colour.g, light.colour.b}) < 0 ||
          !(light.colour.luminance() > 0)) {
        n->fail(n->label() + " " + format_rgb(light.colour) +
                " must have no negative channel and a luminance above 0");
      }
    }
    scene->lights.push_back(light);
  }
}

void read_sensors(const JsonNode& root, const ModelFrame& frame, Scene* scene) {
  const std::optional<JsonNode> sensors = root.find("sensors");
  if (!sensors) return;
  std::map<std::string, int> seen;
  for (const JsonNode& raw : sensors->elements()) {
    raw.expect_fields({"name", "position", "normal"}, item_label(raw, "sensor"));
    Sensor sensor;
    sensor.name = read_item_name(raw, "sensor", &seen);
    const JsonNode node = raw.owned_by("sensor " + quote(sensor.name));
    if (parse_grid_point_name(sensor.name)) {
      const JsonNode n = node.required("name");
      n.fail(n.owner_prefix() + "names of the form NAME[i,j] are kept for the points of \"grids\"");
    }
    sensor.position = frame.point(to_vec3(node.required("position").triple()));
    Vec3 normal = up_axis(scene->up);
    if (auto n = node.find("normal")) {
      normal = to_vec3(n->triple());
      if (!(glm::length(normal) > 0)) n->fail(n->label() + " must not be zero");
    }
    sensor.normal = frame.direction(normal);
    scene->sensors.push_back(sensor);
  }
}

// ---- grids ----

// A grid's plane from "corners" (a rectangle in model coordinates, corners in order around it).
GridPlane read_grid_corners(const JsonNode& node, const ModelFrame& frame) {
  const std::vector<JsonNode> corners = node.elements();
  if (corners.size() != 4) {
    node.fail(node.label() + " must list 4 corners [x, y, z] in order around the rectangle, got " +
              std::to_string(corners.size()));
  }
  std::array<Vec3, 4> p;
  for (std::size_t k = 0; k < 4; ++k) p[k] = frame.point(to_vec3(corners[k].triple()));
  GridPlane plane;
  plane.origin = p[0];
  plane.u = p[1] - p[0];
  plane.v = p[3] - p[0];
  const double size = std::max(glm::length(plane.u), glm::length(plane.v));
  const Vec3 n = glm::cross(plane.u, plane.v);
  if (!(glm::length(n) > 1e-9 * size * size))
    node.fail(node.label() + ": the corners lie on a line");
  const Vec3 unit_n = glm::normalize(n);
  const double tolerance = 1e-4 * size;
  const double off_plane = std::abs(glm::dot(p[2] - p[0], unit_n));
  if (off_plane > tolerance) {
    node.fail(node.label() + " are not planar: the third corner is " + format_number(off_plane, 4) +
              " m off the plane of the other three");
  }
  const double skew = glm::length(p[2] - (p[0] + plane.u + plane.v));
  const double shear = std::abs(glm::dot(plane.u, plane.v)) / glm::length(plane.u);
  if (skew > tolerance || shear > tolerance) {
    node.fail(node.label() + " are not a rectangle (corners in order around it, right angles)");
  }
  // Facing the upper side; a vertical plane has none, so its "normal" must be given.
  plane.normal = unit_n.z < 0 ? -unit_n : unit_n;
  return plane;
}

// A horizontal grid's plane from "min", "max" (model horizontal axes) and "height" (model up).
GridPlane read_grid_box(const JsonNode& node, const ModelFrame& frame, const std::string& up) {
  const auto pair = [&](std::string_view key) {
    const JsonNode n = node.required(key);
    const std::vector<JsonNode> e = n.elements();
    if (e.size() != 2) n.fail(n.label() + " must be [a, b] on the model's horizontal axes");
    return std::array<double, 2>{e[0].number(), e[1].number()};
  };
  const std::array<double, 2> lo = pair("min"), hi = pair("max");
  const double h = node.required("height").number();
  for (int k = 0; k < 2; ++k) {
    if (!(hi[k] > lo[k])) {
      const JsonNode n = node.required("max");
      n.fail(n.label() + " must be above \"min\" on both axes");
    }
  }
  // Model coordinates: up "y" puts the horizontal axes on x and z, up "z" on x and y.
  const auto model_point = [&](double a, double b) {
    return up == "z" ? Vec3(a, b, h) : Vec3(a, h, b);
  };
  const Vec3 o = frame.point(model_point(lo[0], lo[1]));
  GridPlane plane;
  plane.origin = o;
  plane.u = frame.point(model_point(hi[0], lo[1])) - o;
  plane.v = frame.point(model_point(lo[0], hi[1])) - o;
  plane.normal = Vec3(0, 0, 1);
  return plane;
}

// ---- rooms ----

// A room of scene.json in model coordinates: footprint [a, b] on the model's horizontal axes,
// floor_height on its up axis.
RoomOutline read_room(const JsonNode& raw, std::map<std::string, int>* seen) {
  raw.expect_fields({"name", "storey", "footprint", "floor_height", "height"},
                    item_label(raw, "room"));
  RoomOutline room;
  room.name = read_item_name(raw, "room", seen);
  const JsonNode node = raw.owned_by("room " + quote(room.name));
  if (room.name.find_first_of("[],") != std::string::npos) {
    const JsonNode n = node.required("name");
    n.fail(n.label() + " " + quote(room.name) +
           " must not contain '[', ']' or ',' (it names the "
           "room's grid)");
  }
  room.defined_at = node.loc();
  if (auto n = node.find("storey")) room.storey = n->string();
  const JsonNode footprint = node.required("footprint");
  for (const JsonNode& corner : footprint.elements()) {
    const std::vector<JsonNode> e = corner.elements();
    if (e.size() != 2)
      corner.fail(corner.label() + " must be [a, b] on the model's horizontal axes");
    room.footprint.emplace_back(e[0].number(), e[1].number());
  }
  if (room.footprint.size() < 3)
    footprint.fail(footprint.label() + " needs at least 3 corners, got " +
                   std::to_string(room.footprint.size()));
  room.floor_height = node.required("floor_height").number();
  room.height = node.required("height").positive();
  return room;
}

// Rooms into the world frame: the plan polygon turned with the model, counter-clockwise.
RoomOutline room_in_world(const RoomOutline& model_room, const ModelFrame& frame,
                          const std::string& up) {
  RoomOutline r = model_room;
  r.footprint.clear();
  double z = 0;
  for (const Vec2& p : model_room.footprint) {
    const Vec3 m = up == "z" ? Vec3(p.x, p.y, model_room.floor_height)
                             : Vec3(p.x, model_room.floor_height, p.y);
    const Vec3 w = frame.point(m);
    r.footprint.emplace_back(w.x, w.y);
    z = w.z;
  }
  r.floor_height = z;
  r.height = model_room.height * frame.scale;
  r.footprint = simplified_outline(r.footprint, 1e-9 * frame.scale);
  if (r.footprint.size() < 3)
    throw InputError(r.defined_at, "room " + quote(r.name) + ": the footprint has no area");
  return r;
}

void read_rooms(const JsonNode& root, const ModelFrame& frame, const IfcImport* ifc, Scene* scene) {
  std::vector<RoomOutline> rooms;
  if (auto list = root.find("rooms")) {
    std::map<std::string, int> seen;
    for (const JsonNode& raw : list->elements()) rooms.push_back(read_room(raw, &seen));
  } else if (ifc) {
    rooms = ifc->rooms;
  }
  for (const RoomOutline& r : rooms) scene->rooms.push_back(room_in_world(r, frame, scene->up));
}

// ---- grids ----

// "grids": "rooms", or an entry {"rooms": true, "height", "spacing", "border"}: one grid per room.
void add_room_grids(const JsonNode& node, bool shorthand, Scene* scene,
                    std::map<std::string, int>* seen) {
  RoomGridSpec spec;
  spec.at = node.loc();
  if (!shorthand) {
    node.expect_fields({"rooms", "height", "spacing", "border"}, "the rooms' grids");
    const JsonNode flag = node.required("rooms");
    if (!flag.boolean()) flag.fail(flag.label() + " must be true (or leave the entry out)");
    if (auto n = node.find("height")) spec.height = n->number();
    if (auto n = node.find("spacing")) spec.spacing = n->number(), spec.spacing_at = n->loc();
    if (auto n = node.find("border")) spec.border = n->number(), spec.border_at = n->loc();
  }
  if (scene->rooms.empty()) {
    node.fail(
        "\"grids\": a grid per room needs rooms: list them under \"rooms\", or name an "
        "IFC geometry with spaces");
  }
  for (const RoomOutline& room : scene->rooms) {
    const auto [it, fresh] = seen->emplace(room.name, spec.at.line);
    if (!fresh) {
      node.fail("grid " + quote(room.name) +
                " of the room of that name is named twice (also at "
                "line " +
                std::to_string(it->second) + ")");
    }
    if (std::optional<Grid> g = expand_room_grid(spec, room, &scene->sensors, &scene->warnings))
      scene->grids.push_back(*g);
  }
}

void read_grids(const JsonNode& root, const ModelFrame& frame, Scene* scene) {
  const std::optional<JsonNode> grids = root.find("grids");
  if (!grids) return;
  std::map<std::string, int> seen;
  if (grids->json().is_string()) {
    if (grids->string() != "rooms")
      grids->fail(grids->label() + " must be a list of grids or \"rooms\" (a grid per room)");
    add_room_grids(*grids, true, scene, &seen);
    return;
  }
  for (const JsonNode& raw : grids->elements()) {
    if (raw.json().is_object() && raw.json().contains("rooms")) {
      add_room_grids(raw, false, scene, &seen);
      continue;
    }
    raw.expect_fields({"name", "corners", "min", "max", "height", "spacing", "border", "normal"},
                      item_label(raw, "grid"));
    const std::string name = read_item_name(raw, "grid", &seen);
    const JsonNode node = raw.owned_by("grid " + quote(name));
    if (name.find_first_of("[],") != std::string::npos) {
      const JsonNode n = node.required("name");
      n.fail(n.label() + " " + quote(name) + " must not contain '[', ']' or ','");
    }
    const bool has_corners = node.find("corners").has_value();
    const bool has_box = node.find("min") || node.find("max") || node.find("height");
    if (has_corners == has_box) {
      node.fail("grid " + quote(name) + ": give either \"corners\" or \"min\", \"max\" and " +
                "\"height\"");
    }
    GridPlane plane = has_corners ? read_grid_corners(node.required("corners"), frame)
                                  : read_grid_box(node, frame, scene->up);
    if (auto n = node.find("normal")) {
      const Vec3 normal = to_vec3(n->triple());
      if (!(glm::length(normal) > 0)) n->fail(n->label() + " must not be zero");
      plane.normal = frame.direction(normal);
    } else if (std::abs(plane.normal.z) < 1e-6) {
      node.fail("grid " + quote(name) + ": the plane is vertical; give its \"normal\"");
    }
    GridSpec spec;
    spec.name = name;
    spec.at = node.loc();
    spec.plane = plane;
    const JsonNode spacing = node.required("spacing");
    spec.spacing = spacing.number();
    spec.spacing_at = spacing.loc();
    spec.border_at = node.loc();
    if (auto n = node.find("border")) {
      spec.border = n->number();
      spec.border_at = n->loc();
    }
    scene->grids.push_back(expand_grid(spec, &scene->sensors));
  }
}

std::filesystem::path read_geometry_path(const JsonNode& root,
                                         const std::filesystem::path& scene_file) {
  const JsonNode node = root.required("geometry");
  const std::filesystem::path given(node.string());
  if (given.empty()) node.fail(node.label() + " must name the model file");
  std::string ext = given.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".obj" && ext != ".ifc" && !is_gltf_path(given)) {
    node.fail(node.label() + " must be an OBJ (.obj), glTF (.gltf, .glb) or IFC (.ifc) file, got " +
              quote(given.string()) + "; other formats are not read yet");
  }
  return given.is_absolute() ? given : scene_file.parent_path() / given;
}

// ---- materials: scene.json over MTL over defaults ----

constexpr double kDefaultMaterialGrey = 0.5;

class MaterialResolver {
 public:
  MaterialResolver(const ObjModel& model, const std::map<std::string, MaterialSpec>& specs,
                   const std::map<std::string, PatchSizeSpec>& sizes,
                   std::vector<std::string>* warnings)
      : model_(model), specs_(specs), sizes_(sizes), warnings_(warnings) {}

  Material resolve(std::size_t index) const {
    const std::string& name = model_.materials[index];
    const MaterialSpec* spec = find(specs_, name);
    const MtlMaterial* mtl = model_.find_library_material(name);
    if (!spec && !mtl && name != kDefaultMaterialName) {
      throw InputError(model_.material_first_use[index],
                       "usemtl " + quote(name) +
                           ": no material library defines it and scene.json " +
                           "does not list it under \"materials\"");
    }
    Material m;
    m.name = name;
    m.defined_at = spec ? spec->at : mtl ? mtl->defined_at : model_.material_first_use[index];
    m.kind = kind(name, spec, mtl);
    m.editable = spec && spec->editable ? *spec->editable : true;
    m.reflectance = reflectance(m, spec, mtl);
    if (m.kind == MaterialKind::Glazing) m.transmittance = transmittance(m, spec);
    if (m.kind == MaterialKind::Emitter) m.exitance = exitance(m, spec, mtl);
    m.patch_size = patch_size(name, spec);
    check_misplaced_fields(m, spec);
    return m;
  }

 private:
  template <class T>
  static const T* find(const std::map<std::string, T>& map, const std::string& name) {
    auto it = map.find(name);
    return it == map.end() ? nullptr : &it->second;
  }

  static bool emits(const MtlMaterial* mtl) {
    return mtl && mtl->ke && mtl->ke->max_component() > 0;
  }

  MaterialKind kind(const std::string& name, const MaterialSpec* spec,
                    const MtlMaterial* mtl) const {
    if (spec && spec->kind) {
      if (*spec->kind != MaterialKind::Emitter && emits(mtl)) {
        warnings_->push_back(spec->at.str() + ": material " + quote(name) + ": \"kind\": " +
                             quote(to_string(*spec->kind)) + " overrides the MTL's Ke at " +
                             mtl->ke_at.str() + "; it emits no light");
      }
      return *spec->kind;
    }
    return emits(mtl) ? MaterialKind::Emitter : MaterialKind::Diffuse;
  }

  // Glazing does not take the MTL's Kd: for glass a renderer's Kd is not the pane's
  // reflectance, and with the transmittance it would often exceed 1.
  Rgb reflectance(const Material& m, const MaterialSpec* spec, const MtlMaterial* mtl) const {
    if (spec && spec->reflectance) return *spec->reflectance;
    if (m.kind == MaterialKind::Glazing) return Rgb{};
    if (mtl && mtl->kd) {
      for (int i = 0; i < 3; ++i) {
        const double v = (*mtl->kd)[i];
        if (v < 0 || v > 1) {
          throw InputError(mtl->kd_at, "material " + quote(m.name) + ": Kd " + format_number(v) +
                                           " (" + kChannel[i] + ") is " +
                                           (v < 0 ? "below 0" : "above 1") +
                                           "; a reflectance lies in 0..1 (a colour for it in " +
                                           "scene.json overrides the MTL)");
        }
      }
      return *mtl->kd;
    }
    if (m.name == kDefaultMaterialName && !mtl) {
      warnings_->push_back(m.defined_at.str() + ": faces without usemtl get material " +
                           quote(kDefaultMaterialName) + ", grey " +
                           format_number(kDefaultMaterialGrey) +
                           "; list it in scene.json \"materials\" to set its colour");
      return Rgb::gray(kDefaultMaterialGrey);
    }
    const FileLoc at = spec ? spec->at : mtl->defined_at;
    throw InputError(at, "material " + quote(m.name) + " has no colour: give it \"hex\", \"rgb\" " +
                             "or \"lab\" in scene.json (its MTL definition has no Kd)");
  }

  double transmittance(const Material& m, const MaterialSpec* spec) const {
    if (!spec || !spec->transmittance) {
      throw InputError(m.defined_at,
                       "material " + quote(m.name) + ": glazing needs \"transmittance\" (0..1)");
    }
    const double t = *spec->transmittance;
    for (int i = 0; i < 3; ++i) {
      if (m.reflectance[i] + t > 1 + 1e-9) {
        throw InputError(spec->transmittance_at,
                         "material " + quote(m.name) + ": reflectance " +
                             format_number(m.reflectance[i]) + " (" + kChannel[i] +
                             ") plus transmittance " + format_number(t) +
                             " exceed 1: a pane can't return more light than reaches it");
      }
    }
    return t;
  }

  // An MTL Ke is read the way renderers read it, as emitted radiance, here in cd/m² per
  // channel; a Lambertian emitter's exitance is then pi * Ke lm/m².
  Rgb exitance(const Material& m, const MaterialSpec* spec, const MtlMaterial* mtl) const {
    if (spec && spec->exitance) return *spec->exitance;
    if (emits(mtl)) {
      const Rgb ke = *mtl->ke;
      for (int i = 0; i < 3; ++i) {
        if (ke[i] < 0) {
          throw InputError(mtl->ke_at, "material " + quote(m.name) + ": Ke " +
                                           format_number(ke[i]) + " (" + kChannel[i] +
                                           ") is negative");
        }
      }
      const Rgb e = ke * kPi;
      warnings_->push_back(mtl->ke_at.str() + ": material " + quote(m.name) + " emits: Ke " +
                           format_rgb(ke) + " read as radiance in cd/m², exitance pi * Ke = " +
                           format_rgb(e, 4) + " lm/m²; give \"exitance\" in scene.json to set it");
      return e;
    }
    throw InputError(m.defined_at, "material " + quote(m.name) +
                                       ": an emitter needs \"exitance\" [r, g, b] in lm/m²");
  }

  std::optional<double> patch_size(const std::string& name, const MaterialSpec* spec) const {
    const PatchSizeSpec* global = find(sizes_, name);
    if (spec && spec->patch_size && global) {
      throw InputError(spec->patch_size_at,
                       "material " + quote(name) + ": patch size given twice, here and in " +
                           "\"patches.per_material\" at line " + std::to_string(global->at.line));
    }
    if (spec && spec->patch_size) return spec->patch_size;
    if (global) return global->size;
    return std::nullopt;
  }

  static void check_misplaced_fields(const Material& m, const MaterialSpec* spec) {
    if (!spec) return;
    if (spec->transmittance && m.kind != MaterialKind::Glazing) {
      throw InputError(
          spec->transmittance_at,
          "material " + quote(m.name) + ": \"transmittance\" needs \"kind\": \"glazing\"");
    }
    if (spec->exitance && m.kind != MaterialKind::Emitter) {
      throw InputError(spec->exitance_at,
                       "material " + quote(m.name) + ": \"exitance\" needs \"kind\": \"emitter\"");
    }
  }

  const ObjModel& model_;
  const std::map<std::string, MaterialSpec>& specs_;
  const std::map<std::string, PatchSizeSpec>& sizes_;
  std::vector<std::string>* warnings_;
};

// scene.json may be shared between variants of a model, so names the model lacks only warn.
template <class T>
void warn_unused(const std::map<std::string, T>& named, const std::string& where,
                 const std::vector<std::string>& used, std::vector<std::string>* warnings,
                 FileLoc (*loc_of)(const T&)) {
  for (const auto& [name, value] : named) {
    if (std::find(used.begin(), used.end(), name) != used.end()) continue;
    warnings->push_back(loc_of(value).str() + ": " + where + " " + quote(name) +
                        " is not used by the model" + did_you_mean(name, used) +
                        "; ignored. The model uses: " + join(used));
  }
}

// ---- the mesh ----

class MeshBuilder {
 public:
  MeshBuilder(const ObjModel& model, const ModelFrame& frame, const SceneLoadOptions& options,
              Scene* scene)
      : model_(model), options_(options), scene_(scene) {
    world_.reserve(model.positions.size());
    for (const Vec3& p : model.positions) world_.push_back(frame.point(p));
    index_.assign(world_.size(), kUnused);
    set_area_threshold();
  }

  void build() {
    std::vector<TriangleIndices> triangles;
    for (std::size_t f = 0; f < model_.polygons.size(); ++f) {
      const ObjPolygon& polygon = model_.polygons[f];
      const std::span<const std::uint32_t> corners(model_.polygon_vertices.data() + polygon.first,
                                                   polygon.count);
      triangles.clear();
      if (!triangulate_polygon(world_, corners, &triangles)) {
        scene_->warnings.push_back(
            loc(polygon).str() + ": polygon with " + std::to_string(polygon.count) +
            " vertices is self-intersecting or not planar; triangulated as a fan");
      }
      for (const TriangleIndices& t : triangles)
        add(t, polygon, FaceId(static_cast<FaceId::Value>(f)));
    }
    finish();
  }

 private:
  FileLoc loc(const ObjPolygon& p) const { return {model_.file, p.line}; }

  // Zero area means below 1e-12 of the diagonal squared of what the faces span.
  void set_area_threshold() {
    Vec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
    for (std::uint32_t v : model_.polygon_vertices) {
      lo = glm::min(lo, world_[v]);
      hi = glm::max(hi, world_[v]);
    }
    const double diagonal = model_.polygon_vertices.empty() ? 0 : glm::length(hi - lo);
    min_area_ = 1e-12 * diagonal * diagonal;
  }

  void add(const TriangleIndices& t, const ObjPolygon& polygon, FaceId face) {
    const TriangleShape shape = triangle_shape(world_[t[0]], world_[t[1]], world_[t[2]]);
    const double min_angle_deg = shape.smallest_angle_rad / kDegree;
    const std::string vertices = "vertices " + std::to_string(t[0] + 1) + ", " +
                                 std::to_string(t[1] + 1) + ", " + std::to_string(t[2] + 1);
    if (!(shape.area > 0) || shape.area < min_area_) {
      drop(polygon,
           "zero-area triangle (" + vertices + "; area " + format_number(shape.area, 3) + " m²)");
      ++scene_->dropped.zero_area;
      return;
    }
    if (min_angle_deg < options_.sliver_angle_degrees) {
      drop(polygon, "sliver triangle (" + vertices + "; smallest angle " +
                        format_number(min_angle_deg, 3) + "°, below " +
                        format_number(options_.sliver_angle_degrees) + "°)");
      ++scene_->dropped.sliver;
      return;
    }
    Mesh::Triangle tri;
    for (int k = 0; k < 3; ++k) tri.v[k] = remap(t[k]);
    tri.material = MaterialId(polygon.material);
    tri.face = face;
    tri.obj_line = polygon.line;
    scene_->mesh.triangles.push_back(tri);
  }

  void drop(const ObjPolygon& polygon, const std::string& what) {
    if (options_.strict) {
      throw InputError(loc(polygon), what + "; degenerate triangles are errors in strict mode");
    }
    scene_->dropped.messages.push_back(loc(polygon).str() + ": dropped a " + what);
  }

  // Only vertices of kept triangles go into the mesh.
  std::uint32_t remap(std::uint32_t v) {
    if (index_[v] == kUnused) {
      index_[v] = static_cast<std::uint32_t>(scene_->mesh.positions.size());
      scene_->mesh.positions.push_back(world_[v]);
    }
    return index_[v];
  }

  void finish() {
    const DroppedTriangles& d = scene_->dropped;
    const std::string counts = "(" + std::to_string(d.zero_area) + " zero-area, " +
                               std::to_string(d.sliver) + " sliver" + (d.sliver == 1 ? ")" : "s)");
    if (scene_->mesh.triangles.empty()) {
      throw InputError(FileLoc{model_.file}, "all " + std::to_string(d.total()) +
                                                 " triangles of the model are degenerate " +
                                                 counts + "; nothing is left");
    }
    // The triangles themselves are in scene.dropped.messages.
    if (d.total() > 0) {
      scene_->warnings.push_back(model_.file + ": dropped " + std::to_string(d.total()) +
                                 " degenerate triangles " + counts);
    }
  }

  const ObjModel& model_;
  const SceneLoadOptions& options_;
  Scene* scene_;
  std::vector<Vec3> world_;
  double min_area_ = 0;
  static constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> index_;  // OBJ vertex -> mesh vertex
};

// ---- an IFC geometry ----

bool is_ifc(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".ifc";
}

IfcImport read_ifc_geometry(const JsonNode& root, const std::filesystem::path& file) {
  std::string reason;
  if (!read_text_file(file, &reason)) {
    const JsonNode node = root.required("geometry");
    node.fail("cannot read the model " + quote(node.string()) + " (" + file.string() +
              "): " + reason);
  }
  return import_ifc(file);
}

// The import's kinds and transmittances, unless scene.json says otherwise for a material.
std::map<std::string, MaterialSpec> with_ifc_defaults(const IfcImport& ifc,
                                                      std::map<std::string, MaterialSpec> specs) {
  for (std::size_t i = 0; i < ifc.materials.size(); ++i) {
    const ImportedMaterial& m = ifc.materials[i];
    if (!m.glazing) continue;
    auto [it, fresh] = specs.try_emplace(m.name);
    MaterialSpec& spec = it->second;
    if (fresh) spec.name = m.name, spec.at = ifc.model.material_first_use[i];
    if (spec.kind && *spec.kind != MaterialKind::Glazing) continue;
    spec.kind = MaterialKind::Glazing;
    if (!spec.transmittance) {
      spec.transmittance = m.transmittance;
      spec.transmittance_at = ifc.model.material_first_use[i];
    }
  }
  return specs;
}

// What the import defaulted or left out, one line each (the full list: ca-import-ifc --report).
void add_ifc_warnings(const IfcImport& ifc, std::vector<std::string>* warnings) {
  auto ids = [](const std::vector<ImportNote>& notes) {
    std::vector<std::string> out;
    for (std::size_t k = 0; k < notes.size() && k < 8; ++k)
      out.push_back(std::string(1, '#') + std::to_string(notes[k].entity_id));
    if (notes.size() > 8) out.push_back("...");
    return join(out);
  };
  if (!ifc.not_imported.empty())
    warnings->push_back(ifc.file + ": " + std::to_string(ifc.not_imported.size()) +
                        " elements have no geometry the importer could convert and are left "
                        "out (" +
                        ids(ifc.not_imported) + "); ca-import-ifc --report lists them");
  if (!ifc.without_material.empty())
    warnings->push_back(ifc.file + ": " + std::to_string(ifc.without_material.size()) +
                        " elements have no material or surface style and are grey " +
                        format_number(kDefaultImportGrey) + " (" + ids(ifc.without_material) +
                        "); give material " + quote(kDefaultMaterialName) +
                        " a colour in scene.json");
  for (std::size_t i = 0; i < ifc.materials.size(); ++i) {
    const ImportedMaterial& m = ifc.materials[i];
    if (m.colour_defaulted && m.name != kDefaultMaterialName)
      warnings->push_back(ifc.model.material_first_use[i].str() + ": material " + quote(m.name) +
                          " has no colour in the file: grey " + format_number(kDefaultImportGrey));
    if (m.transmittance_defaulted)
      warnings->push_back(ifc.model.material_first_use[i].str() + ": glazing " + quote(m.name) +
                          ": the file gives no VisibleLightTransmittance; transmittance " +
                          format_number(kDefaultGlazingTransmittance) +
                          " (default; set it in scene.json \"materials\")");
  }
}

ObjModel read_model(const JsonNode& root, const std::filesystem::path& file) {
  std::string reason;
  if (is_gltf_path(file)) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
      const JsonNode node = root.required("geometry");
      node.fail("cannot read the model " + quote(node.string()) + " (" + file.string() +
                "): No such file");
    }
    return read_gltf(file);
  }
  const std::optional<std::string> text = read_text_file(file, &reason);
  if (!text) {
    const JsonNode node = root.required("geometry");
    node.fail("cannot read the model " + quote(node.string()) + " (" + file.string() +
              "): " + reason);
  }
  ObjModel model = read_obj(file, *text);
  if (model.polygons.empty()) throw InputError(FileLoc{model.file}, "the model has no faces");
  return model;
}

}  // namespace

Vec3 model_to_world_point(const Scene& scene, const Vec3& model_point) {
  return frame_of(scene).point(model_point);
}

Vec3 model_to_world_direction(const Scene& scene, const Vec3& model_direction) {
  return frame_of(scene).direction(model_direction);
}

Scene load_scene(const std::filesystem::path& scene_file, const SceneLoadOptions& options) {
  Scene scene;
  scene.scene_file = scene_file;
  const JsonDocument doc(scene_file);
  const JsonNode root = doc.root();
  if (!root.json().is_object()) {
    root.fail("the scene must be a JSON object {...}, got " + json_type_phrase(root.json()));
  }
  root.expect_fields({"geometry", "up", "scale", "north", "site", "ground", "patches", "materials",
                      "lights", "sensors", "rooms", "grids"},
                     "the scene");

  scene.geometry_file = read_geometry_path(root, scene_file);
  std::optional<IfcImport> ifc;
  if (is_ifc(scene.geometry_file)) ifc = read_ifc_geometry(root, scene.geometry_file);
  const IfcImport* imported = ifc ? &*ifc : nullptr;
  read_frame(root, imported, &scene);
  if (is_gltf_path(scene.geometry_file) && scene.up != "y")
    root.required("up").fail(root.required("up").label() +
                             " must be \"y\" for a glTF model (glTF 2.0 is +Y up); leave it out");
  const ModelFrame frame = frame_of(scene);
  read_site(root, imported, &scene);
  read_ground(root, &scene);
  const std::map<std::string, PatchSizeSpec> sizes = read_patches(root, &scene);
  std::map<std::string, MaterialSpec> specs = read_material_specs(root);
  if (ifc) specs = with_ifc_defaults(*ifc, std::move(specs));
  read_lights(root, frame, scene_file, &scene);
  read_sensors(root, frame, &scene);
  read_rooms(root, frame, imported, &scene);
  read_grids(root, frame, &scene);

  std::vector<std::string> import_warnings;
  if (ifc) add_ifc_warnings(*ifc, &import_warnings);
  const ObjModel model = ifc ? std::move(ifc->model) : read_model(root, scene.geometry_file);
  scene.warnings.insert(scene.warnings.begin(), model.warnings.begin(), model.warnings.end());
  scene.warnings.insert(scene.warnings.end(), import_warnings.begin(), import_warnings.end());
  const MaterialResolver resolver(model, specs, sizes, &scene.warnings);
  for (std::size_t i = 0; i < model.materials.size(); ++i)
    scene.materials.push_back(resolver.resolve(i));
  warn_unused<MaterialSpec>(specs, "material", model.materials, &scene.warnings,
                            [](const MaterialSpec& spec) { return spec.at; });
  warn_unused<PatchSizeSpec>(sizes, "\"patches.per_material\": material", model.materials,
                             &scene.warnings, [](const PatchSizeSpec& spec) { return spec.at; });

  MeshBuilder(model, frame, options, &scene).build();
  return scene;
}

}  // namespace ca
