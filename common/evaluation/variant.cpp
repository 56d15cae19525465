#include "common/evaluation/variant.h"

#include <cmath>
#include <cstdio>
#include <ostream>

#include "common/base/error.h"
#include "common/base/messages.h"
#include "common/colour/colour.h"
#include "common/file/atomic_write.h"
#include "common/file/json_reader.h"

namespace ca {

namespace {

constexpr const char* kFormat = "colored-architecture-variant";
constexpr int kVersion = 1;

std::string date_text(const LocalDate& d) {
  char text[16];
  std::snprintf(text, sizeof text, "%04d-%02d-%02d", d.year, d.month, d.day);
  return text;
}

bool same_position(const std::optional<AltitudeAzimuth>& a,
                   const std::optional<AltitudeAzimuth>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || (a->altitude_deg == b->altitude_deg && a->azimuth_deg == b->azimuth_deg);
}

void require_unit(const JsonNode& node, double v) {
  if (v < 0 || v > 1) node.fail(node.label() + " must lie in [0, 1], got " + format_number(v));
}

}  // namespace

Daylight LightChoice::daylight() const {
  cie_sky_type(sky_type);  // validates the number
  Daylight d;
  d.sky_type = sky_type;
  const AltitudeAzimuth aa = sun_altitude_azimuth();
  d.sun_direction = direction_from_altitude_azimuth(aa);
  d.sun = sun;
  if (!(diffuse_lx > 0) || !std::isfinite(diffuse_lx))
    throw InputError("diffuse illuminance: must be a positive illuminance in lx");
  d.diffuse_horizontal_lx = diffuse_lx;
  if (sun_normal_lx) {
    if (*sun_normal_lx < 0 || !std::isfinite(*sun_normal_lx))
      throw InputError("sun illuminance: must be ≥ 0 lx");
    d.sun_normal_lx = *sun_normal_lx;
  }
  d.sky_tint = daylight_rgb(6504);
  d.sun_tint = daylight_rgb(sun_cct_k(std::max(aa.altitude_deg, 0.0)));
  return d;
}

AltitudeAzimuth LightChoice::sun_altitude_azimuth() const {
  if (sun_position) return *sun_position;
  const SolarPosition p = solar_position(site, date, time);
  return {p.altitude_deg, p.azimuth_deg};
}

bool LightChoice::operator==(const LightChoice& o) const {
  return sky_type == o.sky_type && same_position(sun_position, o.sun_position) &&
         date.year == o.date.year && date.month == o.date.month && date.day == o.date.day &&
         time.hour == o.time.hour && time.minute == o.time.minute && time.second == o.time.second &&
         site.latitude == o.site.latitude && site.longitude == o.site.longitude &&
         site.timezone == o.site.timezone && site.elevation == o.site.elevation && sun == o.sun &&
         diffuse_lx == o.diffuse_lx && sun_normal_lx == o.sun_normal_lx;
}

std::uint32_t find_material(const Model& model, const std::string& name, const std::string& what) {
  for (std::uint32_t m = 0; m < model.materials.size(); ++m)
    if (model.materials[m].name == name) return m;
  std::vector<std::string> known;
  for (const ModelMaterial& m : model.materials) known.push_back(m.name);
  throw InputError(what + ": no material \"" + name + "\" in this file" +
                   did_you_mean(name, known) + " (materials: " + join(known) + ")");
}

void check_fixed_materials(const Model& model, const MaterialState& s) {
  // A fixed material was folded into coefficients by the precompute and cannot change now.
  for (std::uint32_t m = 0; m < model.materials.size(); ++m) {
    const ModelMaterial& mat = model.materials[m];
    if (mat.kind != MaterialKind::Glazing && mat.reflectance_variable < 0 &&
        !(s.reflectance[m] == mat.reflectance))
      throw InputError("material " + quote(mat.name) +
                       ": fixed (\"editable\": false) in the precompute");
    if (mat.kind == MaterialKind::Glazing && mat.transmittance_variable < 0 &&
        s.transmittance[m] != mat.transmittance)
      throw InputError("glazing " + quote(mat.name) + ": fixed in the precompute");
  }
}

std::string variant_json_text(const Model& model, const DesignState& state) {
  // Every material is written, so a variant stays the same when the scene's defaults change.
  Json materials = Json::object();
  for (std::size_t m = 0; m < model.materials.size(); ++m) {
    const ModelMaterial& mat = model.materials[m];
    Json entry = Json::object();
    if (mat.kind == MaterialKind::Glazing)
      entry["transmittance"] = state.materials.transmittance[m];
    else
      entry["rgb"] = {state.materials.reflectance[m].r, state.materials.reflectance[m].g,
                      state.materials.reflectance[m].b};
    if (mat.kind == MaterialKind::Emitter) entry["scale"] = state.materials.emitter_scale[m];
    materials[mat.name] = entry;
  }
  const LightChoice& l = state.light;
  Json light = {{"sky", l.sky_type},
                {"site",
                 {{"latitude", l.site.latitude},
                  {"longitude", l.site.longitude},
                  {"timezone", l.site.timezone},
                  {"elevation", l.site.elevation}}},
                {"sun", l.sun},
                {"diffuse_illuminance", l.diffuse_lx}};
  if (l.sun_position)
    light["sun_position"] = {{"altitude", l.sun_position->altitude_deg},
                             {"azimuth", l.sun_position->azimuth_deg}};
  else {
    light["date"] = date_text(l.date);
    light["time"] = format_time_of_day(l.time.hours());
  }
  if (l.sun_normal_lx) light["sun_illuminance"] = *l.sun_normal_lx;
  const Json root = {{"format", kFormat},
                     {"version", kVersion},
                     {"name", state.name},
                     {"materials", materials},
                     {"ground_reflectance", state.materials.ground_reflectance},
                     {"light", light}};
  return root.dump(2) + "\n";
}

void save_variant(const std::filesystem::path& path, const Model& model, const DesignState& state) {
  const std::string text = variant_json_text(model, state);
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

namespace {

DesignState read_variant(const JsonDocument& doc, const Model& model) {
  const JsonNode root = doc.root();
  root.expect_fields({"format", "version", "name", "materials", "ground_reflectance", "light"},
                     "the variant");
  const JsonNode format = root.required("format");
  if (format.string() != kFormat)
    format.fail("\"format\" must be " + quote(kFormat) + ", got " + quote(format.string()));
  const JsonNode version = root.required("version");
  if (version.number() != kVersion)
    version.fail("version " + format_number(version.number()) +
                 " is not supported (this program reads version 1)");
  DesignState s;
  s.materials = MaterialState::defaults(model);
  s.light.site = model.site;
  if (auto n = root.find("name")) s.name = n->string();
  if (auto mats = root.find("materials")) {
    for (const auto& [name, node] : mats->members()) {
      const JsonNode entry = node.owned_by("material " + quote(name));
      const std::uint32_t m =
          find_material(model, name, doc.file() + ":" + std::to_string(node.loc().line));
      const ModelMaterial& mat = model.materials[m];
      entry.expect_fields({"rgb", "hex", "transmittance", "scale"}, "material " + quote(name));
      const auto rgb = entry.find("rgb"), hex = entry.find("hex"),
                 tau = entry.find("transmittance"), scale = entry.find("scale");
      if (rgb && hex) hex->fail("give \"rgb\" or \"hex\", not both");
      if ((rgb || hex) && mat.kind == MaterialKind::Glazing)
        (rgb ? *rgb : *hex).fail("a glazing has a transmittance, not a colour");
      if (tau && mat.kind != MaterialKind::Glazing) tau->fail("only a glazing has a transmittance");
      if (scale && mat.kind != MaterialKind::Emitter) scale->fail("only an emitter has a scale");
      if (rgb) {
        const auto v = rgb->triple();
        for (double c : v) require_unit(*rgb, c);
        s.materials.reflectance[m] = Rgb(v[0], v[1], v[2]);
      }
      if (hex) s.materials.reflectance[m] = parse_hex_colour(hex->string(), hex->loc());
      if (tau) s.materials.transmittance[m] = tau->number_in(0, 1);
      if (scale) {
        const double v = scale->number();
        if (v < 0) scale->fail(scale->label() + " must be ≥ 0");
        s.materials.emitter_scale[m] = v;
      }
    }
  }
  if (auto g = root.find("ground_reflectance")) s.materials.ground_reflectance = g->number_in(0, 1);
  if (auto light = root.find("light")) {
    light->expect_fields({"sky", "date", "time", "sun_position", "site", "sun",
                          "diffuse_illuminance", "sun_illuminance"},
                         "\"light\"");
    LightChoice& l = s.light;
    if (auto n = light->find("sky")) {
      const double t = n->number_in(1, 15);
      if (t != std::floor(t)) n->fail(n->label() + " must be a CIE sky type 1..15");
      l.sky_type = static_cast<int>(t);
    }
    if (auto n = light->find("sun_position")) {
      if (light->find("date") || light->find("time"))
        n->fail("\"sun_position\" and \"date\"/\"time\" exclude each other");
      n->expect_fields({"altitude", "azimuth"}, "\"sun_position\"");
      l.sun_position = AltitudeAzimuth{n->required("altitude").number_in(-90, 90),
                                       n->required("azimuth").number()};
    }
    if (auto n = light->find("date")) {
      try {
        l.date = parse_date(n->string());
      } catch (const InputError& e) {
        n->fail(e.what());
      }
    }
    if (auto n = light->find("time")) {
      try {
        l.time = parse_time(n->string());
      } catch (const InputError& e) {
        n->fail(e.what());
      }
    }
    if (auto n = light->find("site")) {
      n->expect_fields({"latitude", "longitude", "timezone", "elevation"}, "\"site\"");
      if (auto v = n->find("latitude")) l.site.latitude = v->number_in(-90, 90);
      if (auto v = n->find("longitude")) l.site.longitude = v->number_in(-180, 180);
      if (auto v = n->find("timezone")) l.site.timezone = v->number_in(-12, 14);
      if (auto v = n->find("elevation")) l.site.elevation = v->number();
    }
    if (auto n = light->find("sun")) l.sun = n->boolean();
    if (auto n = light->find("diffuse_illuminance")) l.diffuse_lx = n->positive();
    if (auto n = light->find("sun_illuminance")) {
      const double v = n->number();
      if (v < 0) n->fail(n->label() + " must be ≥ 0 lx");
      l.sun_normal_lx = v;
    }
  }
  try {
    check_fixed_materials(model, s.materials);
  } catch (const InputError& e) {
    throw InputError(doc.file() + ": " + e.what());
  }
  return s;
}

}  // namespace

DesignState load_variant(const std::filesystem::path& path, const Model& model) {
  const JsonDocument doc(path);
  return read_variant(doc, model);
}

DesignState parse_variant(const std::string& file_name, const std::string& text,
                          const Model& model) {
  const JsonDocument doc(file_name, text);
  return read_variant(doc, model);
}

}  // namespace ca
