#include "viewer/projector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>

#include "common/base/error.h"
#include "common/colour/colour.h"
#include "common/file/json_reader.h"
#include "common/file/model_file.h"
#include "tests/input_error_message.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/egl_context.h"
#include "viewer/gpu_evaluator.h"
#include "viewer/gpu_model.h"

namespace ca {
namespace {

using test::message_of;

ProjectorCalibration parse(const std::string& text) {
  const JsonDocument doc("cal.json", text);
  return parse_projector_calibration(doc);
}

// "[x, y, z]" with every digit (string + chains trip GCC 12's -Wrestrict false positive).
std::string json_triple(const Vec3& p) {
  std::ostringstream s;
  s.precision(17);
  s << "[" << p.x << ", " << p.y << ", " << p.z << "]";
  return s.str();
}

// A projector at `eye` looking at `target` (up z), w × h, fx = fy = f, principal point
// (cx, cy), radial k1.
std::string calibration_text(const Vec3& eye, const Vec3& target, int w, int h, double f, double cx,
                             double cy, double k1 = 0) {
  std::ostringstream s;
  s << "{\n"
    << "  \"resolution\": [" << w << ", " << h << "],\n"
    << "  \"intrinsics\": {\"fx\": " << f << ", \"fy\": " << f << ", \"cx\": " << cx
    << ", \"cy\": " << cy << "},\n"
    << "  \"distortion\": {\"k1\": " << k1 << "},\n"
    << "  \"pose\": {\"position\": " << json_triple(eye) << ", \"target\": " << json_triple(target)
    << "},\n"
    << "  \"output\": {\"flux_lm\": 3000, \"gamma\": 2.2}\n"
    << "}\n";
  return s.str();
}

// ---- the response curve and the compensation ----

TEST(ProjectorResponse, GammaCurveInverts) {
  const ProjectorResponse r = ProjectorResponse::gamma(2.2, 0.01);
  EXPECT_DOUBLE_EQ(r.light(0, 0), 0.01);
  EXPECT_DOUBLE_EQ(r.light(1, 1), 1);
  EXPECT_NEAR(r.light(2, 0.5), 0.01 + 0.99 * std::pow(0.5, 2.2), 1e-15);
  for (double i = 0; i <= 1; i += 0.05) EXPECT_NEAR(r.input_for(0, r.light(0, i)), i, 1e-12);
  EXPECT_EQ(r.input_for(0, 0.001), 0);  // below the black level
  EXPECT_EQ(r.input_for(0, 2), 1);
}

TEST(ProjectorResponse, TableInvertsPiecewiseLinearlyPerChannel) {
  const ProjectorResponse r = ProjectorResponse::table(
      {0, 0.5, 0.75, 1}, {{{0.0, 0.2, 0.2, 1.0}, {0.1, 0.3, 0.6, 1.0}, {0.0, 0.5, 0.7, 1.0}}});
  EXPECT_NEAR(r.light(0, 0.25), 0.1, 1e-15);
  EXPECT_NEAR(r.light(1, 0.875), 0.8, 1e-15);
  EXPECT_NEAR(r.input_for(1, 0.8), 0.875, 1e-15);
  EXPECT_NEAR(r.input_for(2, 0.6), 0.625, 1e-15);
  EXPECT_EQ(r.input_for(0, 0.2), 0.5);  // a flat stretch: the smallest input giving it
  for (int c = 0; c < 3; ++c)
    for (double i = 0.05; i < 1; i += 0.1)
      EXPECT_NEAR(r.light(c, r.input_for(c, r.light(c, i))), r.light(c, i), 1e-12);
}

const ProjectorOutput kOutput{2500, Rgb(1.1, 0.97, 0.95) / Rgb(1.1, 0.97, 0.95).luminance(),
                              ProjectorResponse::gamma(2.2, 0.004)};

TEST(ProjectorCompensation, RoundTripShowsTheTargetWhereReachable) {
  const SurfaceSample samples[] = {{{0.8, 0.8, 0.78}, {0, 0, 0}, 400},
                                   {{0.6, 0.08, 0.05}, {30, 30, 28}, 900},
                                   {{0.32, 0.2, 0.11}, {5, 6, 7}, 120}};
  int checked = 0;
  for (const SurfaceSample& s : samples)
    for (double a = 0.1; a < 0.95; a += 0.2)
      for (double b = 0.15; b < 0.95; b += 0.25) {
        const Rgb wanted_input(a, b, 1 - a);
        const Rgb target = observed_radiance(s, kOutput, wanted_input);
        const Compensation c = compensate(s, kOutput, target);
        EXPECT_FALSE(c.too_bright || c.too_dark);
        for (int k = 0; k < 3; ++k) {
          EXPECT_NEAR(c.radiance[k], target[k], 1e-9 * target[k]) << "channel " << k;
          EXPECT_NEAR(c.input[k], wanted_input[k], 1e-9);
        }
        ++checked;
      }
  EXPECT_EQ(checked, 60);
}

TEST(ProjectorCompensation, TooBrightIsDimmedKeepingTheHue) {
  const SurfaceSample s{{0.6, 0.3, 0.3}, {0, 0, 0}, 500};
  const Rgb reach = reachable_radiance(s, kOutput);
  const Rgb target = Rgb(2.0 * reach.r, 0.5 * reach.g, 0.25 * reach.b);
  const Compensation c = compensate(s, kOutput, target);
  EXPECT_TRUE(c.too_bright);
  EXPECT_FALSE(c.too_dark);
  EXPECT_NEAR(c.input.r, 1, 1e-12);  // the demanding channel at full output
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.radiance[k] / target[k], 0.5, 1e-9) << "channel " << k;
  EXPECT_NEAR(overreach(s, kOutput, target), 2, 1e-12);
}

TEST(ProjectorCompensation, BelowAmbientIsTooDarkAtInputZero) {
  const SurfaceSample s{{0.8, 0.8, 0.8}, {100, 100, 100}, 300};
  const Rgb ambient_only = observed_radiance(s, kOutput, Rgb(0, 0, 0));
  const Rgb target(0.5 * ambient_only.r, 2 * ambient_only.g, 2 * ambient_only.b);
  const Compensation c = compensate(s, kOutput, target);
  EXPECT_TRUE(c.too_dark);
  EXPECT_FALSE(c.too_bright);
  EXPECT_EQ(c.input.r, 0);
  EXPECT_NEAR(c.radiance.g, target.g, 1e-9 * target.g);  // the reachable channels still match
  EXPECT_NEAR(c.radiance.b, target.b, 1e-9 * target.b);
}

TEST(ProjectorCompensation, FitScaleBringsTheFractionWithinReach) {
  std::vector<double> reach;
  for (int i = 1; i <= 200; ++i) reach.push_back(0.01 * i);  // 0.01 .. 2
  const double s = fit_scale(reach, 0.95);
  EXPECT_NEAR(s, 1 / 1.9, 1e-12);
  int within = 0;
  for (double r : reach) within += r * s <= 1 + 1e-12;
  EXPECT_EQ(within, 190);
  EXPECT_EQ(fit_scale({0, 0}, 0.95), 1);
}

// ---- the geometry ----

TEST(ProjectorCalibration, KnownPointLandsOnTheExpectedPixel) {
  // At (0, 0, 1) looking north: right = east, down = −z. The point is 0.5 m east, 0.25 m up
  // and 2 m ahead: normalised (0.25, −0.125).
  const ProjectorCalibration c =
      parse(calibration_text({0, 0, 1}, {0, 10, 1}, 1280, 720, 800, 639.5, 359.5));
  const auto p = c.project({0.5, 2, 1.25});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 839.5, 1e-9);
  EXPECT_NEAR(p->y, 259.5, 1e-9);
  EXPECT_FALSE(c.project({0, -1, 1}));  // behind
}

TEST(ProjectorCalibration, RadialDistortionMovesThePointAsBrownConradySays) {
  // r² = 0.078125, radial = 1 + 0.1 r² = 1.0078125.
  const ProjectorCalibration c =
      parse(calibration_text({0, 0, 1}, {0, 10, 1}, 1280, 720, 800, 639.5, 359.5, 0.1));
  const auto p = c.project({0.5, 2, 1.25});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 800 * 0.25 * 1.0078125 + 639.5, 1e-9);
  EXPECT_NEAR(p->y, 800 * -0.125 * 1.0078125 + 359.5, 1e-9);
  const auto back = c.normalised(*p);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->x, 0.25, 1e-12);
  EXPECT_NEAR(back->y, -0.125, 1e-12);
}

TEST(LensDistortion, RemoveUndoesApplyWithEveryTerm) {
  const LensDistortion d{-0.28, 0.09, 0.0012, -0.0008, -0.01};
  for (double x = -0.6; x <= 0.6; x += 0.1)
    for (double y = -0.4; y <= 0.4; y += 0.1) {
      const auto back = d.remove(d.apply({x, y}));
      ASSERT_TRUE(back) << x << "," << y;
      EXPECT_NEAR(back->x, x, 1e-11);
      EXPECT_NEAR(back->y, y, 1e-11);
    }
}

TEST(LensDistortion, JacobianMatchesFiniteDifferences) {
  const LensDistortion d{-0.28, 0.09, 0.0012, -0.0008, -0.01};
  const glm::dvec2 p(0.31, -0.22);
  const glm::dmat2 j = d.jacobian(p);
  const double h = 1e-6;
  const glm::dvec2 dx = (d.apply(p + glm::dvec2(h, 0)) - d.apply(p - glm::dvec2(h, 0))) / (2 * h);
  const glm::dvec2 dy = (d.apply(p + glm::dvec2(0, h)) - d.apply(p - glm::dvec2(0, h))) / (2 * h);
  EXPECT_NEAR(j[0][0], dx.x, 1e-8);
  EXPECT_NEAR(j[0][1], dx.y, 1e-8);
  EXPECT_NEAR(j[1][0], dy.x, 1e-8);
  EXPECT_NEAR(j[1][1], dy.y, 1e-8);
}

TEST(ProjectorCalibration, GlProjectionPutsPointsOnTheirPixels) {
  // Off-centre principal point (lens shift): Camera::project = OpenCV pixel + 0.5.
  const ProjectorCalibration c =
      parse(calibration_text({1, -2, 1.5}, {1.4, 3, 2.2}, 800, 600, 700, 420.25, 250.5));
  Camera camera = c.camera(c.intrinsics);
  camera.origin = Vec3(2, 1, 0.5);  // the renderer's drawing frame moves nothing
  for (const Vec3& p : {Vec3(1.2, 2, 1.9), Vec3(0.3, 4, 0.5), Vec3(2.5, 1, 2.5)}) {
    const auto a = c.project(p), b = camera.project(p, 800, 600);
    ASSERT_TRUE(a && b);
    EXPECT_NEAR(b->x, a->x + 0.5, 1e-9);
    EXPECT_NEAR(b->y, a->y + 0.5, 1e-9);
  }
}

TEST(ProjectorCalibration, RotationAndTranslationPoseEqualsLookAt) {
  const ProjectorCalibration look =
      parse(calibration_text({1, -2, 1.5}, {1.4, 3, 2.2}, 800, 600, 700, 400, 300));
  const Vec3 t = look.to_projector(Vec3(0));  // OpenCV's X_p = R X_w + t at X_w = 0
  std::ostringstream text;
  text << "{\"resolution\": [800, 600], \"intrinsics\": {\"fx\": 700, \"fy\": 700, \"cx\": 400, "
          "\"cy\": 300},\n"
       << "\"pose\": {\"rotation\": [" << json_triple(look.right) << ", " << json_triple(look.down)
       << ", " << json_triple(look.forward) << "], \"translation\": " << json_triple(t) << "},\n"
       << "\"output\": {\"flux_lm\": 1000}}";
  const ProjectorCalibration rot = parse(text.str());
  EXPECT_NEAR(glm::length(rot.position - look.position), 0, 1e-9);
  const auto a = look.project({1.2, 2, 1.9}), b = rot.project({1.2, 2, 1.9});
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->x, b->x, 1e-7);
  EXPECT_NEAR(a->y, b->y, 1e-7);
}

TEST(ProjectorCalibration, PixelSolidAnglesAddUpToTheFrustum) {
  const int w = 160, h = 100;
  const double f = 120;
  const ProjectorCalibration c = parse(calibration_text({0, 0, 0}, {0, 1, 0}, w, h, f, 79.5, 49.5));
  double sum = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) sum += c.pixel_solid_angle(*c.normalised({x, y}));
  // A rectangular pyramid of half-extents a, b at distance 1: Ω = 4 asin(a b / √((1+a²)(1+b²))).
  const double a = 0.5 * w / f, b = 0.5 * h / f;
  EXPECT_NEAR(sum, 4 * std::asin(a * b / std::sqrt((1 + a * a) * (1 + b * b))), 1e-4);
}

TEST(ProjectorCalibration, ErrorsNameTheFileAndLine) {
  const std::string base = calibration_text({0, 0, 1}, {0, 10, 1}, 1280, 720, 800, 639.5, 359.5);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  std::string m = message_of([&] { parse(replaced("\"fx\": 800", "\"fx\": -800")); });
  EXPECT_NE(m.find("cal.json:3: \"intrinsics.fx\" must be greater than 0"), std::string::npos) << m;
  m = message_of([&] { parse(replaced("\"resolution\": [1280", "\"resolution\": [1280.5")); });
  EXPECT_NE(m.find("cal.json:2: \"resolution[0]\" must be a whole number of pixels"),
            std::string::npos)
      << m;
  m = message_of([&] { parse(replaced("\"pose\"", "\"pos\"")); });
  EXPECT_NE(m.find("cal.json:5: unknown field \"pos\" in the projector calibration (did you mean "
                   "\"pose\"?)"),
            std::string::npos)
      << m;
  m = message_of([&] { parse(replaced("\"k1\": 0", "\"k4\": 0")); });
  EXPECT_NE(m.find("cal.json:4: unknown field \"k4\""), std::string::npos) << m;
  m = message_of([&] {
    parse(
        replaced("\"position\": [0, 0, 1], \"target\": [0, 10, 1]",
                 "\"position\": [0, 0, 1],\n \"rotation\": [[1, 0, 0], [0, 0, -1], [0, 1.1, 0]]"));
  });
  EXPECT_NE(m.find("cal.json:6: \"pose.rotation\" is not a rotation"), std::string::npos) << m;
  m = message_of([&] { parse(replaced("\"target\": [0, 10, 1]", "\"target\": [0, 0, 5]")); });
  EXPECT_NE(m.find("cal.json:5: \"pose\": \"up\" (default [0, 0, 1]) is parallel"),
            std::string::npos)
      << m;
  m = message_of([&] {
    parse(replaced("\"gamma\": 2.2", "\"response_table\": [[0, 0], [0.5, 0.6], [1, 0.5]]"));
  });
  EXPECT_NE(m.find("cal.json:6: \"output.response_table[2][1]\": the light must not fall"),
            std::string::npos)
      << m;
  m = message_of([] { load_projector_calibration("/nonexistent/cal.json"); });
  EXPECT_NE(m.find("/nonexistent/cal.json: cannot read the file"), std::string::npos) << m;
}

// ---- on the window room (GPU evaluation and drawing, headless) ----

std::filesystem::path out_dir() {
  const std::filesystem::path d =
      std::filesystem::path(CA_BINARY_DIR) / "test-output" / "projector";
  std::filesystem::create_directories(d);
  return d;
}

// Projector 3 m south of the north wall (y = 0), centred on it: every pixel lands on it.
const Vec3 kEye(2.5, -3, 1.5), kTarget(2.5, 0, 1.5);
constexpr int kW = 96, kH = 64;

// Its own context (the headless run below ends every context on the display when it's done)
// and never destroyed, so no GL object is released after that.
struct Room {
  HeadlessContext context{true};
  ModelFile file{test::window_room_model()};
  Model tables = file.tables();
  std::unique_ptr<GpuModel> gpu_model;
  std::unique_ptr<GpuEvaluator> evaluator;
  std::unique_ptr<Renderer> renderer;
  Evaluation eval;

  Room() {
    gpu_model = std::make_unique<GpuModel>(file);
    gpu_model->stream_all();
    evaluator = std::make_unique<GpuEvaluator>(*gpu_model);
    const MaterialState materials = MaterialState::defaults(tables);
    Daylight daylight;
    daylight.sun_direction = glm::normalize(Vec3(-0.4, -0.6, 0.55));
    evaluator->set_materials(materials);
    evaluator->set_light(
        make_light_state(tables, SkyDome(tables.equations.sky_leaf_level), daylight, materials));
    evaluator->update();
    eval = evaluator->read_back();
    renderer = std::make_unique<Renderer>(tables, *evaluator);
  }
};

Room& room() {
  static Room* r = new Room;
  return *r;
}

TEST(ProjectorView, PatchesLandWhereTheDistortedProjectionSays) {
  Room& r = room();
  const ProjectorCalibration c = parse(calibration_text(kEye, kTarget, kW, kH, 80, 48, 32, -0.25));
  const ProjectorView view(r.tables, c, *r.renderer);
  EXPECT_GT(view.pinhole().width, kW);  // barrel distortion: the pinhole image is wider
  int checked = 0, matched = 0;
  for (std::uint32_t p = 0; p < r.tables.patch_count(); ++p) {
    if (std::abs(r.tables.patch_centroid[p].y) > 1e-6) continue;  // the north wall only
    const auto px = c.project(r.tables.patch_centroid[p]);
    if (!px) continue;
    const long x = std::lround(px->x), y = std::lround(px->y);
    if (x < 1 || y < 1 || x >= kW - 1 || y >= kH - 1) continue;
    ++checked;
    matched += view.patch_ids()[std::size_t(y) * kW + std::size_t(x)] == p;
  }
  EXPECT_GT(checked, 100);
  EXPECT_GE(matched, 0.95 * checked) << matched << " of " << checked;
}

TEST(ProjectorView, FullWhiteIlluminanceOnAxisIsIntensityOverDistanceSquared) {
  Room& r = room();
  const ProjectorCalibration c = parse(calibration_text(kEye, kTarget, kW, kH, 80, 48, 32, -0.25));
  const ProjectorView view(r.tables, c, *r.renderer);
  // Pixel (48, 32) is the axis: solid angle 1/(fx fy), the wall 3 m away, head on.
  const double intensity = 3000.0 / (kW * kH) * 80 * 80;
  EXPECT_NEAR(view.full_white_lx(32 * kW + 48), intensity / 9, 1e-5 * intensity / 9);
  // Off axis: less (cos³ of the angle, and the distortion's pixel area).
  EXPECT_LT(view.full_white_lx(2 * kW + 2), 0.8 * view.full_white_lx(32 * kW + 48));
}

TEST(ProjectorView, SmoothRadianceMatchesTheRenderer) {
  // Without distortion the projector image is the renderer's own picture from that pose:
  // the CPU's smooth radiance, tone-mapped, must give the renderer's pixels.
  Room& r = room();
  const ProjectorCalibration c = parse(calibration_text(kEye, kTarget, kW, kH, 80, 47.5, 31.5));
  const ProjectorView view(r.tables, c, *r.renderer);
  const SurfaceReflectance surface = SurfaceReflectance::load("", r.tables, kW, kH);
  const ProjectorFrame frame = compensate_projector(view, r.eval, surface, ProjectorSettings{});
  const Image drawn = r.renderer->render(c.camera(c.intrinsics), kW, kH, RenderSettings{});
  int close = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      bool ok = true;
      for (int k = 0; k < 3; ++k)
        ok &= std::abs(int(frame.preview.pixel(x, y)[k]) - int(drawn.pixel(x, y)[k])) <= 2;
      close += ok;
    }
  EXPECT_GE(close, 0.99 * kW * kH) << close << " of " << kW * kH;
}

TEST(ProjectorView, CompensatedInputShowsTheTargetThroughTheForwardModel) {
  Room& r = room();
  const std::filesystem::path cal = out_dir() / "round-trip.json";
  std::ofstream(cal) << calibration_text(kEye, kTarget, kW, kH, 80, 48, 32, -0.1);
  const ProjectorCalibration c = load_projector_calibration(cal);
  // The real wall: its left half light grey, its right half darker and reddish.
  Image reflectance;
  reflectance.width = kW;
  reflectance.height = kH;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (std::uint8_t v : x < kW / 2 ? std::array<std::uint8_t, 4>{230, 230, 225, 255}
                                       : std::array<std::uint8_t, 4>{170, 120, 110, 255})
        reflectance.rgba.push_back(v);
  const std::string png = (out_dir() / "reflectance.png").string();
  write_png(reflectance, png);
  const SurfaceReflectance surface = SurfaceReflectance::load(png, r.tables, kW, kH);
  ProjectorSettings settings;
  settings.ambient_lx = 20;
  const ProjectorView view(r.tables, c, *r.renderer);
  const ProjectorFrame frame = compensate_projector(view, r.eval, surface, settings);
  ASSERT_EQ(frame.surface_pixels, std::size_t(kW) * kH);
  EXPECT_LE(frame.too_bright, 0.05 * kW * kH + 1);

  std::vector<Rgb> radiance;
  for (const Rgb& b : r.eval.patch_radiosity) radiance.push_back(b / kPi);
  const std::vector<Rgb> corners = corner_values(r.tables, view.corners(), radiance);
  int checked = 0, red = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = std::size_t(y) * kW + x;
      red += frame.mask.pixel(x, y)[0] == 255 && frame.mask.pixel(x, y)[1] == 0;
      const std::uint8_t* m = frame.mask.pixel(x, y);
      if (m[0] != m[1] || m[1] != m[2]) continue;  // clipped: red, blue or magenta
      SurfaceSample s;
      s.reflectance = srgb_decode(
          Rgb(x < kW / 2 ? 230 : 170, x < kW / 2 ? 230 : 120, x < kW / 2 ? 225 : 110) / 255.0);
      s.ambient_lx = Rgb(20, 20, 20);
      s.full_white_lx = view.full_white_lx(i);
      const Rgb target = view.designed_radiance(i, radiance, &corners) * frame.scale;
      // The 8-bit input brackets the target: one level down shows less, one up more.
      for (int k = 0; k < 3; ++k) {
        const double q = frame.input.pixel(x, y)[k] / 255.0;
        Rgb lower(0, 0, 0), upper(1, 1, 1);
        lower[k] = std::max(0.0, q - 1 / 255.0);
        upper[k] = std::min(1.0, q + 1 / 255.0);
        EXPECT_LE(observed_radiance(s, c.output, lower)[k], target[k] * (1 + 1e-6))
            << x << "," << y;
        EXPECT_GE(observed_radiance(s, c.output, upper)[k], target[k] * (1 - 1e-6))
            << x << "," << y;
      }
      ++checked;
    }
  EXPECT_EQ(std::size_t(red), frame.too_bright);
  EXPECT_GT(checked, 0.9 * kW * kH);
}

// Last: it makes and ends its own EGL context.
TEST(Projector, HeadlessRunWritesTheImageAndTheMask) {
  ProjectorRequest r;
  r.file = test::window_room_model().string();
  r.calibration = (out_dir() / "headless.json").string();
  std::ofstream(r.calibration) << calibration_text(kEye, kTarget, kW, kH, 60, 48, 32, -0.1);
  r.surface = (out_dir() / "surface.json").string();
  std::ofstream(r.surface) << "{\n  \"wall\": \"#c8b090\",\n  \"floor\": [0.1, 0.1, 0.1]\n}\n";
  r.settings.ambient_lx = 50;
  r.eval.materials = {"wall=#ff8800"};
  r.png = (out_dir() / "projector.png").string();
  r.mask_png = (out_dir() / "projector-mask.png").string();
  r.preview_png = (out_dir() / "projector-preview.png").string();
  for (const std::string& p : {r.png, r.mask_png, r.preview_png}) std::filesystem::remove(p);
  std::ostringstream log;
  const ProjectorFrame frame = render_projector_image(r, &log);
  for (const std::string& p : {r.png, r.mask_png, r.preview_png}) {
    std::ifstream png(p, std::ios::binary);
    char magic[4] = {};
    png.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << p;
  }
  EXPECT_EQ(frame.input.width, kW);
  EXPECT_EQ(frame.surface_pixels,
            std::size_t(kW * kH));  // the wall, and the floor and ceiling at its edges
  EXPECT_GT(frame.scale, 0);
  // The wall is designed #ff8800, with no blue; the ambient light's blue on the real wall
  // can't be taken away, so every wall pixel is too dark in blue.
  EXPECT_GT(frame.too_dark, frame.surface_pixels / 2);
  EXPECT_NE(log.str().find("too bright"), std::string::npos) << log.str();

  r.surface = (out_dir() / "bad-surface.json").string();
  std::ofstream(r.surface) << "{\n  \"wal\": [0.5, 0.5, 0.5]\n}\n";
  const std::string m = message_of([&] { render_projector_image(r, nullptr); });
  EXPECT_NE(m.find("bad-surface.json:2: no material \"wal\" in the model (did you mean \"wall\"?)"),
            std::string::npos)
      << m;
}

}  // namespace
}  // namespace ca
