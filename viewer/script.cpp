#include "viewer/script.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <sstream>

#include "common/base/error.h"
#include "common/base/flag_values.h"
#include "common/colour/colour.h"
#include "common/file/json_reader.h"
#include "common/file/text_file.h"
#include "viewer/screenshot_request.h"

namespace ca {

std::vector<std::string> split_script_line(const std::string& line, const FileLoc& loc) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < line.size()) {
    if (std::isspace(static_cast<unsigned char>(line[i]))) {
      ++i;
    } else if (line[i] == '#' &&
               (i + 1 == line.size() || !std::isxdigit(static_cast<unsigned char>(line[i + 1])))) {
      break;  // a comment; "#ff8800" is a colour
    } else if (line[i] == '"') {
      const std::size_t end = line.find('"', i + 1);
      if (end == std::string::npos) throw InputError(loc, "unterminated \"quoted\" word");
      words.push_back(line.substr(i + 1, end - i - 1));
      i = end + 1;
    } else {
      std::size_t end = i;
      while (end < line.size() && !std::isspace(static_cast<unsigned char>(line[end]))) ++end;
      words.push_back(line.substr(i, end - i));
      i = end;
    }
  }
  return words;
}

namespace {

std::string read_script(const std::string& path) {
  std::string reason;
  std::optional<std::string> text = read_text_file(path, &reason);
  if (!text) throw InputError(path + ": cannot read the script (" + reason + ")");
  return std::move(*text);
}

double number(const std::string& text, const FileLoc& loc, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw InputError(loc, what + ": \"" + text + "\" is not a number");
}

std::vector<double> numbers(const std::string& text, std::size_t count, const FileLoc& loc,
                            const std::string& what) {
  std::vector<double> v;
  std::stringstream parts(text);
  for (std::string part; std::getline(parts, part, ',');) v.push_back(number(part, loc, what));
  if (v.size() != count)
    throw InputError(loc, what + ": expected " + std::to_string(count) +
                              " comma-separated numbers, got \"" + text + "\"");
  return v;
}

Vec3 point(const std::string& text, const FileLoc& loc, const std::string& what) {
  const auto v = numbers(text, 3, loc, what);
  return {v[0], v[1], v[2]};
}

// "#rrggbb" (sRGB) or "r,g,b" (linear), as in --material.
Rgb colour(const std::string& text, const FileLoc& loc) {
  if (text.find(',') != std::string::npos) {
    const auto v = numbers(text, 3, loc, "colour");
    return {v[0], v[1], v[2]};
  }
  return parse_hex_colour(text, loc);
}

// Whole-number arguments: a room, a sky type.
double whole_number(const std::string& text, const FileLoc& loc, const std::string& what) {
  const double v = number(text, loc, what);
  if (v != std::floor(v)) throw InputError(loc, what + ": \"" + text + "\" is not a whole number");
  return v;
}

// "key=value" options after the positional arguments.
std::map<std::string, std::string> options(const std::vector<std::string>& w, std::size_t first,
                                           const FileLoc& loc,
                                           std::initializer_list<std::string_view> known) {
  std::map<std::string, std::string> out;
  for (std::size_t i = first; i < w.size(); ++i) {
    const std::size_t eq = w[i].find('=');
    const std::string key = w[i].substr(0, eq);
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw InputError(loc, w[0] + ": unknown option " + quote(w[i]));
    out[key] = eq == std::string::npos ? "" : w[i].substr(eq + 1);
  }
  return out;
}

// The colour-card's PNG: a second word that is not an option.
bool card_has_png(const std::vector<std::string>& w) {
  return w.size() > 2 && w[2].find('=') == std::string::npos && w[2] != "landscape";
}

using Words = std::vector<std::string>;

// The checks of parse_script_line, one per kind of arguments; what needs the model or the
// files is left to the command.
void no_check(const Words&, const FileLoc&) {}
void check_colour_2(const Words& w, const FileLoc& loc) { colour(w[2], loc); }
void check_colour_1(const Words& w, const FileLoc& loc) { colour(w[1], loc); }
void check_number_1(const Words& w, const FileLoc& loc) { number(w[1], loc, w[0]); }
void check_number_2(const Words& w, const FileLoc& loc) { number(w[2], loc, w[0]); }
void check_numbers(const Words& w, const FileLoc& loc) {
  for (std::size_t i = 1; i < w.size(); ++i) number(w[i], loc, w[0]);
}
void check_lab(const Words& w, const FileLoc& loc) {
  const auto v = numbers(w[2], 3, loc, "lab");
  if (!lab_to_reflectance(Lab{v[0], v[1], v[2]}))
    throw InputError(loc, "lab: " + w[2] + " lies outside the sRGB gamut");
}
void check_lrv(const Words& w, const FileLoc& loc) {
  const double v = number(w[2], loc, "lrv");
  if (v < 0 || v > 100) throw InputError(loc, "lrv: an LRV is 0..100, got " + w[2]);
}
void check_sky(const Words& w, const FileLoc& loc) {
  const double type = whole_number(w[1], loc, "sky");
  if (type < 1 || type > 15) throw InputError(loc, "sky: a CIE sky type is 1..15");
}
void check_sun(const Words& w, const FileLoc&) {
  if (w[1] != "on" && w[1] != "off") parse_altitude_azimuth(w[1], "sun");
}
void check_date(const Words& w, const FileLoc&) { parse_date(w[1]); }
void check_time(const Words& w, const FileLoc&) { parse_time(w[1]); }
void check_site(const Words& w, const FileLoc& loc) {
  const auto v = numbers(w[1], 3, loc, "site");
  if (std::abs(v[0]) > 90 || std::abs(v[1]) > 180 || v[2] < -12 || v[2] > 14)
    throw InputError(loc, "site: latitude −90..90, longitude −180..180, time zone −12..14");
}
void check_sun_illuminance(const Words& w, const FileLoc& loc) {
  if (w[1] != "auto") number(w[1], loc, w[0]);
}
void check_view(const Words& w, const FileLoc&) { parse_view_kind(w[1]); }
void check_unfold(const Words& w, const FileLoc& loc) {
  if (w.size() > 1 && whole_number(w[1], loc, "unfold") < 1)
    throw InputError(loc, "unfold: rooms are numbered from 1");
}
void check_grids(const Words& w, const FileLoc& loc) {
  if (w.size() > 1 && w[1] != "on" && w[1] != "off") throw InputError(loc, "grids: on or off");
}
void check_camera(const Words& w, const FileLoc& loc) {
  if (glm::length(point(w[1], loc, "camera eye") - point(w[2], loc, "camera target")) < 1e-9)
    throw InputError(loc, "camera: the eye and the target are the same point");
}
void check_exposure(const Words& w, const FileLoc&) { ExposureSetting::parse(w[1]); }
void check_display(const Words& w, const FileLoc&) { parse_display_mode(w[1]); }
void check_false_colour(const Words& w, const FileLoc&) { parse_display_quantity(w[1]); }
void check_shading(const Words& w, const FileLoc& loc) {
  if (w[1] != "smooth" && w[1] != "flat") throw InputError(loc, "shading: smooth or flat");
}
void check_pixel(const Words& w, const FileLoc& loc) {
  if (number(w[1], loc, w[0]) < 0 || number(w[2], loc, w[0]) < 0)
    throw InputError(loc, w[0] + ": pixel " + w[1] + "," + w[2] + " lies outside the view");
}
void check_size(const Words& w, const FileLoc& loc) {
  int width = 0, height = 0;
  parse_size(w[1], &width, &height);
  if (width < 16 || height < 16) throw InputError(loc, "size: at least 16x16");
}
void check_projector(const Words& w, const FileLoc& loc) {
  const auto o = options(w, 3, loc, {"mask", "preview", "surface", "ambient", "scale"});
  if (o.count("ambient")) number(o.at("ambient"), loc, "ambient");
  if (o.count("scale") && o.at("scale") != "fit") number(o.at("scale"), loc, "scale");
}
void check_colour_card(const Words& w, const FileLoc& loc) {
  const auto o = options(w, card_has_png(w) ? 3 : 2, loc, {"room", "landscape", "icc"});
  if (o.count("room") && whole_number(o.at("room"), loc, "room") < 1)
    throw InputError(loc, "colour-card: rooms are numbered from 1");
}

struct Usage {
  const char* name;
  std::size_t min_args, max_args;
  const char* arguments;
  void (*check)(const Words& words, const FileLoc& loc);
  bool files = false;  // names a file to read or write
};

const Usage kCommands[] = {
    {"material", 2, 2, "NAME #rrggbb|r,g,b", check_colour_2},
    {"lab", 2, 2, "NAME L,a,b", check_lab},
    {"lrv", 2, 2, "NAME VALUE (0..100, keeps the hue)", check_lrv},
    {"transmittance", 2, 2, "NAME T", check_number_2},
    {"emitter", 2, 2, "NAME SCALE", check_number_2},
    {"ground", 1, 1, "REFLECTANCE", check_number_1},
    {"sky", 1, 1, "1..15", check_sky},
    {"sun", 1, 1, "ALT,AZ | on | off", check_sun},
    {"date", 1, 1, "YYYY-MM-DD", check_date},
    {"time", 1, 1, "HH:MM[:SS]", check_time},
    {"site", 1, 1, "LAT,LON,TZ", check_site},
    {"diffuse", 1, 1, "LX", check_number_1},
    {"sun-illuminance", 1, 1, "LX | auto", check_sun_illuminance},
    {"view", 1, 1, "perspective|elevation-north|elevation-east|elevation-south|elevation-west|plan",
     check_view},
    {"unfold", 0, 1, "[ROOM NUMBER]", check_unfold},
    {"rooms", 0, 0, "", no_check},
    {"grids", 0, 1, "[on|off] (the grids' false-colour planes; prints their numbers)", check_grids},
    {"grid-target", 1, 1, "LX", check_number_1},
    {"camera", 2, 2, "EYE_X,Y,Z TARGET_X,Y,Z", check_camera},
    {"orbit", 2, 2, "YAW PITCH (degrees)", check_numbers},
    {"look", 2, 2, "YAW PITCH (degrees)", check_numbers},
    {"dolly", 1, 1, "FACTOR", check_numbers},
    {"walk", 3, 3, "FORWARD RIGHT UP (m)", check_numbers},
    {"frame-all", 0, 0, "", no_check},
    {"viewpoint-save", 1, 1, "NAME", no_check},
    {"viewpoint", 1, 1, "NAME", no_check},
    {"exposure", 1, 1, "EV | auto | p95", check_exposure},
    {"display", 1, 1, "perceived|photographic", check_display},
    {"false-colour", 1, 1, "colour|luminance|illuminance", check_false_colour},
    {"shading", 1, 1, "smooth|flat", check_shading},
    {"select", 2, 2, "X Y (pixel)", check_pixel},
    {"select-material", 1, 1, "NAME", no_check},
    {"colour", 1, 1, "#rrggbb|r,g,b (the selected material)", check_colour_1},
    {"readout", 2, 2, "X Y (pixel)", check_pixel},
    {"undo", 0, 0, "", no_check},
    {"redo", 0, 0, "", no_check},
    {"variant-save", 1, 1, "PATH", no_check, true},
    {"variant-load", 1, 1, "PATH", no_check, true},
    {"compare", 1, 1, "PATH | off", no_check, true},
    {"size", 1, 1, "WxH", check_size},
    {"screenshot", 1, 1, "PATH.png", no_check, true},
    {"window-screenshot", 1, 1, "PATH.png", no_check, true},
    {"projector", 2, 8,
     "CALIBRATION.json OUT.png [mask=PNG] [preview=PNG] [surface=JSON|PNG] [ambient=LX] [scale=S]",
     check_projector, true},
    {"colour-card", 1, 5, "CARD.pdf [CARD.png] [room=N] [landscape] [icc=PROFILE]",
     check_colour_card, true},
    {"wait-loaded", 0, 0, "", no_check},
    {"print", 0, 100, "TEXT", no_check},
    {"quit", 0, 0, "", no_check},
};

std::string command_list() {
  std::string s;
  for (const Usage& u : kCommands) s += (s.empty() ? "" : ", ") + std::string(u.name);
  return s;
}

// Errors of the parsers the commands share ("--size: ...") carry the line in front.
template <class F>
void at_line(const FileLoc& loc, F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind(loc.str() + ":", 0) == 0) throw;
    throw InputError(loc, what);
  }
}

}  // namespace

std::optional<ScriptCommand> parse_script_line(const std::string& line, const FileLoc& loc) {
  ScriptCommand c{split_script_line(line, loc), loc};
  if (c.words.empty()) return std::nullopt;
  const std::string& cmd = c.words[0];
  const Usage* usage = nullptr;
  for (const Usage& u : kCommands)
    if (cmd == u.name) usage = &u;
  if (!usage) {
    std::vector<std::string> names;
    for (const Usage& u : kCommands) names.push_back(u.name);
    throw InputError(loc, "unknown command " + quote(cmd) + did_you_mean(cmd, names) +
                              "; commands: " + command_list());
  }
  const std::size_t args = c.words.size() - 1;
  if (args < usage->min_args || args > usage->max_args)
    throw InputError(loc,
                     cmd + ": expected " +
                         (usage->arguments[0] ? std::string(usage->arguments) : "no arguments"));
  at_line(loc, [&] { usage->check(c.words, loc); });
  c.uses_files = usage->files;
  return c;
}

std::vector<ScriptCommand> parse_script(std::string_view text, const std::string& path) {
  std::vector<ScriptCommand> commands;
  int line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++line_number;
    if (auto c = parse_script_line(std::string(text.substr(start, end - start)),
                                   FileLoc{path, line_number}))
      commands.push_back(std::move(*c));
    start = end + 1;
  }
  return commands;
}

ScriptRunner::ScriptRunner(const std::string& path, ViewerSession& session, ScriptHost& host,
                           std::ostream& out)
    : ScriptRunner(parse_script(read_script(path), path), session, host, out) {}

ScriptRunner::ScriptRunner(std::vector<ScriptCommand> commands, ViewerSession& session,
                           ScriptHost& host, std::ostream& out)
    : commands_(std::move(commands)), session_(session), host_(host), out_(out) {}

bool ScriptRunner::step() {
  if (done()) return false;
  run(commands_[next_++]);
  return !done();
}

void ScriptRunner::run_line(const std::string& line, const FileLoc& loc) {
  if (const auto c = parse_script_line(line, loc)) run(*c);
}

void ScriptRunner::image_size(int* width, int* height) const {
  if (width_ > 0) {
    *width = width_;
    *height = height_;
  } else {
    host_.view_size(width, height);
  }
}

void ScriptRunner::run_projector(const std::vector<std::string>& w, const FileLoc& loc) {
  const auto o = options(w, 3, loc, {"mask", "preview", "surface", "ambient", "scale"});
  ProjectorSettings settings;
  settings.shading = session_.view().render.shading;
  settings.exposure = session_.view().render.exposure;
  settings.display = session_.view().render.display;
  if (o.count("ambient")) settings.ambient_lx = number(o.at("ambient"), loc, "ambient");
  if (o.count("scale") && o.at("scale") != "fit")
    settings.scale = number(o.at("scale"), loc, "scale");
  const ProjectorFrame f =
      session_.projector_frame(w[1], o.count("surface") ? o.at("surface") : "", settings);
  write_png(f.input, w[2]);
  if (o.count("mask")) write_png(f.mask, o.at("mask"));
  if (o.count("preview")) write_png(f.preview, o.at("preview"));
  const double n = std::max<double>(1, double(f.surface_pixels));
  out_ << "projector " << w[2] << " (" << f.input.width << "x" << f.input.height << "): scale "
       << format_number(f.scale, 4) << ", " << format_number(100 * double(f.too_bright) / n, 3)
       << "% too bright, " << format_number(100 * double(f.too_dark) / n, 3) << "% too dark\n";
}

void ScriptRunner::run_colour_card(const std::vector<std::string>& w, const FileLoc& loc) {
  const std::string png = card_has_png(w) ? w[2] : "";
  const auto o = options(w, png.empty() ? 2 : 3, loc, {"room", "landscape", "icc"});
  std::optional<std::size_t> room;
  if (o.count("room")) room = static_cast<std::size_t>(number(o.at("room"), loc, "room")) - 1;
  CardOutputOptions card;
  if (o.count("landscape")) card.orientation = PageOrientation::Landscape;
  if (o.count("icc")) card.icc_profile = o.at("icc");
  int width = 0, height = 0;
  image_size(&width, &height);
  const CardOutput written = session_.colour_card(w[1], png, room, width, height, card);
  out_ << "colour-card " << w[1] << (png.empty() ? "" : " " + png) << ": " << written.pages
       << (written.pages == 1 ? " page, " : " pages, ") << written.colour_space << "\n";
}

void ScriptRunner::run(const ScriptCommand& command) {
  const std::vector<std::string>& w = command.words;
  const FileLoc& loc = command.loc;
  const std::string& cmd = w[0];
  const std::size_t args = w.size() - 1;
  ViewerSession& s = session_;
  const Model& t = s.tables();
  at_line(loc, [&] {
    auto material = [&](const std::string& name) { return find_material(t, name, cmd); };
    LightChoice light = s.design().light;
    if (cmd == "material") {
      s.set_reflectance(material(w[1]), colour(w[2], loc));
    } else if (cmd == "lab") {
      const auto v = numbers(w[2], 3, loc, "lab");
      s.set_reflectance(material(w[1]), *lab_to_reflectance(Lab{v[0], v[1], v[2]}));
    } else if (cmd == "lrv") {
      const std::uint32_t m = material(w[1]);
      const Rgb rho = with_lrv(s.design().materials.reflectance[m], number(w[2], loc, "lrv"));
      if (!in_unit_cube(rho))
        throw InputError(loc, "lrv: this hue cannot reach LRV " + w[2] + " as a reflectance");
      s.set_reflectance(m, clamp_unit(rho));
    } else if (cmd == "transmittance") {
      s.set_transmittance(material(w[1]), number(w[2], loc, cmd));
    } else if (cmd == "emitter") {
      s.set_emitter_scale(material(w[1]), number(w[2], loc, cmd));
    } else if (cmd == "ground") {
      s.set_ground_reflectance(number(w[1], loc, cmd));
    } else if (cmd == "sky") {
      const double type = number(w[1], loc, cmd);
      light.sky_type = static_cast<int>(type);
      s.set_light(light);
    } else if (cmd == "sun") {
      if (w[1] == "on" || w[1] == "off") {
        light.sun = w[1] == "on";
      } else {
        light.sun_position = parse_altitude_azimuth(w[1], "sun");
      }
      s.set_light(light);
    } else if (cmd == "date") {
      light.date = parse_date(w[1]);
      light.sun_position.reset();
      s.set_light(light);
    } else if (cmd == "time") {
      light.time = parse_time(w[1]);
      light.sun_position.reset();
      s.set_light(light);
    } else if (cmd == "site") {
      const auto v = numbers(w[1], 3, loc, cmd);
      light.site.latitude = v[0];
      light.site.longitude = v[1];
      light.site.timezone = v[2];
      light.sun_position.reset();
      s.set_light(light);
    } else if (cmd == "diffuse") {
      light.diffuse_lx = number(w[1], loc, cmd);
      s.set_light(light);
    } else if (cmd == "sun-illuminance") {
      if (w[1] == "auto")
        light.sun_normal_lx.reset();
      else
        light.sun_normal_lx = number(w[1], loc, cmd);
      s.set_light(light);
    } else if (cmd == "view") {
      s.set_view(parse_view_kind(w[1]));
    } else if (cmd == "unfold") {
      const double room = args ? number(w[1], loc, cmd) : 1;
      s.set_unfolded(static_cast<std::size_t>(room) - 1);
      out_ << "unfold: " << s.rooms()[s.view().room].name << "\n";
    } else if (cmd == "rooms") {
      for (const Room& r : s.rooms())
        out_ << r.name << ": " << r.patches.size() << " patches, height " << r.height << " m\n";
    } else if (cmd == "grids") {
      if (!s.has_grids()) throw InputError(loc, "grids: the model has no grids");
      if (w.size() == 2) s.set_grid_planes(w[1] == "on");
      for (const GridStats& g : s.grid_stats()) out_ << describe(g) << "\n";
    } else if (cmd == "grid-target") {
      s.set_grid_target(number(w[1], loc, "grid-target"));
    } else if (cmd == "camera") {
      s.set_view(ViewKind::Perspective);
      s.view().camera.eye = point(w[1], loc, "camera eye");
      s.view().camera.target = point(w[2], loc, "camera target");
    } else if (cmd == "orbit") {
      s.orbit(number(w[1], loc, cmd), number(w[2], loc, cmd));
    } else if (cmd == "look") {
      s.look(number(w[1], loc, cmd), number(w[2], loc, cmd));
    } else if (cmd == "dolly") {
      s.dolly(number(w[1], loc, cmd));
    } else if (cmd == "walk") {
      s.walk(number(w[1], loc, cmd), number(w[2], loc, cmd), number(w[3], loc, cmd));
    } else if (cmd == "frame-all") {
      s.frame_all();
    } else if (cmd == "viewpoint-save") {
      s.save_viewpoint(w[1]);
    } else if (cmd == "viewpoint") {
      s.go_to_viewpoint(w[1]);
    } else if (cmd == "exposure") {
      s.view().render.exposure = ExposureSetting::parse(w[1]);
    } else if (cmd == "display") {
      s.view().render.display = parse_display_mode(w[1]);
    } else if (cmd == "false-colour") {
      s.view().render.quantity = parse_display_quantity(w[1]);
    } else if (cmd == "shading") {
      s.view().render.shading = w[1] == "flat" ? Shading::Flat : Shading::Smooth;
    } else if (cmd == "select" || cmd == "readout") {
      int width = 0, height = 0;
      image_size(&width, &height);
      const double x = number(w[1], loc, cmd), y = number(w[2], loc, cmd);
      if (x < 0 || y < 0 || x >= width || y >= height)
        throw InputError(loc, cmd + ": pixel " + w[1] + "," + w[2] + " lies outside the " +
                                  std::to_string(width) + "x" + std::to_string(height) + " view");
      s.draw(width, height);
      const Readout r = s.pick(static_cast<int>(x), static_cast<int>(y));
      out_ << cmd << " " << w[1] << " " << w[2] << ": ";
      if (r.patch == RenderInfo::kNoPatch) {
        out_ << "nothing\n";
      } else {
        out_ << "patch " << r.patch << " material " << t.materials[r.material].name << " luminance "
             << format_number(r.luminance_cdm2, 4) << " cd/m2 illuminance "
             << format_number(r.illuminance_lx, 4) << " lx radiosity "
             << format_number(r.radiosity.r, 6) << "," << format_number(r.radiosity.g, 6) << ","
             << format_number(r.radiosity.b, 6) << " lm/m2\n";
        if (cmd == "select") s.selected = r.material;
      }
    } else if (cmd == "select-material") {
      s.selected = material(w[1]);
    } else if (cmd == "colour") {
      if (!s.selected)
        throw InputError(loc,
                         "colour: no material is selected (select X Y or select-material NAME)");
      s.set_reflectance(*s.selected, colour(w[1], loc));
    } else if (cmd == "undo") {
      if (!s.undo()) out_ << "undo: nothing to undo\n";
    } else if (cmd == "redo") {
      if (!s.redo()) out_ << "redo: nothing to redo\n";
    } else if (cmd == "variant-save") {
      s.save_variant(w[1]);
    } else if (cmd == "variant-load") {
      s.load_variant(w[1]);
    } else if (cmd == "compare") {
      s.compare_with(w[1] == "off" ? "" : w[1]);
    } else if (cmd == "size") {
      parse_size(w[1], &width_, &height_);
    } else if (cmd == "screenshot") {
      int width = 0, height = 0;
      image_size(&width, &height);
      s.draw(width, height);
      const Image image = s.image();
      write_png(image, w[1]);
      out_ << "screenshot " << w[1] << " (" << image.width << "x" << image.height << ")\n";
    } else if (cmd == "window-screenshot") {
      host_.window_screenshot(w[1]);
    } else if (cmd == "projector") {
      run_projector(w, loc);
    } else if (cmd == "colour-card") {
      run_colour_card(w, loc);
    } else if (cmd == "wait-loaded") {
      s.stream_all();
    } else if (cmd == "print") {
      for (std::size_t i = 1; i < w.size(); ++i) out_ << (i > 1 ? " " : "") << w[i];
      out_ << "\n";
    } else if (cmd == "quit") {
      quit_ = true;
    }
  });
}

}  // namespace ca
