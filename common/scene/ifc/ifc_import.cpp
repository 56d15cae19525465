#include "common/scene/ifc/ifc_import.h"

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>

#include "common/base/messages.h"
#include "common/file/atomic_write.h"
#include "common/file/text_file.h"
#include "common/scene/ifc/ifc_reader.h"
#include "common/scene/ifc/step_file.h"

namespace ca {

namespace {

// "#57". (Built without `"#" + std::to_string`, on which GCC 12 warns falsely, -Wrestrict.)
std::string entity_ref(long long id) {
  std::string s = std::to_string(id);
  s.insert(s.begin(), '#');
  return s;
}

// Room names become grid names ("NAME[i,j]"), so they are unique and free of '[', ']', ','.
void name_rooms_uniquely(std::vector<RoomOutline>* rooms) {
  std::set<std::string> used;
  for (RoomOutline& r : *rooms) {
    for (char& c : r.name)
      if (c == '[' || c == ']' || c == ',') c = c == ',' ? ';' : c == '[' ? '(' : ')';
    std::string name = r.name;
    if (used.count(name) && !r.storey.empty()) name = r.name + " (" + r.storey + ")";
    for (int k = 2; used.count(name); ++k) name = r.name + " (" + std::to_string(k) + ")";
    r.name = name;
    used.insert(name);
  }
}

nlohmann::ordered_json note_json(const ImportNote& n) {
  return {{"entity", n.entity_id}, {"class", n.ifc_class}, {"what", n.what}};
}

std::string shortest(double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, ec == std::errc() ? end : buffer);
}

double area_of(const RoomOutline& r) { return std::abs(signed_area(r.footprint)); }

}  // namespace

IfcImport import_ifc(const std::filesystem::path& file) {
  std::string reason;
  std::optional<std::string> text = read_text_file(file, &reason);
  if (!text) throw InputError(FileLoc{file.string()}, "cannot read the IFC file: " + reason);
  const StepFile scan = scan_step_file(file, *text);
  IfcImport import;
  import.file = file.string();
  import.schema = scan.schema;
  import.model.file = file.string();
  read_ifc_entities(scan, std::move(*text), &import);
  if (import.model.polygons.empty()) {
    throw InputError(FileLoc{import.file},
                     "no building element has geometry the importer could convert (" +
                         std::to_string(import.not_imported.size()) +
                         " elements left out; see the import report)");
  }
  name_rooms_uniquely(&import.rooms);
  return import;
}

std::string import_report_json(const IfcImport& im) {
  nlohmann::ordered_json j;
  j["file"] = im.file;
  j["schema"] = im.schema;
  j["length_unit"] = im.length_unit;
  j["metres_per_unit"] = im.metres_per_unit;
  nlohmann::ordered_json site = nlohmann::ordered_json::object();
  if (im.latitude) site["latitude"] = *im.latitude;
  if (im.longitude) site["longitude"] = *im.longitude;
  if (im.elevation) site["elevation"] = *im.elevation;
  j["site"] = site;
  j["north"] = {im.north.x, im.north.y, im.north.z};
  j["north_from"] = im.north_from;
  j["imported"] = im.imported;
  j["polygons"] = im.model.polygons.size();
  j["openings"] = im.openings;
  j["windows"] = im.windows;
  j["glazing_polygons"] = im.glazing_polygons;
  nlohmann::ordered_json materials = nlohmann::ordered_json::array();
  for (const ImportedMaterial& m : im.materials) {
    nlohmann::ordered_json e;
    e["name"] = m.name;
    e["kind"] = m.glazing ? "glazing" : "diffuse";
    e["reflectance"] = {m.reflectance.r, m.reflectance.g, m.reflectance.b};
    if (m.glazing) e["transmittance"] = m.transmittance;
    e["source"] = m.source;
    e["elements"] = m.elements;
    std::vector<std::string> defaults;
    if (m.colour_defaulted)
      defaults.push_back("colour (grey " + format_number(kDefaultImportGrey) + ")");
    if (m.transmittance_defaulted)
      defaults.push_back("transmittance (" + format_number(kDefaultGlazingTransmittance) + ")");
    e["defaults"] = defaults;
    materials.push_back(e);
  }
  j["materials"] = materials;
  nlohmann::ordered_json spaces = nlohmann::ordered_json::array();
  for (const RoomOutline& r : im.rooms) {
    spaces.push_back({{"name", r.name},
                      {"storey", r.storey},
                      {"line", r.defined_at.line},
                      {"floor_height", r.floor_height},
                      {"height", r.height},
                      {"floor_area_m2", area_of(r)}});
  }
  j["spaces"] = spaces;
  j["storeys"] = im.storeys;
  j["not_geometry"] = im.not_geometry;
  for (const auto& [key, list] :
       {std::pair{"not_imported", &im.not_imported},
        std::pair{"without_material", &im.without_material}, std::pair{"notes", &im.notes}}) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const ImportNote& n : *list) a.push_back(note_json(n));
    j[key] = a;
  }
  return j.dump(2) + "\n";
}

std::string import_report_text(const IfcImport& im) {
  std::string s;
  auto line = [&](const std::string& t) { s += t + "\n"; };
  line(im.file + ": " + im.schema + ", length unit " + im.length_unit);
  std::vector<std::string> counts;
  for (const auto& [cls, n] : im.imported) counts.push_back(std::to_string(n) + " " + cls);
  line("imported: " + join(counts) + " (" + std::to_string(im.model.polygons.size()) +
       " polygons; " + std::to_string(im.openings) + " openings cut)");
  line("materials: " + std::to_string(im.materials.size()));
  for (const ImportedMaterial& m : im.materials) {
    std::string t = "  " + quote(m.name) + ": ";
    if (m.glazing) {
      t += "glazing, transmittance " + format_number(m.transmittance) +
           (m.transmittance_defaulted ? " (default: the file gives no VisibleLightTransmittance)"
                                      : "");
    } else {
      t += "reflectance [" + format_number(m.reflectance.r, 4) + ", " +
           format_number(m.reflectance.g, 4) + ", " + format_number(m.reflectance.b, 4) + "]" +
           (m.colour_defaulted ? " (default grey: no colour in the file)" : "");
    }
    line(t + "; " + m.source + "; " + std::to_string(m.elements) + " elements");
  }
  line("windows: " + std::to_string(im.windows) + " (" + std::to_string(im.glazing_polygons) +
       " glazing polygons)");
  line("spaces (rooms): " + std::to_string(im.rooms.size()) + " on " +
       std::to_string(im.storeys.size()) + " storeys");
  for (const RoomOutline& r : im.rooms) {
    line("  " + quote(r.name) + (r.storey.empty() ? "" : " on " + quote(r.storey)) + ": " +
         format_number(area_of(r), 4) + " m², floor at " + format_number(r.floor_height, 4) +
         " m, " + format_number(r.height, 4) + " m high");
  }
  std::string site = "site: ";
  site += im.latitude ? "latitude " + format_number(*im.latitude, 8) : "no latitude";
  site += im.longitude ? ", longitude " + format_number(*im.longitude, 8) : ", no longitude";
  site += im.elevation ? ", elevation " + format_number(*im.elevation, 6) + " m" : ", no elevation";
  line(site);
  line("north: [" + format_number(im.north.x, 6) + ", " + format_number(im.north.y, 6) + ", 0] (" +
       im.north_from + ")");
  std::vector<std::string> skipped;
  for (const auto& [cls, n] : im.not_geometry) skipped.push_back(std::to_string(n) + " " + cls);
  if (!skipped.empty()) line("not geometry (left out): " + join(skipped));
  for (const auto& [title, list] :
       {std::pair{"not imported", &im.not_imported},
        std::pair{"without material", &im.without_material}, std::pair{"notes", &im.notes}}) {
    if (list->empty()) continue;
    line(std::string(title) + ": " + std::to_string(list->size()));
    for (const ImportNote& n : *list) {
      line("  " + (n.entity_id ? entity_ref(n.entity_id) + " " : std::string()) + n.ifc_class +
           (n.ifc_class.empty() ? "" : ": ") + n.what);
    }
  }
  return s;
}

std::vector<std::filesystem::path> write_imported_scene(const IfcImport& im,
                                                        const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(FileLoc{dir.string()}, "cannot create the folder: " + ec.message());
  const std::filesystem::path obj = dir / "model.obj", mtl = dir / "model.mtl",
                              scene = dir / "scene.json";
  write_file_atomically(mtl, [&](std::ostream& out) {
    out << "# from " << im.file << " by ca-import-ifc: Kd is the linear reflectance\n";
    for (const ImportedMaterial& m : im.materials) {
      out << "newmtl " << m.name << "\nKd " << shortest(m.reflectance.r) << " "
          << shortest(m.reflectance.g) << " " << shortest(m.reflectance.b) << "\n";
    }
  });
  write_file_atomically(obj, [&](std::ostream& out) {
    const ObjModel& model = im.model;
    out << "# from " << im.file << " by ca-import-ifc: metres, z up\nmtllib model.mtl\n";
    for (const Vec3& p : model.positions)
      out << "v " << shortest(p.x) << " " << shortest(p.y) << " " << shortest(p.z) << "\n";
    std::uint32_t current = ~0u;
    for (const ObjPolygon& p : model.polygons) {
      if (p.material != current) {
        current = p.material;
        out << "usemtl " << model.materials[current] << "\n";
      }
      out << "f";
      for (std::uint32_t k = 0; k < p.count; ++k)
        out << " " << model.polygon_vertices[p.first + k] + 1;
      out << "\n";
    }
  });
  nlohmann::ordered_json j;
  j["geometry"] = "model.obj";
  j["up"] = "z";
  j["north"] = {im.north.x, im.north.y, 0.0};
  nlohmann::ordered_json site = nlohmann::ordered_json::object();
  if (im.latitude) site["latitude"] = *im.latitude;
  if (im.longitude) {
    site["longitude"] = *im.longitude;
    // IFC has no time zone; the nearest whole hour to the longitude (edit for the real one).
    site["timezone"] = std::round(*im.longitude / 15.0);
  }
  if (im.elevation) site["elevation"] = *im.elevation;
  if (!site.empty()) j["site"] = site;
  nlohmann::ordered_json materials = nlohmann::ordered_json::object();
  for (const ImportedMaterial& m : im.materials)
    if (m.glazing) materials[m.name] = {{"kind", "glazing"}, {"transmittance", m.transmittance}};
  if (!materials.empty()) j["materials"] = materials;
  nlohmann::ordered_json rooms = nlohmann::ordered_json::array();
  for (const RoomOutline& r : im.rooms) {
    nlohmann::ordered_json footprint = nlohmann::ordered_json::array();
    for (const Vec2& p : r.footprint) footprint.push_back({p.x, p.y});
    nlohmann::ordered_json room;
    room["name"] = r.name;
    if (!r.storey.empty()) room["storey"] = r.storey;
    room["footprint"] = footprint;
    room["floor_height"] = r.floor_height;
    room["height"] = r.height;
    rooms.push_back(room);
  }
  if (!rooms.empty()) j["rooms"] = rooms;
  write_file_atomically(scene, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  return {scene, obj, mtl};
}

}  // namespace ca
