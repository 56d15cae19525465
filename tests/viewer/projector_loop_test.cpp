// The whole loop of the on-site projector (docs/projector.md, "Closed loop"): a design is
// compensated for the real room, a simulated projector (its true calibration, response and
// black level) lights the real surfaces (their own reflectance) under ambient light, and a
// simulated observer elsewhere in the room sees the result. The light each observed point
// gets is computed here from the projector pixel's footprint on the surface (not from the
// compensation's solid-angle formula), through the 8-bit image the projector is given.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>

#include "common/colour/colour.h"
#include "common/evaluation/eval_request.h"
#include "common/file/json_reader.h"
#include "common/file/model_file.h"
#include "common/light/sky_dome.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/calibration_solver.h"
#include "viewer/gpu_evaluator.h"
#include "viewer/gpu_model.h"
#include "viewer/projector.h"
#include "viewer/smooth_corners.h"

namespace ca {
namespace {

std::filesystem::path out_dir() {
  const std::filesystem::path d = std::filesystem::path(CA_BINARY_DIR) / "test-output" / "loop";
  std::filesystem::create_directories(d);
  return d;
}

struct Room {
  ModelFile file{test::window_room_model()};
  Model tables = file.tables();
  std::unique_ptr<GpuModel> gpu_model;
  std::unique_ptr<GpuEvaluator> evaluator;
  std::unique_ptr<Renderer> renderer;

  Room() {
    test::gl_context();
    gpu_model = std::make_unique<GpuModel>(file);
    gpu_model->stream_all();
    evaluator = std::make_unique<GpuEvaluator>(*gpu_model);
    renderer = std::make_unique<Renderer>(tables, *evaluator);
  }

  Evaluation evaluate(const std::vector<std::string>& materials, bool sun) {
    EvalRequest request;
    request.materials = materials;
    const MaterialState m = request.material_state(tables);
    Daylight daylight;
    daylight.sun_direction = glm::normalize(Vec3(-0.4, -0.6, 0.55));
    daylight.sun = sun;
    evaluator->set_materials(m);
    evaluator->set_light(
        make_light_state(tables, SkyDome(tables.equations.sky_leaf_level), daylight, m));
    evaluator->update();
    return evaluator->read_back();
  }
};

Room& room() {
  static Room* r = new Room;
  return *r;
}

ProjectorCalibration calibration(const std::string& text) {
  const JsonDocument doc("projector.json", text);
  return parse_projector_calibration(doc);
}

// The window wall's projector of examples/window-room, 160 × 100, with barrel distortion.
std::string projector_text(const std::string& output) {
  return "{\"resolution\": [160, 100], \"intrinsics\": {\"fx\": 150, \"fy\": 150, \"cx\": 79.5, "
         "\"cy\": 49.5}, \"distortion\": [-0.05, 0.01, 0, 0, 0], \"pose\": {\"position\": [2.5, "
         "-0.6, 2.5], \"target\": [2.5, -4.0, 1.2]}, \"output\": " +
         output + "}";
}

// A pinhole observer standing in the room, looking at the window wall from the side.
ProjectorCalibration observer() {
  return calibration(
      "{\"resolution\": [120, 80], \"intrinsics\": {\"fx\": 100, \"fy\": 100, \"cx\": 59.5, "
      "\"cy\": 39.5}, \"pose\": {\"position\": [3.6, -1.4, 1.6], \"target\": [2.3, -4.0, 1.0]}, "
      "\"output\": {\"flux_lm\": 1}}");
}

// Where the ray from `c` through normalised `n` meets patch p's plane; empty if it doesn't
// (parallel, or behind).
std::optional<Vec3> on_patch_plane(const Model& m, std::uint32_t p, const ProjectorCalibration& c,
                                   const glm::dvec2& n) {
  const Vec3 d = c.direction(n), normal = m.patch_normal[p];
  const double along = glm::dot(d, normal);
  if (std::abs(along) < 1e-9) return std::nullopt;
  const double t = glm::dot(m.patch_centroid[p] - c.position, normal) / along;
  if (!(t > 0)) return std::nullopt;
  return c.position + t * d;
}

// The illuminance full white gives across projector pixel (x, y) on patch p's plane: the
// pixel's flux over the area its four corner rays cut out of the plane.
std::optional<double> footprint_lx(const Model& m, std::uint32_t p, const ProjectorCalibration& c,
                                   int x, int y) {
  Vec3 corner[4];
  const glm::dvec2 offsets[4] = {{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}};
  for (int k = 0; k < 4; ++k) {
    const auto n = c.normalised(glm::dvec2(x, y) + offsets[k]);
    if (!n) return std::nullopt;
    const auto hit = on_patch_plane(m, p, c, *n);
    if (!hit) return std::nullopt;
    corner[k] = *hit;
  }
  const double area = 0.5 * glm::length(glm::cross(corner[2] - corner[0], corner[1] - corner[0])) +
                      0.5 * glm::length(glm::cross(corner[3] - corner[0], corner[2] - corner[0]));
  const double pixel_flux =
      c.output.flux_lm / (double(c.intrinsics.width) * double(c.intrinsics.height));
  return pixel_flux / area;
}

// The smooth-shaded design at a point on patch p: its corners' values, barycentric.
Rgb designed_at(const Model& m, const std::vector<Rgb>& corners, std::uint32_t p, const Vec3& x) {
  const auto& v = m.patch_vertices[p];
  const Vec3 a = m.vertices[v[0]], b = m.vertices[v[1]], c = m.vertices[v[2]];
  const Vec3 e0 = b - a, e1 = c - a, e2 = x - a;
  const double d00 = glm::dot(e0, e0), d01 = glm::dot(e0, e1), d11 = glm::dot(e1, e1);
  const double d20 = glm::dot(e2, e0), d21 = glm::dot(e2, e1), det = d00 * d11 - d01 * d01;
  const double wb = (d11 * d20 - d01 * d21) / det, wc = (d00 * d21 - d01 * d20) / det;
  glm::dvec3 w = glm::max(glm::dvec3(1 - wb - wc, wb, wc), glm::dvec3(0));
  w /= w.x + w.y + w.z;
  return corners[3 * p] * w.x + corners[3 * p + 1] * w.y + corners[3 * p + 2] * w.z;
}

struct LoopCase {
  std::string name;
  std::vector<std::string> design;  // material flags
  std::string surface_json;         // real reflectance map ("" : the model's own)
  std::string output;               // the projector's light output (calibration JSON)
  double ambient_lx = 0;
  bool sun = true;                  // the design's daylight: sun and sky, or overcast
  double fit_fraction = 0.95;       // of the pixels within the projector's reach
  bool solved_calibration = false;  // compensate with a pose solved from clicked corners
  std::string assumed_output = "";  // the output the compensation assumes ("" : the true one)
};

struct LoopResult {
  std::vector<double> delta_e_in_gamut;
  std::size_t observed = 0, out_of_gamut = 0;
};

// The projector's pose solved from 10 of the model's vertices in view as a user would click
// them (0.3 px noise), the intrinsics held: the compensation's calibration then differs from
// the true one as it does on site.
ProjectorCalibration solved_from_clicks(const Model& m, const ProjectorCalibration& truth,
                                        const ProjectorView& truth_view) {
  CorrespondenceSet set;
  set.file = "clicks.json";
  set.width = truth.intrinsics.width;
  set.height = truth.intrinsics.height;
  set.intrinsics = truth.intrinsics;
  set.distortion = truth.distortion;
  std::mt19937 rng(16);
  std::normal_distribution<double> noise(0, 0.3);
  for (const Vec3& v : m.vertices) {
    const auto px = truth.project(v);
    if (!px || px->x < 1 || px->y < 1 || px->x > set.width - 2 || px->y > set.height - 2) continue;
    // Visible: the patch seen at that pixel lies in a plane through the vertex.
    const std::uint32_t seen = truth_view.patch_ids()[std::size_t(std::lround(px->y)) * set.width +
                                                      std::size_t(std::lround(px->x))];
    if (seen == RenderInfo::kNoPatch ||
        std::abs(glm::dot(v - m.patch_centroid[seen], m.patch_normal[seen])) > 0.01)
      continue;
    bool duplicate = false;
    for (const Correspondence& c : set.points) duplicate |= glm::length(c.world - v) < 1e-3;
    if (duplicate) continue;
    Correspondence c;
    c.world = v;
    c.pixel = *px + glm::dvec2(noise(rng), noise(rng));
    set.points.push_back(c);
  }
  std::shuffle(set.points.begin(), set.points.end(), rng);
  set.points.resize(std::min<std::size_t>(10, set.points.size()));
  for (std::size_t i = 0; i < set.points.size(); ++i) set.points[i].index = int(i) + 1;
  const CalibrationSolution s = solve_projector_calibration(set);
  std::cout << "  pose solved from " << set.points.size() << " clicked vertices: RMS " << s.rms_px
            << " px, position off by " << glm::length(s.calibration.position - truth.position) * 100
            << " cm, expected misalignment median " << s.misalignment.median_px << " px\n";
  ProjectorCalibration c = s.calibration;
  c.output = truth.output;
  return c;
}

LoopResult run_loop(const LoopCase& lc) {
  Room& r = room();
  const ProjectorCalibration truth = calibration(projector_text(lc.output));
  const ProjectorView truth_view(r.tables, truth, *r.renderer);
  ProjectorCalibration used =
      lc.solved_calibration ? solved_from_clicks(r.tables, truth, truth_view) : truth;
  if (!lc.assumed_output.empty())
    used.output = calibration(projector_text(lc.assumed_output)).output;
  const ProjectorView view(r.tables, used, *r.renderer);
  std::string surface_path;
  if (!lc.surface_json.empty()) {
    surface_path = (out_dir() / (lc.name + "-surface.json")).string();
    std::ofstream(surface_path) << lc.surface_json;
  }
  const int w = truth.intrinsics.width, h = truth.intrinsics.height;
  const SurfaceReflectance surface = SurfaceReflectance::load(surface_path, r.tables, w, h);
  const Evaluation eval = r.evaluate(lc.design, lc.sun);
  ProjectorSettings settings;
  settings.ambient_lx = lc.ambient_lx;
  settings.fit_fraction = lc.fit_fraction;
  const ProjectorFrame frame = compensate_projector(view, eval, surface, settings);
  // The design as smooth-shaded radiance, per patch corner (the renderer's rule).
  std::vector<Rgb> radiance;
  for (const Rgb& b : eval.patch_radiosity) radiance.push_back(b / kPi);
  const std::vector<Rgb> corners = corner_values(r.tables, view.corners(), radiance);

  // The observer's view: which patch each pixel sees.
  const ProjectorCalibration eye = observer();
  RenderSettings ids;
  ids.shading = Shading::Flat;
  ids.legend = false;
  RenderInfo info;
  r.renderer->render(eye.camera(eye.intrinsics), eye.intrinsics.width, eye.intrinsics.height, ids,
                     &info);

  struct Seen {
    Rgb designed, perceived;
    bool in_gamut;
  };
  std::vector<Seen> seen;
  const Rgb ambient = Rgb(1, 1, 1) * lc.ambient_lx;
  for (int oy = 0; oy < eye.intrinsics.height; ++oy)
    for (int ox = 0; ox < eye.intrinsics.width; ++ox) {
      const std::uint32_t p = info.patch_ids[std::size_t(oy) * eye.intrinsics.width + ox];
      if (p == RenderInfo::kNoPatch) continue;
      const std::uint32_t material = r.tables.patch_material[p];
      if (r.tables.materials[material].kind != MaterialKind::Diffuse) continue;
      const auto point = on_patch_plane(r.tables, p, eye, *eye.normalised({ox, oy}));
      if (!point) continue;
      // The true projector: which of its pixels lights the point, if any.
      const auto px = truth.project(*point);
      if (!px) continue;
      const long x = std::lround(px->x), y = std::lround(px->y);
      if (x < 0 || y < 0 || x >= w || y >= h) continue;
      const std::uint32_t lit = truth_view.patch_ids()[std::size_t(y) * w + std::size_t(x)];
      if (lit == RenderInfo::kNoPatch || std::abs(glm::dot(*point - r.tables.patch_centroid[lit],
                                                           r.tables.patch_normal[lit])) > 0.02)
        continue;  // in the projector's shadow
      const auto e = footprint_lx(r.tables, p, truth, int(x), int(y));
      if (!e) continue;
      const std::uint8_t* in = frame.input.pixel(int(x), int(y));
      const std::uint8_t* mask = frame.mask.pixel(int(x), int(y));
      if (mask[0] == 0 && mask[1] == 0 && mask[2] == 0) continue;  // nothing projected there
      const Rgb rho = surface.at(material, int(x), int(y));
      Rgb perceived;
      for (int c = 0; c < 3; ++c) {
        const double light = truth.output.response.light(c, in[c] / 255.0);
        perceived[c] = rho[c] / kPi * (ambient[c] + *e * truth.output.white[c] * light);
      }
      seen.push_back({designed_at(r.tables, corners, p, *point) * frame.scale, perceived,
                      mask[0] == mask[1] && mask[1] == mask[2]});
    }

  // The observer adapted to the brightest designed point in view.
  double white = 0;
  for (const Seen& s : seen) white = std::max(white, s.designed.luminance());
  LoopResult result;
  result.observed = seen.size();
  for (const Seen& s : seen) {
    if (!s.in_gamut) {
      ++result.out_of_gamut;
      continue;
    }
    result.delta_e_in_gamut.push_back(delta_e00(s.designed / white, s.perceived / white));
  }
  return result;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::size_t(std::lround(q * double(v.size() - 1)))];
}

TEST(ProjectorLoop, InGamutDesignIsSeenWithinTwoDeltaE00) {
  const std::string gamma = "{\"flux_lm\": 3000, \"gamma\": 2.2, \"black_level\": 0.002}";
  const std::string table =
      "{\"flux_lm\": 1500, \"white\": [1.0, 0.95, 0.85], \"response_table\": [[0, 0.004, 0.003, "
      "0.005], [0.25, 0.06, 0.05, 0.07], [0.5, 0.24, 0.22, 0.25], [0.75, 0.55, 0.52, 0.56], [1, "
      "1, 1, 1]]}";
  const std::string coloured =
      "{\"wall\": [0.62, 0.58, 0.5], \"jamb\": \"#b08060\", \"floor\": "
      "[0.25, 0.2, 0.15]}";
  // Design, real surfaces, projector and ambient light varied. The daylit window reveal is
  // ~100 times brighter than the walls, more than a projector can show over ambient light:
  // with ambient light the fit leaves more of the brightest pixels beyond reach.
  const std::vector<LoopCase> cases = {
      {"as-built-sun", {"jamb=#ff8800"}, "", gamma, 0, true, 0.95, false},
      {"coloured-wall-overcast-ambient",
       {"jamb=#3060c0", "wall=#e0d8c0"},
       coloured,
       gamma,
       3,
       false,
       0.7,
       false},
      {"measured-response-overcast", {"jamb=#208040"}, coloured, table, 1, false, 0.9, false},
      {"clicked-pose", {"jamb=#ff8800"}, coloured, gamma, 0, true, 0.95, true},
  };
  for (const LoopCase& lc : cases) {
    std::cout << lc.name << ":\n";
    const LoopResult r = run_loop(lc);
    const double p95 = quantile(r.delta_e_in_gamut, 0.95);
    const double share = double(r.out_of_gamut) / double(std::max<std::size_t>(1, r.observed));
    std::cout << "  observed " << r.observed << " px, out of gamut " << share * 100
              << " %, in gamut dE00 median " << quantile(r.delta_e_in_gamut, 0.5) << ", p95 " << p95
              << "\n";
    EXPECT_GT(r.observed, 2000u) << lc.name;
    EXPECT_GT(r.delta_e_in_gamut.size(), r.observed / 2) << lc.name;
    EXPECT_LE(p95, 2.0) << lc.name;
  }
}

// The check can fail: compensating for a linear response while the projector has a
// gamma-2.2 one misses the design by far.
TEST(ProjectorLoop, WrongResponseMissesTheDesign) {
  const LoopCase lc{"wrong-response",
                    {"jamb=#3060c0"},
                    "{\"wall\": [0.62, 0.58, 0.5]}",
                    "{\"flux_lm\": 3000, \"gamma\": 2.2, \"black_level\": 0.002}",
                    0,
                    false,
                    0.95,
                    false,
                    "{\"flux_lm\": 3000, \"gamma\": 1.0, \"black_level\": 0.002}"};
  const LoopResult r = run_loop(lc);
  EXPECT_GT(quantile(r.delta_e_in_gamut, 0.5), 5.0);
}

}  // namespace
}  // namespace ca
