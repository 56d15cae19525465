#include "viewer/projector_radiometry_request.h"

#include <stb/stb_image.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>
#include <sstream>

#include "common/base/error.h"
#include "common/base/flag_values.h"
#include "common/base/messages.h"
#include "common/file/atomic_write.h"
#include "common/file/json_reader.h"
#include "viewer/headless.h"
#include "viewer/projector.h"

namespace ca {

void RadiometryRequest::add_flags(CLI::App& app) {
  app.add_option("--patterns", patterns_dir,
                 "write the radiometric calibration's patterns (NN.png) into this folder");
  app.add_option("--resolution", resolution, "the projector's WxH, with --patterns");
  app.add_option("--radiometry", model,
                 "radiometric calibration: the precomputed model (.h5) of the room, for the "
                 "projector's illuminance per pixel");
  app.add_option("--calibration", calibration, "with --radiometry: the projector's calibration");
  app.add_option("--captures", captures_dir,
                 "with --radiometry: the camera's pictures of the patterns, NN.png as written");
  app.add_option("--card", card,
                 "with --radiometry: X0,Y0,X1,Y1, projector pixels inside the reference card");
  app.add_option("--card-reflectance", card_reflectance, "the card's linear reflectance R,G,B")
      ->capture_default_str();
  app.add_option("--camera-gamma", camera_gamma,
                 "the camera's response, light = value^gamma (1 for linear RAW)")
      ->capture_default_str();
  app.add_option("--surface-out", surface_out, "with --radiometry: the reflectance PNG to write");
  app.add_option("--response-out", response_out,
                 "with --radiometry: the response table JSON to write");
}

namespace {

std::string pattern_name(int index) {
  char name[16];
  std::snprintf(name, sizeof name, "%02d.png", index);
  return name;
}

std::vector<double> numbers(const std::string& text, std::size_t count, const std::string& flag) {
  std::vector<double> v;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(flag + ": \"" + text + "\" is not " + std::to_string(count) +
                       " numbers separated by commas");
    }
  }
  if (v.size() != count)
    throw InputError(flag + ": \"" + text + "\" is not " + std::to_string(count) +
                     " numbers separated by commas");
  return v;
}

Capture read_capture(const std::filesystem::path& path, double gamma) {
  int w = 0, h = 0, channels = 0;
  const std::unique_ptr<stbi_us, void (*)(void*)> pixels(
      stbi_load_16(path.string().c_str(), &w, &h, &channels, 3), stbi_image_free);
  if (!pixels)
    throw InputError(FileLoc{path.string()},
                     std::string("cannot read the camera picture: ") + stbi_failure_reason());
  std::vector<Rgb> values(std::size_t(w) * h);
  for (std::size_t i = 0; i < values.size(); ++i)
    for (int c = 0; c < 3; ++c) values[i][c] = pixels.get()[3 * i + c] / 65535.0;
  return linearise(w, h, values, ProjectorResponse::gamma(gamma));
}

ReferenceCard card_of(const RadiometryRequest& r) {
  if (r.card.empty())
    throw InputError("--radiometry needs --card X0,Y0,X1,Y1 (the reference card)");
  const std::vector<double> c = numbers(r.card, 4, "--card");
  ReferenceCard card;
  card.x0 = int(c[0]);
  card.y0 = int(c[1]);
  card.x1 = int(c[2]);
  card.y1 = int(c[3]);
  if (card.x1 < card.x0 || card.y1 < card.y0)
    throw InputError("--card: X1,Y1 must not be left of or above X0,Y0");
  const std::vector<double> rho = numbers(r.card_reflectance, 3, "--card-reflectance");
  for (double v : rho)
    if (!(v > 0 && v <= 1)) throw InputError("--card-reflectance: each channel must be in (0, 1]");
  card.reflectance = Rgb(rho[0], rho[1], rho[2]);
  return card;
}

}  // namespace

void write_radiometric_patterns(const RadiometryRequest& request, std::ostream* log) {
  if (request.resolution.empty()) throw InputError("--patterns needs --resolution WxH");
  int w = 0, h = 0;
  parse_size(request.resolution, &w, &h);
  const RadiometricPatterns p(w, h, kRadiometryLevels);
  const std::filesystem::path dir(request.patterns_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("--patterns: cannot make " + dir.string() + ": " + ec.message());
  for (int i = 0; i < p.count(); ++i) write_png(p.image(i), (dir / pattern_name(i)).string());
  if (log)
    *log << "wrote " << p.count() << " patterns to " << dir.string() << ": 00 dark (switch the "
         << "projector off for its picture), 01-" << pattern_name(int(p.levels.size())).substr(0, 2)
         << " grey levels, then Gray-code stripes and their inverses\n";
}

RadiometryResult run_radiometry(const RadiometryRequest& request, std::ostream* log) {
  if (request.calibration.empty()) throw InputError("--radiometry needs --calibration CAL.json");
  if (request.captures_dir.empty()) throw InputError("--radiometry needs --captures DIR");
  if (request.surface_out.empty() && request.response_out.empty())
    throw InputError("--radiometry needs --surface-out and/or --response-out");
  if (!(request.camera_gamma > 0)) throw InputError("--camera-gamma must be above 0");
  const ReferenceCard card = card_of(request);
  const ProjectorCalibration calibration = load_projector_calibration(request.calibration);
  const int w = calibration.intrinsics.width, h = calibration.intrinsics.height;
  const RadiometricPatterns p(w, h, kRadiometryLevels);
  std::vector<Capture> captures;
  for (int i = 0; i < p.count(); ++i) {
    const std::filesystem::path path =
        std::filesystem::path(request.captures_dir) / pattern_name(i);
    if (!std::filesystem::exists(path))
      throw InputError(FileLoc{path.string()}, "missing: the camera's picture of pattern " +
                                                   std::to_string(i) + " (" +
                                                   std::to_string(p.count()) + " are needed)");
    captures.push_back(read_capture(path, request.camera_gamma));
  }
  HeadlessView headless(request.model);
  headless.evaluate(EvalRequest{});
  const ProjectorView view(headless.tables(), calibration, headless.renderer());
  std::vector<float> e(std::size_t(w) * h);
  for (std::size_t i = 0; i < e.size(); ++i) e[i] = float(view.full_white_lx(i));
  const RadiometryResult r = calibrate_radiometry(p, captures, e, card);
  if (!request.surface_out.empty()) {
    const std::filesystem::path out(request.surface_out);
    write_atomically(out, [&](const std::filesystem::path& temp) {
      write_png(r.surface_image(), temp.string());
    });
  }
  if (!request.response_out.empty()) {
    Json rows = Json::array();
    for (std::size_t k = 0; k < r.levels.size(); ++k)
      rows.push_back({r.levels[k], r.light[0][k], r.light[1][k], r.light[2][k]});
    const Json j = {{"response_table", rows}};
    write_file_atomically(request.response_out, [&](std::ostream& os) { os << j.dump(1) << "\n"; });
  }
  if (log)
    *log << "radiometric calibration: " << format_number(r.seen_fraction * 100, 3)
         << " % of the projector's pixels seen by the camera (the rest filled from their "
            "neighbours); response at input 0.5: "
         << format_number(r.light[0][6], 3) << ", " << format_number(r.light[1][6], 3) << ", "
         << format_number(r.light[2][6], 3) << " of full\n";
  return r;
}

}  // namespace ca
