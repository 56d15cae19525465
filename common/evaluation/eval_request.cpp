#include "common/evaluation/eval_request.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/base/error.h"
#include "common/colour/colour.h"
#include "common/light/cie_sky.h"
#include "common/light/sun.h"

namespace ca {

namespace {

std::pair<std::string, std::string> split_assignment(const std::string& text, const char* flag) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError(std::string(flag) + ": expected NAME=VALUE, got \"" + text + "\"");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

double parse_number(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw InputError(what + ": \"" + text + "\" is not a number");
  }
}

void require_unit(double v, const std::string& what) {
  if (v < 0 || v > 1) {
    std::ostringstream s;
    s << what << ": " << v << " is outside [0, 1]";
    throw InputError(s.str());
  }
}

}  // namespace

void EvalRequest::add_flags(CLI::App& app) {
  app.add_option("--material", materials,
                 "NAME=#rrggbb (sRGB) or NAME=r,g,b (linear reflectance); repeatable");
  app.add_option("--transmittance", transmittances, "NAME=t glazing transmittance; repeatable");
  app.add_option("--emitter", emitters, "NAME=SCALE dims or boosts an emitter; repeatable");
  app.add_option("--ground-reflectance", ground_reflectance, "ground reflectance 0..1");
  app.add_option("--sky", sky, "CIE standard general sky type 1..15")->capture_default_str();
  app.add_option("--sun", sun, "sun position ALT,AZ in degrees (azimuth from north to east)");
  app.add_option("--date", date, "local date YYYY-MM-DD at the scene's site");
  app.add_option("--time", time, "local time HH:MM[:SS] at the scene's site");
  app.add_flag("--no-sun", no_sun, "no direct sun and no sun share in the ground light");
  app.add_option("--diffuse-illuminance", diffuse_illuminance,
                 "diffuse horizontal illuminance of the sky, lx")
      ->capture_default_str();
  app.add_option("--sun-illuminance", sun_illuminance,
                 "direct normal illuminance of the sun, lx (default: clear-sky model)");
  app.add_flag("--no-tail", no_tail, "switch off the geometric tail closure (for measurement)");
}

void EvalOutputs::add_flags(CLI::App& app) {
  app.add_option("file", file, "precomputed .h5 file")->required();
  app.add_option("--out", patch_csv, "write per-patch results (CSV)");
  app.add_option("--sensors", sensor_csv, "write per-sensor illuminance (CSV)");
}

void GridRequest::add_flags(CLI::App& app) {
  app.add_option("--grids", csv,
                 "write per grid mean/min/max illuminance, U0, the share at the target and, "
                 "under CIE sky 1 without sun, the daylight factor (CSV)");
  app.add_option("--grid-target", target_lx, "target illuminance of the grids, lx")
      ->capture_default_str();
}

void GridRequest::check() const {
  if (!(target_lx > 0) || !std::isfinite(target_lx))
    throw InputError("--grid-target: must be a positive illuminance in lx");
}

MaterialState EvalRequest::material_state(const Model& model) const {
  MaterialState s = MaterialState::defaults(model);
  for (const std::string& text : materials) {
    const auto [name, value] = split_assignment(text, "--material");
    const std::uint32_t m = find_material(model, name, "--material");
    Rgb rho;
    if (value.find(',') != std::string::npos) {
      std::stringstream parts(value);
      std::string part;
      std::vector<double> v;
      while (std::getline(parts, part, ',')) v.push_back(parse_number(part, "--material " + name));
      if (v.size() != 3)
        throw InputError("--material " + name + ": expected r,g,b, got \"" + value + "\"");
      rho = Rgb(v[0], v[1], v[2]);
    } else {
      try {
        rho = parse_hex_colour(value);
      } catch (const InputError& e) {
        throw InputError("--material " + name + ": " + e.what());
      }
    }
    for (int c = 0; c < 3; ++c) require_unit(rho[c], "--material " + name);
    if (model.materials[m].kind == MaterialKind::Glazing)
      throw InputError("--material " + name + ": is a glazing; use --transmittance");
    s.reflectance[m] = rho;
  }
  for (const std::string& text : transmittances) {
    const auto [name, value] = split_assignment(text, "--transmittance");
    const std::uint32_t m = find_material(model, name, "--transmittance");
    if (model.materials[m].kind != MaterialKind::Glazing)
      throw InputError("--transmittance " + name + ": is not a glazing material");
    const double t = parse_number(value, "--transmittance " + name);
    require_unit(t, "--transmittance " + name);
    s.transmittance[m] = t;
  }
  for (const std::string& text : emitters) {
    const auto [name, value] = split_assignment(text, "--emitter");
    const std::uint32_t m = find_material(model, name, "--emitter");
    if (model.materials[m].kind != MaterialKind::Emitter)
      throw InputError("--emitter " + name + ": is not an emitter");
    const double scale = parse_number(value, "--emitter " + name);
    if (scale < 0) throw InputError("--emitter " + name + ": the scale must be ≥ 0");
    s.emitter_scale[m] = scale;
  }
  if (ground_reflectance) {
    require_unit(*ground_reflectance, "--ground-reflectance");
    s.ground_reflectance = *ground_reflectance;
  }
  check_fixed_materials(model, s);
  return s;
}

LightChoice EvalRequest::light_choice(const Model& model) const {
  LightChoice l;
  cie_sky_type(sky);  // validates the number
  l.sky_type = sky;
  l.site = model.site;
  if (sun && (date || time)) throw InputError("--sun and --date/--time exclude each other");
  if (date.has_value() != time.has_value() && !sun)
    throw InputError(date ? "--date needs --time" : "--time needs --date");
  if (sun) l.sun_position = parse_altitude_azimuth(*sun, "--sun");
  if (date) l.date = parse_date(*date);
  if (time) l.time = parse_time(*time);
  l.sun = !no_sun;
  if (!(diffuse_illuminance > 0) || !std::isfinite(diffuse_illuminance))
    throw InputError("--diffuse-illuminance: must be a positive illuminance in lx");
  l.diffuse_lx = diffuse_illuminance;
  if (sun_illuminance) {
    if (*sun_illuminance < 0 || !std::isfinite(*sun_illuminance))
      throw InputError("--sun-illuminance: must be ≥ 0 lx");
    l.sun_normal_lx = *sun_illuminance;
  }
  return l;
}

Daylight EvalRequest::daylight(const Model& model) const { return light_choice(model).daylight(); }

std::string describe(const Daylight& d) {
  const AltitudeAzimuth aa = altitude_azimuth(d.sun_direction);
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "CIE sky %d, sun at altitude %.2f° azimuth %.2f°%s, %.0f lx diffuse", d.sky_type,
                aa.altitude_deg, aa.azimuth_deg, d.sun ? "" : " (off)", d.diffuse_horizontal_lx);
  return buf;
}

}  // namespace ca
