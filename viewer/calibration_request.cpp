#include "viewer/calibration_request.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <utility>

#include "common/base/messages.h"
#include "common/file/atomic_write.h"

namespace ca {

void CalibrateRequest::add_flags(CLI::App& app) {
  app.add_option("points", points,
                 "correspondences: {\"resolution\": [W, H], \"points\": [{\"world\": [x, y, z], "
                 "\"pixel\": [u, v]}, ...]} (docs/projector.md)");
  app.add_option("-o,--out", out, "the calibration file to write (JSON)");
  app.add_option("--flux-lm", flux_lm,
                 "the projector's full-white output, ANSI lumens (when POINTS.json has no "
                 "\"output\")");
  app.add_option("--misalignment-png", misalignment_png,
                 "also write the expected misalignment map (projector pixels: green < 0.5 px, "
                 "yellow < 1 px, red above) with the clicked points");
}

namespace {

Json pair(const glm::dvec2& v) { return Json::array({v.x, v.y}); }
Json triple(const Vec3& v) { return Json::array({v.x, v.y, v.z}); }

Json residuals_json(const CalibrationSolution& s, const CorrespondenceSet& set) {
  Json list = Json::array();
  for (std::size_t i = 0; i < set.points.size(); ++i) {
    const PointResidual& r = s.residuals[i];
    Json p = {{"point", set.points[i].index},
              {"line", set.points[i].loc.line},
              {"residual_px", pair(r.residual)},
              {"error_px", glm::length(r.residual)},
              {"depth_m", r.depth_m}};
    if (!set.points[i].name.empty()) p["name"] = set.points[i].name;
    list.push_back(std::move(p));
  }
  return list;
}

Json misalignment_json(const MisalignmentMap& m) {
  Json grid = Json::array();
  for (int row = 0; row < m.rows; ++row) {
    Json r = Json::array();
    for (int col = 0; col < m.columns; ++col)
      r.push_back(m.sigma_px[static_cast<std::size_t>(row * m.columns + col)]);
    grid.push_back(std::move(r));
  }
  Json near = Json::array();
  for (const glm::dvec2& c : m.more_points_near) near.push_back(pair(c));
  return {{"depth_m", m.depth_m},      {"median", m.median_px},
          {"p95", m.p95_px},           {"max", m.max_px},
          {"grid_columns", m.columns}, {"grid_rows", m.rows},
          {"grid", std::move(grid)},   {"more_points_near", std::move(near)}};
}

Json output_json(const CorrespondenceSet& set, const std::optional<double>& flux_lm) {
  if (set.output && flux_lm)
    throw InputError("--flux-lm: " + set.file +
                     " already gives \"output\"; give the light output in one place");
  if (set.output) return *set.output;
  if (!flux_lm)
    throw InputError(set.loc,
                     "no \"output\" (the projector's light, as in a calibration file: "
                     "{\"flux_lm\": 3000, ...}); add it or give --flux-lm");
  if (!(*flux_lm > 0))
    throw InputError("--flux-lm must be above 0, got " + format_number(*flux_lm));
  return {{"flux_lm", *flux_lm}};
}

void print_summary(const CalibrationSolution& s, const CorrespondenceSet& set,
                   const std::string& out, std::ostream& log) {
  const ProjectorCalibration& c = s.calibration;
  log << "solved " << (s.intrinsics_solved ? "intrinsics and pose" : "the pose (intrinsics held)")
      << " from " << set.points.size() << " points";
  if (s.radial_terms > 0) log << ", radial distortion k1" << (s.radial_terms > 1 ? ", k2" : "");
  log << "\n  fx " << format_number(c.intrinsics.fx, 6) << " fy "
      << format_number(c.intrinsics.fy, 6) << " cx " << format_number(c.intrinsics.cx, 6) << " cy "
      << format_number(c.intrinsics.cy, 6) << " px; position (" << format_number(c.position.x, 5)
      << ", " << format_number(c.position.y, 5) << ", " << format_number(c.position.z, 5)
      << ") m\n  reprojection RMS " << format_number(s.rms_px, 3) << " px\n  uncertainty (1σ): "
      << "position " << format_number(s.uncertainty.position_m * 100, 3) << " cm, orientation "
      << format_number(s.uncertainty.orientation_deg, 3) << " deg";
  if (s.intrinsics_solved) log << ", fx " << format_number(s.uncertainty.fx_rel * 100, 3) << " %";
  const MisalignmentMap& m = s.misalignment;
  log << "\n  expected misalignment over the image (1σ, at " << format_number(m.depth_m, 3)
      << " m): median " << format_number(m.median_px, 3) << " px, p95 "
      << format_number(m.p95_px, 3) << " px, max " << format_number(m.max_px, 3) << " px\n";
  if (!m.more_points_near.empty()) {
    log << "  above " << format_number(kMisalignmentLimitPx) << " px in "
        << m.more_points_near.size() << " of " << m.sigma_px.size()
        << " areas: click more points, spread out, near pixels";
    for (std::size_t i = 0; i < std::min<std::size_t>(5, m.more_points_near.size()); ++i)
      log << (i ? ", " : " ") << "(" << format_number(std::round(m.more_points_near[i].x)) << ", "
          << format_number(std::round(m.more_points_near[i].y)) << ")";
    log << "\n";
  }
  for (const std::string& w : s.warnings) log << "  warning: " << w << "\n";
  log << "wrote " << out << "\n";
}

}  // namespace

Json calibration_json(const CalibrationSolution& s, const CorrespondenceSet& set,
                      const Json& output) {
  const ProjectorCalibration& c = s.calibration;
  const LensDistortion& d = c.distortion;
  Json j;
  j["resolution"] = {c.intrinsics.width, c.intrinsics.height};
  j["intrinsics"] = {{"fx", c.intrinsics.fx},
                     {"fy", c.intrinsics.fy},
                     {"cx", c.intrinsics.cx},
                     {"cy", c.intrinsics.cy}};
  j["distortion"] = {d.k1, d.k2, d.p1, d.p2, d.k3};
  j["pose"] = {{"rotation", {triple(c.right), triple(c.down), triple(c.forward)}},
               {"position", triple(c.position)}};
  j["output"] = output;
  j["solved_from"] = {{"file", set.file},
                      {"points", set.points.size()},
                      {"intrinsics_solved", s.intrinsics_solved},
                      {"radial_terms", s.radial_terms},
                      {"sigma_px", s.sigma_px}};
  j["reprojection_rms_px"] = s.rms_px;
  j["residuals"] = residuals_json(s, set);
  j["uncertainty"] = {{"position_m", s.uncertainty.position_m},
                      {"orientation_deg", s.uncertainty.orientation_deg},
                      {"fx_rel", s.uncertainty.fx_rel}};
  j["misalignment_px"] = misalignment_json(s.misalignment);
  j["warnings"] = s.warnings;
  return j;
}

Image misalignment_image(const CalibrationSolution& s, const CorrespondenceSet& set) {
  const MisalignmentMap& m = s.misalignment;
  Image image;
  image.width = set.width;
  image.height = set.height;
  image.rgba.assign(4 * std::size_t(set.width) * set.height, 255);
  for (int y = 0; y < set.height; ++y)
    for (int x = 0; x < set.width; ++x) {
      const int col = std::min(m.columns - 1, x * m.columns / set.width);
      const int row = std::min(m.rows - 1, y * m.rows / set.height);
      const double sigma = m.sigma_px[std::size_t(row * m.columns + col)];
      const std::array<std::uint8_t, 3> colour =
          sigma > kMisalignmentLimitPx         ? std::array<std::uint8_t, 3>{200, 30, 30}
          : sigma > 0.5 * kMisalignmentLimitPx ? std::array<std::uint8_t, 3>{200, 180, 30}
                                               : std::array<std::uint8_t, 3>{30, 150, 50};
      std::copy(colour.begin(), colour.end(), &image.rgba[4 * (std::size_t(y) * set.width + x)]);
    }
  const int arm = std::max(3, set.width / 160);
  for (const Correspondence& p : set.points) {
    const int cx = int(std::lround(p.pixel.x)), cy = int(std::lround(p.pixel.y));
    for (int d = -arm; d <= arm; ++d)
      for (const auto& [x, y] : {std::pair{cx + d, cy}, std::pair{cx, cy + d}})
        if (x >= 0 && y >= 0 && x < set.width && y < set.height)
          for (int k = 0; k < 3; ++k) image.rgba[4 * (std::size_t(y) * set.width + x) + k] = 255;
  }
  return image;
}

CalibrationSolution run_calibrate_projector(const CalibrateRequest& request, std::ostream* log) {
  if (request.points.empty())
    throw InputError("give the correspondences POINTS.json (or --patterns / --radiometry)");
  if (request.out.empty()) throw InputError("-o: give the calibration file to write");
  const CorrespondenceSet set = load_correspondences(request.points);
  const Json output = output_json(set, request.flux_lm);
  const CalibrationSolution solution = solve_projector_calibration(set);
  const Json j = calibration_json(solution, set, output);
  write_file_atomically(request.out, [&](std::ostream& os) { os << j.dump(2) << "\n"; });
  if (!request.misalignment_png.empty())
    write_atomically(request.misalignment_png, [&](const std::filesystem::path& temp) {
      write_png(misalignment_image(solution, set), temp.string());
    });
  if (log) print_summary(solution, set, request.out, *log);
  return solution;
}

}  // namespace ca
