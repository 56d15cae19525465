// The extremes of docs/extremes.md, end to end (precompute → evaluator, and the exact reference on
// the same rows): every case finite, bounded and correct against a closed form or the
// reference, or refused with a clear message. docs/extremes.md lists the cases and numbers.
//
// Covered elsewhere and extended here, not repeated: the closed furnace (all faces emit) at
// ρ = 0 … 0.99 with and without the tail closure (radiosity_test.cpp, Furnace.*); a dark
// closed box through the all-exact path (Energy.ClosedBoxWithoutEmittersIsZeroNotNaN); the
// CIE formula at the horizon and with the sun below it (cie_sky_test.cpp); degenerate
// triangles on load (scene_test.cpp); rays far from the origin (ray_scene_test.cpp,
// form_factors_test.cpp); the monomial degree cap (equations_test.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "common/evaluation/compare.h"
#include "common/light/cie_sky.h"
#include "common/scene/example_scenes.h"
#include "tests/precompute/code_scene.h"

namespace ca {
namespace {

using test::daylight;
using test::finite_and_non_negative;
using test::kLampExitance;
using test::kLampSide;
using test::lamp_room;
using test::quick_settings;
using test::relative_difference;
using test::SceneBuilder;
using test::solve;
using test::Solved;
using test::Window;
using test::window_room;
using test::with_reflectance;

Model precompute(const Scene& scene, const PrecomputeSettings& settings) {
  return run_precompute(scene, settings, nullptr).model;
}

bool is_glazing(const Model& model, std::size_t patch) {
  return model.materials[model.patch_material[patch]].kind == MaterialKind::Glazing;
}

std::size_t material_index(const Model& model, const std::string& name) {
  for (std::size_t k = 0; k < model.materials.size(); ++k)
    if (model.materials[k].name == name) return k;
  ADD_FAILURE() << "no material " << name;
  return 0;
}

void expect_all_finite(const Model& model, const Evaluation& e) {
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    ASSERT_TRUE(finite_and_non_negative(e.patch_irradiance[i])) << "patch " << i;
    ASSERT_TRUE(finite_and_non_negative(e.patch_radiosity[i])) << "patch " << i;
  }
  for (const Rgb& s : e.sensor_irradiance) ASSERT_TRUE(finite_and_non_negative(s));
}

// Largest relative difference of the green irradiance over the opaque patches brighter than
// `floor_lx` in the reference.
double max_relative_error(const Model& model, const Evaluation& test, const Evaluation& reference,
                          double floor_lx = 0) {
  double worst = 0;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    if (is_glazing(model, i) || reference.patch_irradiance[i].g <= floor_lx) continue;
    worst = std::max(
        worst, relative_difference(test.patch_irradiance[i].g, reference.patch_irradiance[i].g));
  }
  return worst;
}

// ---------------------------------------------------------------------------------------
// ρ = 0 and ρ = 0.99 in a closed room lit by one lamp (the furnace of radiosity_test.cpp has
// every face emit; here light must travel).

// All bounces exact at the draft preset's depth (4) and the default preset's (8).
class ClosedRoom : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    PrecomputeSettings s = quick_settings();
    s.sample_points = 4;
    draft_ = new Model(precompute(lamp_room(), s));
    s.bounces = s.exact_bounces = PrecomputeSettings::preset_named("default").bounces;
    default_ = new Model(precompute(lamp_room(), s));
  }
  static void TearDownTestSuite() {
    delete draft_;
    delete default_;
  }

  // Σ A·H over the patches: every lumen the room's surfaces receive.
  static double received_flux(const Model& model, const Evaluation& e) {
    double flux = 0;
    for (std::size_t i = 0; i < model.patch_count(); ++i)
      flux += model.patch_area[i] * e.patch_irradiance[i].g;
    return flux;
  }
  static Model* draft_;
  static Model* default_;
};
Model* ClosedRoom::draft_ = nullptr;
Model* ClosedRoom::default_ = nullptr;

TEST_F(ClosedRoom, BlackRoomReceivesExactlyTheLampsFluxOnce) {
  const Model& model = *draft_;
  const Solved s = solve(model, with_reflectance(model, 0.0), daylight(5, 45, 180));
  expect_all_finite(model, s.symbolic);
  const double lamp_flux = kLampExitance * kLampSide * kLampSide;
  const double flux = received_flux(model, s.symbolic);
  std::printf("black closed room: received flux %.6g lm of the lamp's %.6g (%.2e)\n", flux,
              lamp_flux, relative_difference(flux, lamp_flux));
  EXPECT_NEAR(flux, lamp_flux, 2e-3 * lamp_flux);
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    ASSERT_EQ(s.symbolic.patch_irradiance[i], s.exact.patch_irradiance[i]) << "patch " << i;
    const bool lamp = model.materials[model.patch_material[i]].kind == MaterialKind::Emitter;
    ASSERT_EQ(s.symbolic.patch_radiosity[i].g, lamp ? kLampExitance : 0.0) << "patch " << i;
  }
}

TEST_F(ClosedRoom, NearWhiteRoomMatchesReferenceAndEnergyBalanceOnlyWithTailClosure) {
  // ρ = 0.99: after 4 bounces 96 % of the light is still travelling, after 8 still 92 %.
  const double rho = 0.99;
  const double closed_form = kLampExitance * kLampSide * kLampSide / (1 - rho);
  EvaluationOptions no_tail;
  no_tail.tail_closure = false;
  double error[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    const Model& model = k == 0 ? *draft_ : *default_;
    const MaterialState m = with_reflectance(model, rho);
    const Solved s = solve(model, m, daylight(5, 45, 180));
    const Evaluation truncated =
        evaluate(model, m, make_light_state(model, daylight(5, 45, 180), m), no_tail);
    expect_all_finite(model, s.symbolic);
    expect_all_finite(model, s.exact);
    error[k] = max_relative_error(model, s.symbolic, s.exact);
    const double without_tail = max_relative_error(model, truncated, s.exact);
    const double balance = relative_difference(received_flux(model, s.exact), closed_form);
    std::printf(
        "closed room rho 0.99, %d exact bounces: max patch error vs reference %.2e with "
        "the tail closure, %.2e without; received flux vs the closed form E A/(1-rho): "
        "%.2e (reference), %.2e (evaluator)\n",
        model.equations.exact_bounces, error[k], without_tail, balance,
        relative_difference(received_flux(model, s.symbolic), closed_form));
    EXPECT_GT(without_tail, 0.9);
    EXPECT_LT(balance, 0.005);
  }
  EXPECT_LT(error[0], 0.05);   // draft
  EXPECT_LT(error[1], 0.003);  // default
}

// ---------------------------------------------------------------------------------------
// τ = 0 and τ = 1: a 3 × 3 × 2.5 m room closed but for a 1 × 1.2 m window in its south wall.

TEST(Glazing, OpaqueGlazingLetsNoDaylightIn) {
  const Model model = precompute(window_room(Window::Glazed), quick_settings());
  MaterialState m = MaterialState::defaults(model);
  m.transmittance[material_index(model, "glass")] = 0.0;
  const Solved s = solve(model, m, daylight(12, 20, 180));
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(s.symbolic.patch_irradiance[i][c], 0.0) << "patch " << i;
      ASSERT_EQ(s.exact.patch_irradiance[i][c], 0.0) << "patch " << i;
    }
  }
}

TEST(Glazing, ClearGlazingEqualsAnOpenWindowPatchByPatch) {
  const Model glazed = precompute(window_room(Window::Glazed), quick_settings());
  const Model open = precompute(window_room(Window::Open), quick_settings());
  ASSERT_EQ(glazed.patch_count(),
            open.patch_count() + glazed.materials[material_index(glazed, "glass")].patch_count);
  MaterialState m = MaterialState::defaults(glazed);
  m.transmittance[material_index(glazed, "glass")] = 1.0;
  const Daylight d = daylight(12, 25, 170);
  const Solved g = solve(glazed, m, d);
  const Solved o = solve(open, MaterialState::defaults(open), d);
  double worst = 0, brightest = 0;
  for (std::size_t i = 0; i < open.patch_count(); ++i) {
    ASSERT_LT(glm::length(glazed.patch_centroid[i] - open.patch_centroid[i]), 1e-12)
        << "patch " << i;
    worst = std::max(worst, relative_difference(g.symbolic.patch_irradiance[i].g,
                                                o.symbolic.patch_irradiance[i].g));
    brightest = std::max(brightest, o.symbolic.patch_irradiance[i].g);
  }
  std::printf("clear glazing vs open window: max relative difference %.2e (brightest %.0f lx)\n",
              worst, brightest);
  EXPECT_GT(brightest, 1000.0);
  EXPECT_LT(worst, 1e-9);
}

// ---------------------------------------------------------------------------------------
// The sun at the zenith, on the horizon and below it; the 15 CIE skies at 0° and 90°. Two
// lone plates under the open sky, where the direct light has a closed form: a floor facing
// up (the diffuse horizontal illuminance plus the sun) and a wall facing south, which sees
// the southern half of the sky and the ground below it (the dome's octants split exactly on
// its horizon).

constexpr double kPlateReflectance = 0.5;

Scene open_plates() {
  SceneBuilder b(0.5);
  const MaterialId plate = b.diffuse("plate", kPlateReflectance);
  // The floor behind the wall's back and above it: neither sees the other.
  b.quad({0, 6, 0}, {2, 6, 0}, {2, 8, 0}, {0, 8, 0}, plate);
  b.quad({0, 5, -4}, {2, 5, -4}, {2, 5, -2}, {0, 5, -2}, plate);
  return b.scene();
}

class OpenPlates : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = new Model(precompute(open_plates(), quick_settings())); }
  static void TearDownTestSuite() { delete model_; }

  struct Expected {
    double floor;
    double wall;
  };
  // Direct sky + sun (+ ground for the wall) in closed form; no plate sees the other.
  static Expected closed_form(const LightState& light, const CieSky& sky, double ground_rho) {
    const Vec3 south(0, -1, 0);
    const double sun_h = light.sun_horizontal_lx;
    return {sky.diffuse_horizontal_illuminance() + sun_h,
            sky.plane_illuminance(south) +
                light.sun_normal_lx * std::max(0.0, glm::dot(south, light.sun_direction)) +
                ground_rho * (sky.diffuse_horizontal_illuminance() + sun_h) / 2};
  }

  // Worst relative error of floor and wall patches against the closed form.
  static std::pair<double, double> check(const Daylight& d, const char* what) {
    const MaterialState m = MaterialState::defaults(*model_);
    const LightState light = make_light_state(*model_, d, m);
    const CieSky sky(d.sky_type, d.sun_direction,
                     SkyScale::diffuse_horizontal_illuminance(d.diffuse_horizontal_lx));
    const Expected want = closed_form(light, sky, m.ground_reflectance);
    const Evaluation e = evaluate(*model_, m, light);
    const Evaluation r = reference_solve(*model_, m, light);
    double floor = 0, wall = 0;
    for (std::size_t i = 0; i < model_->patch_count(); ++i) {
      EXPECT_TRUE(finite_and_non_negative(e.patch_irradiance[i])) << what << ", patch " << i;
      EXPECT_EQ(e.patch_irradiance[i].g, r.patch_irradiance[i].g) << what << ", patch " << i;
      if (model_->patch_normal[i].z > 0.5) {
        floor = std::max(floor, relative_difference(e.patch_irradiance[i].g, want.floor));
      } else {
        wall = std::max(wall, relative_difference(e.patch_irradiance[i].g, want.wall));
      }
    }
    return {floor, wall};
  }
  static Model* model_;
};
Model* OpenPlates::model_ = nullptr;

TEST_F(OpenPlates, SunAtTheZenithAddsItsNormalIlluminanceOnce) {
  const Daylight d = daylight(12, 90, 0);
  const LightState light = make_light_state(*model_, d, MaterialState::defaults(*model_));
  ASSERT_GT(light.sun_normal_lx, 50000.0);
  const auto [floor, wall] = check(d, "sun at the zenith");
  std::printf("sun at the zenith: floor %.2e, wall %.2e from the closed form\n", floor, wall);
  EXPECT_LT(floor, 1e-6);
  EXPECT_LT(wall, 1e-6);
}

TEST_F(OpenPlates, SunOnTheHorizonAddsNothingAndStaysFinite) {
  for (double altitude : {0.0, 1e-9, 0.01}) {
    const Daylight d = daylight(12, altitude, 180);
    const LightState light = make_light_state(*model_, d, MaterialState::defaults(*model_));
    EXPECT_LT(light.sun_normal_lx, 100.0) << "altitude " << altitude;
    const auto [floor, wall] = check(d, "sun on the horizon");
    std::printf("sun at %g deg: normal %.3g lx; floor %.2e, wall %.2e from the closed form\n",
                altitude, light.sun_normal_lx, floor, wall);
    EXPECT_LT(floor, 1e-6);
    EXPECT_LT(wall, 1e-6);
  }
}

TEST_F(OpenPlates, SunBelowTheHorizonLeavesTheSkyAlone) {
  for (double altitude : {-0.01, -6.0, -90.0}) {
    const Daylight d = daylight(12, altitude, 180);
    const LightState light = make_light_state(*model_, d, MaterialState::defaults(*model_));
    EXPECT_EQ(light.sun_normal_lx, 0.0);
    EXPECT_EQ(light.sun_horizontal_lx, 0.0);
    EXPECT_TRUE(light.sun_nodes.empty());
    const auto [floor, wall] = check(d, "sun below the horizon");
    EXPECT_LT(floor, 1e-6) << "altitude " << altitude;
    EXPECT_LT(wall, 1e-6) << "altitude " << altitude;
  }
}

class CieSkies : public OpenPlates,
                 public ::testing::WithParamInterface<std::tuple<int, double>> {};

TEST_P(CieSkies, OpenPlatesMatchTheClosedForm) {
  const auto [type, altitude] = GetParam();
  const auto [floor, wall] = check(daylight(type, altitude, 200), "sky");
  std::printf("CIE sky %d, sun at %g deg: floor %.2e, wall %.2e from the closed form\n", type,
              altitude, floor, wall);
  EXPECT_LT(floor, 1e-6);
  EXPECT_LT(wall, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(TypesAtTheHorizonAndZenith, CieSkies,
                         ::testing::Combine(::testing::Range(1, 16), ::testing::Values(0.0, 90.0)),
                         [](const ::testing::TestParamInfo<std::tuple<int, double>>& p) {
                           return "type" + std::to_string(std::get<0>(p.param)) + "_sun" +
                                  std::to_string(static_cast<int>(std::get<1>(p.param)));
                         });

// ---------------------------------------------------------------------------------------
// Zero-area and sliver triangles: the scene reader drops them with a message naming the OBJ
// line and vertices; a thin but real triangle (0.01°) is kept and cut into finite patches.

class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("ca-extremes-" + name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
  }

 private:
  std::filesystem::path path_;
};

TEST(DegenerateTriangles, AreDroppedByNameAndTheRestPrecomputesFinite) {
  const TempDir dir("degenerate");
  dir.write("scene.json",
            "{\"geometry\": \"plates.obj\", \"up\": \"z\", \"patches\": {\"size\": 0.5},"
            " \"materials\": {\"plate\": {\"rgb\": [0.5, 0.5, 0.5]}}}\n");
  dir.write("plates.obj",
            "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\n"     // 1-4: a 2 m floor
            "v 3 0 0\nv 5 0 0\nv 4 0 0\nv 3 1e-8 0\n"  // 5-8: collinear, and 2 m × 10 nm
            "v 3 3 0\nv 5 3 0\nv 5 3.00035 0\n"        // 9-11: 2 m × 0.35 mm (0.01°)
            "usemtl plate\n"
            "f 1 2 3 4\n"    // line 13
            "f 5 6 7\n"      // line 14: zero area
            "f 5 6 8\n"      // line 15: sliver, 3e-7°
            "f 9 10 11\n");  // line 16: thin but real
  const Scene scene = load_scene(dir.path() / "scene.json");
  EXPECT_EQ(scene.dropped.zero_area, 1);
  EXPECT_EQ(scene.dropped.sliver, 1);
  ASSERT_EQ(scene.dropped.messages.size(), 2u);
  EXPECT_NE(scene.dropped.messages[0].find(
                "plates.obj:14: dropped a zero-area triangle (vertices 5, 6, 7"),
            std::string::npos)
      << scene.dropped.messages[0];
  EXPECT_NE(
      scene.dropped.messages[1].find("plates.obj:15: dropped a sliver triangle (vertices 5, 6, 8"),
      std::string::npos)
      << scene.dropped.messages[1];

  const PrecomputeResult result = run_precompute(scene, quick_settings(), nullptr);
  EXPECT_EQ(result.report["dropped_triangles"]["zero_area"], 1);
  EXPECT_EQ(result.report["dropped_triangles"]["sliver"], 1);
  const Model& model = result.model;
  double thin_area = 0;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    ASSERT_GT(model.patch_area[i], 0.0) << "patch " << i;
    ASSERT_NEAR(model.patch_normal[i].z, 1.0, 1e-12) << "patch " << i;
    if (model.patch_centroid[i].y > 2.5) thin_area += model.patch_area[i];
  }
  EXPECT_NEAR(thin_area, 0.5 * 2 * 0.00035, 1e-12);
  // Everything faces up under the open sky: the diffuse horizontal illuminance and the sun.
  const Daylight d = daylight(12, 40, 160);
  const Solved s = solve(model, MaterialState::defaults(model), d);
  const LightState light = make_light_state(model, d, MaterialState::defaults(model));
  const double expected = light.diffuse_horizontal_lx + light.sun_horizontal_lx;
  for (std::size_t i = 0; i < model.patch_count(); ++i)
    ASSERT_NEAR(s.symbolic.patch_irradiance[i].g, expected, 1e-6 * expected) << "patch " << i;
}

// ---------------------------------------------------------------------------------------
// A 200 m street canyon (two 200 × 12 × 10 m blocks 15 m apart and the street between them)
// at the origin and 500 km from it (UTM-sized easting and northing).

Scene canyon(const Vec3& offset) {
  SceneBuilder b(8.0, offset);
  const MaterialId facade = b.diffuse("facade", 0.5);
  const MaterialId street = b.diffuse("street", 0.2);
  auto no_bottom = [&](const Vec3& n, const Vec3&) {
    return n.z < 0 ? MaterialId::invalid() : facade;
  };
  b.box({0, 200}, {0, 12}, {0, 10}, false, no_bottom);
  b.box({0, 200}, {27, 39}, {0, 10}, false, no_bottom);
  b.quad({0, 12, 0}, {200, 12, 0}, {200, 27, 0}, {0, 27, 0}, street);
  return b.scene();
}

TEST(FarFromOrigin, BuildingAt500KmEqualsTheSameBuildingAtTheOrigin) {
  const Vec3 offset(400e3, 300e3, 0);
  const Model here = precompute(canyon({0, 0, 0}), quick_settings());
  const Model far = precompute(canyon(offset), quick_settings());
  ASSERT_EQ(here.patch_count(), far.patch_count());
  const Daylight d = daylight(12, 35, 150);
  const Solved a = solve(here, MaterialState::defaults(here), d);
  const Solved b = solve(far, MaterialState::defaults(far), d);
  double position = 0, worst = 0, worst_exact = 0;
  for (std::size_t i = 0; i < here.patch_count(); ++i) {
    position =
        std::max(position, glm::length(far.patch_centroid[i] - offset - here.patch_centroid[i]));
    ASSERT_TRUE(finite_and_non_negative(b.symbolic.patch_irradiance[i])) << "patch " << i;
    worst = std::max(worst, relative_difference(b.symbolic.patch_irradiance[i].g,
                                                a.symbolic.patch_irradiance[i].g));
    worst_exact = std::max(worst_exact, relative_difference(b.exact.patch_irradiance[i].g,
                                                            a.exact.patch_irradiance[i].g));
  }
  std::printf(
      "canyon 500 km from the origin: %zu patches, centroids within %.2e m, irradiance "
      "within %.2e (evaluator) and %.2e (reference) of the canyon at the origin\n",
      here.patch_count(), position, worst, worst_exact);
  EXPECT_LT(position, 1e-6);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_exact, 1e-6);
}

// ---------------------------------------------------------------------------------------
// 1 mm and 100 m patches in one model: a 4 mm cube of 1 mm patches on a 100 m plaza of
// 100 m patches. The cube's top sees the open sky; its sides see half the sky and, below
// their horizon, only the plaza (its edge is 48 m away, 0.002° down).

TEST(PatchSizes, MillimetreAndHundredMetrePatchesInOneModel) {
  SceneBuilder b(100.0);
  const double plaza_rho = 0.3;
  const MaterialId plaza = b.diffuse("plaza", plaza_rho);
  const MaterialId grain = b.diffuse("grain", 0.5);
  b.set_patch_size(grain, 0.001);
  b.quad({0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}, plaza);
  b.box({49.998, 50.002}, {49.998, 50.002}, {0, 0.004}, false,
        [&](const Vec3& n, const Vec3&) { return n.z < 0 ? MaterialId::invalid() : grain; });
  PrecomputeSettings settings = quick_settings();
  settings.rays = 256;
  const Model model = precompute(b.scene(), settings);
  const Daylight d = daylight(12, 40, 160);
  const MaterialState m = MaterialState::defaults(model);
  const Solved s = solve(model, m, d);
  expect_all_finite(model, s.symbolic);
  const LightState light = make_light_state(model, d, m);
  const CieSky sky(d.sky_type, d.sun_direction);
  const double horizontal = light.diffuse_horizontal_lx + light.sun_horizontal_lx;
  double smallest = 1e300, largest = 0, top = 0, side = 0, plaza_error = 0;
  std::size_t cube_patches = 0;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    smallest = std::min(smallest, model.patch_area[i]);
    largest = std::max(largest, model.patch_area[i]);
    const double h = s.symbolic.patch_irradiance[i].g;
    const Vec3& n = model.patch_normal[i];
    if (model.patch_material[i] == plaza.value) {
      plaza_error = std::max(plaza_error, relative_difference(h, horizontal));
      continue;
    }
    ++cube_patches;
    if (n.z > 0.5) {
      top = std::max(top, relative_difference(h, horizontal));
    } else {
      const double want = sky.plane_illuminance(n) +
                          light.sun_normal_lx * std::max(0.0, glm::dot(n, light.sun_direction)) +
                          plaza_rho * horizontal / 2;
      side = std::max(side, relative_difference(h, want));
    }
  }
  std::printf(
      "1 mm and 100 m patches: %zu patches (%zu on the cube), areas %.2e .. %.2e m^2; "
      "errors from the closed form: top %.2e, sides %.2e, plaza %.2e\n",
      model.patch_count(), cube_patches, smallest, largest, top, side, plaza_error);
  EXPECT_GT(cube_patches, 5u * 16);
  EXPECT_LT(smallest, 1e-6);
  EXPECT_GT(largest, 1000.0);
  EXPECT_LT(top, 1e-6);
  // Not rounding but sampling: the ground past the plaza's edge is a band 0.005° below the
  // sides' horizon, and the one ray of a leaf there that escapes past the edge counts that
  // whole leaf (unbiased, but a spike: 1.15e-3 here; 2e-11 with a black ground).
  EXPECT_LT(side, 2e-3);
  EXPECT_LT(plaza_error, 1e-3);
}

// ---------------------------------------------------------------------------------------
// 100 klx next to 10 lx: a 1 m wide, 2.5 m high corridor, open to the sky over its first
// metre, with the sun at the zenith straight down the opening; its far end gets only light
// that has bounced many times.

constexpr double kCorridorLength = 12;

Scene sunlit_corridor() {
  SceneBuilder b(0.4);
  const MaterialId wall = b.diffuse("wall", 0.6);
  b.box({0, 1}, {0, 1, kCorridorLength}, {0, 2.5}, true, [&](const Vec3& n, const Vec3& c) {
    return n.z < 0 && c.y < 1 ? MaterialId::invalid() : wall;
  });
  return b.scene();
}

TEST(DynamicRange, DimCorridorKeepsItsRelativeAccuracyNextToDirectSun) {
  // All bounces exact, at the default preset's depth (8) and the final preset's (12).
  Daylight d = daylight(12, 90, 0);
  d.sun_normal_lx = 100000;
  for (const char* preset : {"default", "final"}) {
    PrecomputeSettings settings = quick_settings();
    settings.bounces = settings.exact_bounces = PrecomputeSettings::preset_named(preset).bounces;
    const Model model = precompute(sunlit_corridor(), settings);
    const Solved s = solve(model, MaterialState::defaults(model), d);
    expect_all_finite(model, s.symbolic);
    double brightest = 0, dimmest = 1e300, dim_error = 0, bright_error = 0;
    std::size_t dim = 0;
    for (std::size_t i = 0; i < model.patch_count(); ++i) {
      const double ref = s.exact.patch_irradiance[i].g;
      const double error = relative_difference(s.symbolic.patch_irradiance[i].g, ref);
      brightest = std::max(brightest, ref);
      dimmest = std::min(dimmest, ref);
      if (ref < 100) {
        ++dim;
        dim_error = std::max(dim_error, error);
      } else {
        bright_error = std::max(bright_error, error);
      }
    }
    std::printf(
        "sunlit corridor, %d exact bounces: %.0f lx .. %.2f lx; %zu patches below "
        "100 lx, their largest relative error %.2e (%.2e above 100 lx)\n",
        settings.bounces, brightest, dimmest, dim, dim_error, bright_error);
    EXPECT_GT(brightest, 100000.0);
    EXPECT_LT(dimmest, 20.0);
    EXPECT_GT(dim, 20u);
    EXPECT_LT(dim_error, std::string(preset) == "default" ? 0.06 : 0.01) << preset;
  }
}

// ---------------------------------------------------------------------------------------
// Many editable materials. The limits are Monomial's: at most 255 variables (more is an
// InputError naming the limit) and degree 8 (symbolic bounces beyond the exact ones are
// refused beyond it; a glazing path crossing more than 8 editable panes is dropped and
// counted). Exact bounces add no degree, so the presets take any number of materials.

constexpr int kManyMaterials = 32;

std::string material_name(int k) {
  std::string name = "m";  // (GCC 12 warns falsely on "m" + std::to_string(k))
  name += std::to_string(k);
  return name;
}

// The lamp room with each of its 96 wall cells one of `materials` editable materials.
Scene many_material_room(int materials) {
  SceneBuilder b(0.3);
  std::vector<MaterialId> ids;
  for (int k = 0; k < materials; ++k) ids.push_back(b.diffuse(material_name(k), 0.5));
  const MaterialId lamp = b.emitter("lamp", kLampExitance, 0.5);
  int cell = 0;
  const std::vector<double> breaks{0, 0.5, 0.75, 1.25, 1.5, 2};
  b.box(breaks, breaks, {0, 0.5, 1, 1.5, 2}, true, [&](const Vec3& n, const Vec3& c) {
    if (n.z < 0 && std::abs(c.x - 1) < 0.3 && std::abs(c.y - 1) < 0.3) return lamp;
    return ids[static_cast<std::size_t>(cell++ % materials)];
  });
  return b.scene();
}

MaterialState random_materials(const Model& model, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> reflectance(0.02, 0.95);
  MaterialState m = MaterialState::defaults(model);
  for (Rgb& r : m.reflectance)
    r = Rgb(reflectance(random), reflectance(random), reflectance(random));
  return m;
}

TEST(ManyMaterials, ThirtyTwoEditableMaterialsEvaluateAsTheReference) {
  const PrecomputeResult r =
      run_precompute(many_material_room(kManyMaterials), quick_settings(), nullptr);
  const Model& model = r.model;
  EXPECT_EQ(model.equations.variables.size(), kManyMaterials + 1u);  // and the lamp's ρ
  EXPECT_EQ(r.report["variables"].size(), kManyMaterials + 1u);
  double worst = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Solved s = solve(model, random_materials(model, seed), daylight(5, 45, 180));
    const EvaluationError e = compare_evaluations(model, s.symbolic, s.exact);
    worst = std::max(worst, e.max_delta_e);
  }
  std::printf("%d editable materials, all bounces exact: %zu monomials, max dE00 %.3f\n",
              kManyMaterials, model.equations.monomials.size(), worst);
  EXPECT_LT(worst, 0.5);
}

bool has_warning(const nlohmann::json& report, const std::string& part) {
  for (const auto& w : report["warnings"])
    if (w.get<std::string>().find(part) != std::string::npos) return true;
  return false;
}

TEST(ManyMaterials, SymbolicBouncesWarnWhenPruningDropsTheLightOfManyMaterials) {
  // Light split over 32 materials' monomials makes every term small: each is pruned on its
  // own, so far more than the tolerance goes, and the report says so.
  PrecomputeSettings settings = quick_settings();
  settings.bounces = 3;
  settings.exact_bounces = 1;
  const PrecomputeResult r = run_precompute(many_material_room(kManyMaterials), settings, nullptr);
  const Model& model = r.model;
  const std::size_t monomials = model.equations.monomials.size();
  EXPECT_LE(monomials, 7140u);  // degree ≤ 3 in 33 variables: C(36, 3)
  const Solved s = solve(model, random_materials(model, 7), daylight(5, 45, 180));
  const EvaluationError e = compare_evaluations(model, s.symbolic, s.exact);
  const double pruned = r.report["pruned_energy_fraction"].get<double>();
  std::printf(
      "%d editable materials, bounces 2..3 symbolic at tolerance %g: %zu monomials, "
      "%.0f terms per patch, pruned energy %.1f %%, max dE00 %.2f; warning: %s\n",
      kManyMaterials, settings.tolerance, monomials,
      static_cast<double>(model.equations.patches.terms.size()) /
          static_cast<double>(model.patch_count()),
      100 * pruned, e.max_delta_e, r.report["warnings"].dump().c_str());
  EXPECT_GT(pruned, 0.01);
  EXPECT_TRUE(has_warning(r.report, "pruning dropped")) << r.report["warnings"];
  // Four materials at the same settings stay below the warning.
  const PrecomputeResult few = run_precompute(many_material_room(4), settings, nullptr);
  EXPECT_LT(few.report["pruned_energy_fraction"].get<double>(), 0.01);
  EXPECT_TRUE(few.report["warnings"].empty()) << few.report["warnings"];
}

// The window room's window behind `panes` panes of one glazing, 1 cm apart.
Scene window_behind_panes(int panes, bool editable) {
  SceneBuilder b(0.4);
  const MaterialId wall = b.diffuse("wall", 0.6);
  b.box({0, 1, 2, 3}, {0, 3}, {0, 0.8, 2.0, 2.5}, true, [&](const Vec3& n, const Vec3& c) {
    const bool window = n.y > 0 && c.x > 1 && c.x < 2 && c.z > 0.8 && c.z < 2.0;
    return window ? MaterialId::invalid() : wall;
  });
  const MaterialId glass = b.glazing("glass", 0.9, editable);
  for (int k = 0; k < panes; ++k) {
    const double y = -0.01 * k;
    b.quad({1, y, 0.8}, {1, y, 2.0}, {2, y, 2.0}, {2, y, 0.8}, glass);
  }
  return b.scene();
}

TEST(ManyMaterials, GlazingPathsBeyondDegreeEightAreDroppedWithAWarning) {
  const Daylight d = daylight(12, 20, 180);
  auto brightest = [&](const PrecomputeResult& r) {
    const Evaluation e = solve(r.model, MaterialState::defaults(r.model), d).symbolic;
    double most = 0;
    for (const Rgb& h : e.patch_irradiance) most = std::max(most, h.g);
    return most;
  };
  const PrecomputeResult editable =
      run_precompute(window_behind_panes(9, true), quick_settings(), nullptr);
  const PrecomputeResult fixed =
      run_precompute(window_behind_panes(9, false), quick_settings(), nullptr);
  std::printf(
      "9 panes of glazing: brightest patch %.0f lx with editable tau (%s paths over the "
      "degree limit), %.0f lx with the tau fixed\n",
      brightest(editable), editable.report["terms_over_degree_limit"].dump().c_str(),
      brightest(fixed));
  EXPECT_GT(editable.report["terms_over_degree_limit"].get<std::uint64_t>(), 0u);
  EXPECT_TRUE(has_warning(editable.report, "more than 8 editable factors"))
      << editable.report["warnings"];
  EXPECT_EQ(fixed.report["terms_over_degree_limit"], 0);
  EXPECT_TRUE(fixed.report["warnings"].empty());
  EXPECT_GT(brightest(fixed), 10 * brightest(editable));
}

TEST(ManyMaterials, MoreThan255EditableMaterialsIsAClearError) {
  SceneBuilder b(1.0);
  for (int k = 0; k < 256; ++k) {
    const MaterialId m = b.diffuse(material_name(k), 0.5);
    const double x = k % 16, y = k / 16;
    b.quad({x, y, 0}, {x + 1, y, 0}, {x + 1, y + 1, 0}, {x, y + 1, 0}, m);
  }
  try {
    run_precompute(b.scene(), quick_settings(), nullptr);
    ADD_FAILURE() << "256 editable materials were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "more than 255 editable materials; mark some \"editable\": false"),
              std::string::npos)
        << e.what();
  }
}

TEST(ManyMaterials, SymbolicBouncesBeyondTheDegreeLimitAreRefused) {
  PrecomputeSettings s = quick_settings();
  s.bounces = 10;
  s.exact_bounces = 1;
  try {
    s.validate();
    ADD_FAILURE() << "9 symbolic bounces were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 8 symbolic bounces"), std::string::npos)
        << e.what();
  }
  s.exact_bounces = 2;
  EXPECT_NO_THROW(s.validate());
}

// ---------------------------------------------------------------------------------------
// No openings and no emitters: a closed box in the dark, through every evaluation path.

TEST(NoLight, ClosedDarkBoxIsZeroNotNaNOnEveryPath) {
  SceneBuilder b(0.5);
  const MaterialId wall = b.diffuse("wall", 0.9);
  b.box({0, 2}, {0, 2}, {0, 2}, true, [&](const Vec3&, const Vec3&) { return wall; });
  b.scene().sensors.push_back({"centre", {1, 1, 0.8}, {0, 0, 1}});
  PrecomputeSettings symbolic = quick_settings();
  symbolic.bounces = 3;
  symbolic.exact_bounces = 1;
  for (const PrecomputeSettings& settings : {quick_settings(), symbolic}) {
    const PrecomputeResult r = run_precompute(b.scene(), settings, nullptr);
    const Model& model = r.model;
    EXPECT_EQ(model.equations.lights.size(), 0u);
    EXPECT_EQ(r.report["lights"]["total"], 0);
    EXPECT_EQ(r.report["terms_per_patch"]["total"], 0);
    EXPECT_EQ(r.report["pruned_energy_fraction"], 0.0);
    EXPECT_EQ(r.report["sky_entries"], 0);
    for (bool tail : {true, false}) {
      EvaluationOptions options;
      options.tail_closure = tail;
      const Solved s = solve(model, with_reflectance(model, 0.99), daylight(12, 90, 0), options);
      for (const Evaluation* e : {&s.symbolic, &s.exact}) {
        for (std::size_t i = 0; i < model.patch_count(); ++i)
          ASSERT_EQ(e->patch_radiosity[i], Rgb()) << "patch " << i;
        ASSERT_EQ(e->sensor_irradiance.size(), 1u);
        EXPECT_EQ(e->sensor_irradiance[0], Rgb());
      }
      const EvaluationError e = compare_evaluations(model, s.symbolic, s.exact);
      EXPECT_EQ(e.max_delta_e, 0.0);
      EXPECT_EQ(e.total_illuminance_relative, 0.0);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Float versus double accumulation (docs/extremes.md: accumulate in double, store float). The
// evaluation's sums — the sky tree, the bounce-0 terms and every exact bounce over the
// transport rows — repeated here with the accumulator as a parameter, on the same stored
// floats, against long double.

template <class Acc>
using Channels = std::array<Acc, 3>;

template <class Acc>
std::vector<Channels<Acc>> irradiance_accumulated_in(const Model& model,
                                                     const MaterialState& materials,
                                                     const LightState& light) {
  const Equations& eq = model.equations;
  const std::vector<Rgb> mono = monomial_values(model, materials);
  const std::size_t n = model.patch_count();
  std::vector<Channels<Acc>> direct(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& normal = model.patch_normal[i];
    const double sun_cos = glm::dot(normal, light.sun_direction);
    Channels<Acc> h{};
    for (std::uint64_t k = eq.patches.sky_offsets[i]; k < eq.patches.sky_offsets[i + 1]; ++k) {
      const SkyTreeEntry& e = eq.patches.sky_entries[k];
      Acc v = static_cast<Acc>(e.fraction *
                               std::max(0.0, glm::dot(normal, light.node_moment[e.node.value])));
      if (light.sun_normal_lx > 0 && sun_cos > 0 &&
          std::find(light.sun_nodes.begin(), light.sun_nodes.end(), e.node) !=
              light.sun_nodes.end())
        v += static_cast<Acc>(e.fraction * light.sun_normal_lx * sun_cos);
      for (int c = 0; c < 3; ++c) h[c] += v * static_cast<Acc>(mono[e.monomial][c]);
    }
    for (std::uint64_t k = eq.patches.terms_begin(i, 0); k < eq.patches.terms_end(i, 0); ++k) {
      const Term& t = eq.patches.terms[k];
      for (int c = 0; c < 3; ++c)
        h[c] += static_cast<Acc>(t.coefficient[c]) *
                static_cast<Acc>(light.light_values[t.light][c]) *
                static_cast<Acc>(mono[t.monomial][c]);
    }
    direct[i] = h;
  }
  std::vector<Channels<Acc>> total = direct, previous = direct;
  for (int d = 1; d <= eq.exact_bounces; ++d) {
    std::vector<Channels<Acc>> next(n);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint64_t k = model.patch_transport.offsets[i];
           k < model.patch_transport.offsets[i + 1]; ++k) {
        const TransportEntry& e = model.patch_transport.entries[k];
        const std::uint32_t m = model.patch_material[e.target];
        if (model.materials[m].kind == MaterialKind::Glazing) continue;
        for (int c = 0; c < 3; ++c)
          next[i][c] += static_cast<Acc>(e.factor[c]) * static_cast<Acc>(mono[e.glazing][c]) *
                        static_cast<Acc>(materials.reflectance[m][c]) * previous[e.target][c];
      }
      for (int c = 0; c < 3; ++c) total[i][c] += next[i][c];
    }
    previous = std::move(next);
  }
  return total;
}

TEST(Accumulation, DoubleSumsKeepTheDigitsFloatSumsLose) {
  const TempDir dir("storey");
  write_example(storey_example(2), dir.path());
  PrecomputeSettings settings = quick_settings();
  settings.rays = 32;
  const auto t0 = std::chrono::steady_clock::now();
  const Model model = precompute(load_scene(dir.path() / "scene.json"), settings);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(model.equations.exact_bounces, settings.bounces);
  const MaterialState m = MaterialState::defaults(model);
  const LightState light = make_light_state(model, daylight(12, 35, 160), m);
  const auto truth = irradiance_accumulated_in<long double>(model, m, light);
  const auto in_double = irradiance_accumulated_in<double>(model, m, light);
  const auto in_float = irradiance_accumulated_in<float>(model, m, light);
  EvaluationOptions no_tail;
  no_tail.tail_closure = false;
  const Evaluation library = evaluate(model, m, light, no_tail);
  double worst_double = 0, worst_float = 0, library_vs_double = 0;
  std::vector<double> float_errors;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    if (is_glazing(model, i) || !(truth[i][1] > 1e-3L)) continue;
    const auto t = static_cast<double>(truth[i][1]);
    worst_double = std::max(worst_double, relative_difference(in_double[i][1], t));
    const double f = relative_difference(static_cast<double>(in_float[i][1]), t);
    worst_float = std::max(worst_float, f);
    float_errors.push_back(f);
    library_vs_double = std::max(
        library_vs_double, relative_difference(library.patch_irradiance[i].g, in_double[i][1]));
  }
  std::sort(float_errors.begin(), float_errors.end());
  std::printf(
      "storey of 2 rooms, %zu patches, %zu transport entries (precompute %.1f s): "
      "largest relative accumulation error %.2e in double, %.2e in float (median %.2e)\n",
      model.patch_count(), model.patch_transport.entries.size(), seconds, worst_double, worst_float,
      float_errors[float_errors.size() / 2]);
  EXPECT_LT(library_vs_double, 1e-12);
  EXPECT_LT(worst_double, 1e-12);
  EXPECT_GT(worst_float, 100 * worst_double);
}

}  // namespace
}  // namespace ca
