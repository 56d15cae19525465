// The projector image on the GPU (viewer/projector_gpu.h) against the CPU reference
// (compensate_projector with the same per-pixel sun), and the sun's edge on a projected floor
// against the geometry of the window: sharp on the GPU path, smeared by the patch-level path.
#include "viewer/projector_gpu.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "common/file/json_reader.h"
#include "common/file/model_file.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/egl_context.h"
#include "viewer/gpu_evaluator.h"
#include "viewer/gpu_model.h"

namespace ca {
namespace {

const Vec3 kSun = glm::normalize(Vec3(-0.4, -0.6, 0.55));  // south-west, through the window

// A projector at `eye` looking at `target`, w × h, focal length f, centred principal point.
ProjectorCalibration calibration(const Vec3& eye, const Vec3& target, int w, int h, double f,
                                 const std::string& output) {
  std::ostringstream s;
  s.precision(17);
  s << "{\"resolution\": [" << w << ", " << h << "], \"intrinsics\": {\"fx\": " << f
    << ", \"fy\": " << f << ", \"cx\": " << 0.5 * (w - 1) << ", \"cy\": " << 0.5 * (h - 1)
    << "}, \"pose\": {\"position\": [" << eye.x << ", " << eye.y << ", " << eye.z
    << "], \"target\": [" << target.x << ", " << target.y << ", " << target.z
    << "]}, \"output\": " << output << "}";
  return parse_projector_calibration(JsonDocument("cal.json", s.str()));
}

// The window room, evaluated on the GPU with the sun through the window; never destroyed (the
// headless runs of other tests end the contexts on the display).
struct Room {
  HeadlessContext context{true};
  ModelFile file{test::window_room_model()};
  Model tables = file.tables();
  std::unique_ptr<GpuModel> gpu_model;
  std::unique_ptr<GpuEvaluator> evaluator;
  std::unique_ptr<Renderer> renderer;
  MaterialState materials = MaterialState::defaults(tables);
  Daylight daylight;

  Room() {
    gpu_model = std::make_unique<GpuModel>(file);
    gpu_model->stream_all();
    evaluator = std::make_unique<GpuEvaluator>(*gpu_model);
    daylight.sun_direction = kSun;
    evaluator->set_materials(materials);
    evaluator->set_light(
        make_light_state(tables, SkyDome(tables.equations.sky_leaf_level), daylight, materials));
    evaluator->update();
    renderer = std::make_unique<Renderer>(tables, *evaluator);
  }
  std::uint32_t material(const std::string& name) const {
    for (std::uint32_t m = 0; m < tables.materials.size(); ++m)
      if (tables.materials[m].name == name) return m;
    ADD_FAILURE() << "no material " << name;
    return 0;
  }
};

Room& room() {
  static Room* r = new Room;
  return *r;
}

struct Comparison {
  std::size_t pixels = 0, close = 0;
  int worst = 0;
};

Comparison compare_inputs(const Image& a, const Image& b) {
  Comparison c;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      int d = 0;
      for (int k = 0; k < 3; ++k)
        d = std::max(d, std::abs(int(a.pixel(x, y)[k]) - b.pixel(x, y)[k]));
      c.worst = std::max(c.worst, d);
      ++c.pixels;
      c.close += d <= 1;
    }
  return c;
}

// GPU and CPU from the same design and per-pixel sun, for the given settings.
void expect_gpu_equals_cpu(const ProjectorCalibration& cal, const SurfaceReflectance& surface,
                           const ProjectorSettings& settings) {
  Room& r = room();
  const ProjectorView view(r.tables, cal, *r.renderer);
  GpuProjector gpu(view, surface);
  const ProjectorStats stats = gpu.update(*r.evaluator, *r.renderer, settings);
  const ProjectorFrame g = gpu.read_frame(*r.evaluator, settings);
  ProjectorDesign design = projector_design(view, *r.evaluator, *r.renderer);
  ASSERT_EQ(design.sun_factor, gpu.sun_factor());  // the same sun map, drawn twice
  const ProjectorFrame c = compensate_projector(view, design, surface, settings);
  const Comparison diff = compare_inputs(g.input, c.input);
  EXPECT_GE(double(diff.close), 0.999 * double(diff.pixels))
      << diff.close << " of " << diff.pixels << " within 1/255, worst " << diff.worst;
  EXPECT_LE(diff.worst, 3);
  EXPECT_NEAR(stats.scale, c.scale, 1e-4 * c.scale);
  EXPECT_EQ(stats.surface_pixels, c.surface_pixels);
  EXPECT_EQ(g.surface_pixels, c.surface_pixels);
  EXPECT_GT(c.surface_pixels, diff.pixels / 2);
  const double n = double(c.surface_pixels);
  EXPECT_NEAR(double(stats.too_bright), double(c.too_bright), 0.002 * n + 1);
  EXPECT_NEAR(double(stats.too_dark), double(c.too_dark), 0.002 * n + 1);
  std::printf(
      "gpu vs cpu: %zu of %zu pixels within 1/255 (worst %d), scale %.5g vs %.5g, "
      "too bright %zu vs %zu, too dark %zu vs %zu of %zu\n",
      diff.close, diff.pixels, diff.worst, stats.scale, c.scale, stats.too_bright, c.too_bright,
      stats.too_dark, c.too_dark, c.surface_pixels);
  // The preview and the mask read back follow the same display model.
  const Comparison preview = compare_inputs(g.preview, c.preview);
  EXPECT_GE(double(preview.close), 0.99 * double(preview.pixels));
}

TEST(GpuProjector, EqualsTheCpuReferenceFittedSmoothWithAmbientLight) {
  Room& r = room();
  // Over the floor's sun patch and the west wall, the window's reveal in view.
  const ProjectorCalibration cal =
      calibration({3.2, -0.8, 2.4}, {1.6, -2.6, 0.4}, 160, 100, 120,
                  R"({"flux_lm": 2500, "gamma": 2.4, "black_level": 0.003,
                      "white": [1.05, 1.0, 0.9]})");
  ProjectorSettings settings;
  settings.ambient_lx = 0.5;
  expect_gpu_equals_cpu(cal, SurfaceReflectance::load("", r.tables, 160, 100), settings);
}

TEST(GpuProjector, EqualsTheCpuReferenceFixedScaleFlatWithAResponseTable) {
  Room& r = room();
  const ProjectorCalibration cal = calibration(
      {2.5, -3.0, 1.5}, {2.5, 0, 1.2}, 120, 80, 90,
      R"({"flux_lm": 4000, "response_table": [[0, 0.01, 0.0, 0.02], [0.3, 0.08, 0.1, 0.09],
                                              [0.7, 0.5, 0.45, 0.55], [1, 1, 1, 1]]})");
  ProjectorSettings settings;
  settings.scale = 0.05;
  settings.shading = Shading::Flat;
  settings.ambient_lx = 3;
  settings.ambient_tint = Rgb(1.1, 1.0, 0.8);
  expect_gpu_equals_cpu(cal, SurfaceReflectance::load("", r.tables, 120, 80), settings);
}

TEST(GpuProjector, EqualsTheCpuReferenceTooDarkAndAChannelTheSurfaceCannotReflect) {
  Room& r = room();
  // Much ambient light (a tenth of the pixels' targets below it: too dark) and a wall without
  // blue: that channel is the ambient light's alone (the compensation's fixed-channel case,
  // too bright wherever the design has blue).
  const std::filesystem::path json =
      std::filesystem::path(CA_BINARY_DIR) / "test-output" / "gpu-projector-surface.json";
  std::filesystem::create_directories(json.parent_path());
  std::ofstream(json) << R"({"wall": [0.7, 0.45, 0.0], "floor": "#806040"})";
  const ProjectorCalibration cal =
      calibration({2.5, -3.0, 1.5}, {2.5, 0, 1.2}, 120, 80, 90, R"({"flux_lm": 1500})");
  ProjectorSettings settings;
  settings.ambient_lx = 15;
  settings.scale = 0.006;
  expect_gpu_equals_cpu(cal, SurfaceReflectance::load(json.string(), r.tables, 120, 80), settings);
}

// The sun's edge on the floor as the projector shows it: per projector pixel the floor point
// its ray meets, lit or not by the window's geometry; pixels whose neighbours within 2 px
// are all on the same side must show that side's level (within a quarter of the sun's step).
struct EdgeCheck {
  std::size_t clear = 0, right = 0, near_edge = 0, near_right = 0;
};

EdgeCheck check_edge(const ProjectorCalibration& cal, const ProjectorView& view,
                     const ProjectorFrame& frame) {
  Room& r = room();
  const Model& m = r.tables;
  const test::WindowOpening opening(m);
  const std::uint32_t floor = r.material("floor");
  double z = 0;
  for (std::uint32_t p = 0; p < m.patch_count(); ++p)
    if (m.patch_material[p] == floor) z = m.patch_centroid[p].z;
  const int w = view.width(), h = view.height();
  std::vector<int> state(std::size_t(w) * h, -1);  // 1 lit, 0 shade, -1 not the floor
  std::vector<double> level(state.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      const std::uint32_t p = view.patch_ids()[i];
      if (p == RenderInfo::kNoPatch || m.patch_material[p] != floor) continue;
      const Vec3 d = cal.direction(*cal.normalised({x, y}));
      const double t = (z - cal.position.z) / d.z;
      state[i] = opening.sun_through(cal.position + d * t + Vec3(0, 0, 1e-3), kSun) ? 1 : 0;
      level[i] = Rgb(frame.designed[3 * i], frame.designed[3 * i + 1], frame.designed[3 * i + 2])
                     .luminance();
    }
  // The two plateaus: medians of the pixels 6 px clear of the edge.
  auto clear_within = [&](int x, int y, int radius) {
    const int s = state[std::size_t(y) * w + x];
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) {
        const int u = x + dx, v = y + dy;
        if (u < 0 || v < 0 || u >= w || v >= h || state[std::size_t(v) * w + u] != s) return false;
      }
    return true;
  };
  std::vector<double> lit, shade;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      if (state[i] >= 0 && clear_within(x, y, 6)) (state[i] ? lit : shade).push_back(level[i]);
    }
  EdgeCheck e;
  if (lit.size() < 50 || shade.size() < 50) {
    ADD_FAILURE() << lit.size() << " lit and " << shade.size() << " shaded floor pixels";
    return e;
  }
  std::nth_element(lit.begin(), lit.begin() + std::ptrdiff_t(lit.size() / 2), lit.end());
  std::nth_element(shade.begin(), shade.begin() + std::ptrdiff_t(shade.size() / 2), shade.end());
  const double hi = lit[lit.size() / 2], lo = shade[shade.size() / 2], step = hi - lo;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      if (state[i] < 0 || !clear_within(x, y, 2)) continue;
      const bool ok = state[i] ? level[i] > hi - 0.25 * step : level[i] < lo + 0.25 * step;
      ++e.clear;
      e.right += ok;
      if (!clear_within(x, y, 8)) {
        ++e.near_edge;
        e.near_right += ok;
      }
    }
  return e;
}

TEST(GpuProjector, SunEdgeOnTheFloorIsSharpWithinTwoPixels) {
  Room& r = room();
  // Looking down at the floor's sun patch: about 1.5 cm per pixel, a patch 16 pixels wide.
  const ProjectorCalibration cal = calibration({2.6, -1.2, 2.5}, {2.6, -2.4, 0}, 200, 140, 150,
                                               R"({"flux_lm": 3000, "gamma": 2.2})");
  const ProjectorView view(r.tables, cal, *r.renderer);
  const SurfaceReflectance surface = SurfaceReflectance::load("", r.tables, 200, 140);
  const ProjectorSettings settings;
  GpuProjector gpu(view, surface);
  gpu.update(*r.evaluator, *r.renderer, settings);
  const EdgeCheck sharp = check_edge(cal, view, gpu.read_frame(*r.evaluator, settings));
  ASSERT_GT(sharp.near_edge, 300u);  // pixels 2–8 px from the edge
  EXPECT_GE(double(sharp.near_right), 0.98 * double(sharp.near_edge))
      << sharp.near_right << " of " << sharp.near_edge << " near the edge";
  EXPECT_GE(double(sharp.right), 0.99 * double(sharp.clear));
  // The patch-level sun of the evaluation (the projector image before it was per pixel) fails
  // the same check: its edge is smeared over whole patches.
  const ProjectorFrame blurred =
      compensate_projector(view, r.evaluator->read_back(), surface, settings);
  const EdgeCheck smeared = check_edge(cal, view, blurred);
  EXPECT_LT(double(smeared.near_right), 0.8 * double(smeared.near_edge))
      << smeared.near_right << " of " << smeared.near_edge << " near the edge";
  std::printf(
      "sun edge near pixels at their side's level: per pixel %zu of %zu, patch-level %zu of %zu\n",
      sharp.near_right, sharp.near_edge, smeared.near_right, smeared.near_edge);
}

}  // namespace
}  // namespace ca
