// ca-pathtrace on its own (docs/pathtrace.md, "Validation"): closed forms that share nothing
// with the radiosity solver. Every run is seeded and small; each check allows 4 standard
// errors of the estimate itself (plus a small floor where a closed form is itself rounded),
// and also requires that standard error to be small, so a check can fail and is not flaky.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <memory>
#include <sstream>

#include "common/base/error.h"
#include "common/file/hdr_image.h"
#include "common/light/cie_sky.h"
#include "precompute/pathtrace/camera.h"
#include "precompute/pathtrace/environment.h"
#include "precompute/pathtrace/integrator.h"
#include "precompute/pathtrace/point_estimates.h"
#include "precompute/pathtrace/render.h"
#include "precompute/pathtrace/request.h"
#include "precompute/pathtrace/tables.h"
#include "precompute/pathtrace/tracer_scene.h"
#include "tests/common/photometry_files.h"
#include "tests/input_error_message.h"
#include "tests/precompute/code_scene.h"
#include "tests/validation/cie171_references.h"

namespace ca::pathtrace {
namespace {

using test::SceneBuilder;

// Every cell of a box the same material.
SceneBuilder::CellMaterial all(MaterialId m) {
  return [m](const Vec3&, const Vec3&) { return m; };
}

// Everything one trace needs, alive together (the integrator refers to the others).
struct Tracer {
  Tracer(const Scene& s, const Daylight& d, double ground, const MaterialState* state = nullptr)
      : scene(s),
        tracer(scene, 2),
        environment(d, ground),
        integrator(tracer,
                   SurfaceMaterials::from(
                       scene, state ? *state : MaterialState::defaults(flag_model(scene))),
                   environment, point_sources(scene)) {}
  Scene scene;
  TracerScene tracer;
  Environment environment;
  Integrator integrator;
};

EstimateSettings fixed(std::uint64_t samples, std::uint64_t seed = 7, int threads = 2) {
  EstimateSettings s;
  s.samples = samples;
  s.seed = seed;
  s.threads = threads;
  return s;
}

// A daylight that lights nothing: the tracer needs a sky, so a faint one, no sun.
Daylight dark() {
  Daylight d;
  d.sky_type = 1;
  d.sun = false;
  d.diffuse_horizontal_lx = 1e-9;
  return d;
}

Daylight sunlit(int sky, double altitude_deg, double azimuth_deg, double sun_lx, bool sun = true) {
  Daylight d = test::daylight(sky, altitude_deg, azimuth_deg, sun);
  d.sun_normal_lx = sun_lx;
  d.diffuse_horizontal_lx = 10000;
  return d;
}

// |estimate − reference| within 4σ (plus `floor` × reference), and σ below `max_rel`.
void expect_estimate(const PointEstimate& e, double reference, double max_rel, double floor,
                     const std::string& what) {
  const double y = e.mean.luminance();
  std::printf("  %-40s %12.6g vs %12.6g  %+7.3f %%  (stderr %.3f %%, %llu samples)\n", what.c_str(),
              y, reference, 100 * (y / reference - 1), 100 * e.stderr_luminance / reference,
              static_cast<unsigned long long>(e.samples));
  EXPECT_NEAR(y, reference, 4 * e.stderr_luminance + floor * std::abs(reference))
      << what << ": stderr " << e.stderr_luminance << ", " << e.samples << " samples";
  EXPECT_LT(e.stderr_luminance, max_rel * std::abs(reference)) << what;
}

// A tiny triangle far below, so that an otherwise empty scene has something to build.
Scene open_field() {
  SceneBuilder b(1.0);
  const MaterialId m = b.diffuse("speck", 0.5);
  b.quad({0, 0, -1000}, {0.01, 0, -1000}, {0.01, 0.01, -1000}, {0, 0.01, -1000}, m);
  return b.scene();
}

// ---- Furnace: a closed box whose every face emits M and reflects ρ has B = M / (1 − ρ)
// everywhere, so every point's irradiance is B and every surface's luminance B / π.

TEST(PathTrace, FurnaceIrradianceIsExitanceOverOneMinusRho) {
  for (const double rho : {0.5, 0.9}) {
    for (const Vec3& size : {Vec3(2, 2, 2), Vec3(5, 3, 2.5)}) {
      SceneBuilder b(1.0);
      const MaterialId glow = b.emitter("glow", 100, rho);
      b.box({0, size.x}, {0, size.y}, {0, size.z}, true, all(glow));
      Scene s = b.scene();
      s.sensors.push_back({"centre-up", 0.5 * size, {0, 0, 1}});
      s.sensors.push_back({"corner-tilted", {0.1, 0.2, 0.3}, glm::normalize(Vec3(1, 1, 1))});
      s.sensors.push_back({"on-floor", {0.5 * size.x, 0.3 * size.y, 0}, {0, 0, 1}});
      const Tracer t(s, dark(), 0);
      const auto e = estimate_sensors(t.integrator, t.scene.sensors, fixed(16384), nullptr);
      const double b_exact = 100 / (1 - rho);
      for (std::size_t i = 0; i < e.size(); ++i)
        expect_estimate(e[i], b_exact, 0.01, 0,
                        "rho " + std::to_string(rho) + " sensor " + t.scene.sensors[i].name);
    }
  }
}

TEST(PathTrace, FurnaceSurfaceLuminanceIsRadiosityOverPi) {
  const double rho = 0.9;
  SceneBuilder b(1.0);
  const MaterialId glow = b.emitter("glow", 50, rho);
  b.box({0, 3}, {0, 2}, {0, 2}, true, all(glow));
  const Tracer t(b.scene(), dark(), 0);
  const std::vector<Probe> probes = {{"floor", {1, 1, 0}, {0, 0, 1}, 1},
                                     {"wall", {0, 1, 1}, {1, 0, 0}, 2},
                                     {"ceiling-corner", {2.9, 1.9, 2}, {0, 0, -1}, 3}};
  std::vector<std::uint32_t> triangles;
  for (const Probe& p : probes) triangles.push_back(probe_triangle(t.tracer, t.scene, p, "p.csv"));
  const auto e = estimate_probes(t.integrator, probes, triangles, fixed(16384), nullptr);
  for (std::size_t i = 0; i < e.size(); ++i)
    expect_estimate(e[i], 50 / (1 - rho) / kPi, 0.01, 0, probes[i].name);
}

// ---- The open sky: a horizontal sensor gets E_dh + E_sun sin(altitude); a tilted one the
// sky's plane illuminance (an independent quadrature in common/light/cie_sky.h), the sun's cosine
// and the ground's (1 − n_z)/2 ρ_g (E_dh + E_sun,h).

TEST(PathTrace, UnobstructedSkyIlluminanceForAll15Types) {
  const Scene s = open_field();
  for (int type = 1; type <= 15; ++type) {
    const double altitude = 15 + 4 * type, azimuth = 24.0 * type;
    const Daylight d = sunlit(type, altitude, azimuth, 50000);
    Scene with = s;
    with.sensors.push_back({"up", {0, 0, 0}, {0, 0, 1}});
    const Vec3 tilted = glm::normalize(Vec3(std::sin(type * 1.0), std::cos(type * 1.0), 0.3));
    with.sensors.push_back({"tilted", {0, 0, 0}, tilted});
    const double rho_g = 0.1 + 0.02 * type;
    const Tracer t(with, d, rho_g);
    const auto e = estimate_sensors(t.integrator, t.scene.sensors, fixed(8192, 11 + type), nullptr);
    const Vec3 sun = t.environment.sun_direction();
    const double e_sun_h = 50000 * sun.z;
    expect_estimate(e[0], 10000 + e_sun_h, 0.01, 1e-4, "type " + std::to_string(type) + " up");
    const CieSky sky(type, sun, SkyScale::diffuse_horizontal_illuminance(10000));
    const double reference = sky.plane_illuminance(tilted) +
                             50000 * std::max(0.0, glm::dot(tilted, sun)) +
                             0.5 * (1 - tilted.z) * rho_g * (10000 + e_sun_h);
    expect_estimate(e[1], reference, 0.01, 1e-4, "type " + std::to_string(type) + " tilted");
  }
}

// ---- CIE 171:2006 case 5.6: a 4 × 4 m Lambertian square of reflectance ρ lit by the sun at
// the zenith (10 klx) gives a point ρ·E·C, C its configuration factor to the square.

TEST(PathTrace, Cie171Case5_6ReflectionMatchesConfigurationFactor) {
  SceneBuilder b(1.0);
  const double rho = 0.5;
  const MaterialId s2 = b.diffuse("S2", rho);
  b.quad({0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, s2);
  Scene s = b.scene();
  for (int k = 0; k < 5; ++k) s.sensors.push_back({"v", {2, 0, 0.5 + 0.5 * k}, {0, 1, 0}});
  s.sensors.push_back({"G", {2, 2, 3}, {0, 0, -1}});
  s.sensors.push_back({"J", {0.25, 0.25, 3}, {0, 0, -1}});
  Daylight d = sunlit(5, 90, 0, 10000);
  d.diffuse_horizontal_lx = 1e-6;
  const Tracer t(s, d, 0);
  const auto e = estimate_sensors(t.integrator, t.scene.sensors, fixed(32768), nullptr);
  const std::vector<Vec3> polygon = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}};
  for (std::size_t i = 0; i < e.size(); ++i) {
    const Sensor& p = t.scene.sensors[i];
    const double reference =
        rho * 10000 * validation::configuration_factor(p.position, p.normal, polygon);
    // No direct sun: the points facing down do not see it, the vertical ones get it at 90°.
    expect_estimate(e[i], reference, 0.02, 0, "point " + std::to_string(i));
  }
}

// ---- CIE 171 case 5.8: a closed 4 m cube of reflectance ρ with an isotropic source Φ at its
// centre. The area mean of the indirect illuminance is Φ ρ / (S_T (1 − ρ)) exactly.

TEST(PathTrace, Cie171Case5_8AreaMeanOfIndirectLightMatchesIntegratingSphere) {
  for (const double rho : {0.2, 0.5, 0.8}) {
    SceneBuilder b(1.0);
    const MaterialId wall = b.diffuse("cube", rho);
    b.box({0, 4}, {0, 4}, {0, 4}, true, all(wall));
    Scene s = b.scene();
    const double flux = 10000;
    s.lights.push_back({"source", {2, 2, 2}, flux, {1, 1, 1}, nullptr});
    const Tracer t(s, dark(), 0);
    // One sample: a uniform point on the six faces, its irradiance minus the source's direct
    // light there (I cos / r², nothing in the way).
    const auto e = estimate_points(
        1, StreamKind::Probe,
        [&](std::size_t, Sampler& sampler) {
          const int face = std::min(5, static_cast<int>(6 * sampler.next()));
          const int axis = face / 2;
          const Vec2 u = sampler.next2();
          Vec3 p(0), n(0);
          p[axis] = face % 2 == 0 ? 0 : 4;
          n[axis] = face % 2 == 0 ? 1 : -1;
          p[(axis + 1) % 3] = 4 * u.x;
          p[(axis + 2) % 3] = 4 * u.y;
          const Vec3 v = Vec3(2, 2, 2) - p;
          const double r2 = glm::dot(v, v);
          const double direct = flux / (4 * kPi) * glm::dot(n, v) / (r2 * std::sqrt(r2));
          return t.integrator.irradiance(p, n, sampler) - Rgb::gray(direct);
        },
        fixed(32768), "cube", nullptr);
    const double reference = flux * rho / (96 * (1 - rho));
    expect_estimate(e[0], reference, 0.01, 0, "rho " + std::to_string(rho));
  }
}

// ---- Form factors of unit squares with a Lambertian emitter: the mean irradiance of a black
// receiver is M F (parallel at distance 1: F = 0.19982; perpendicular with a common edge:
// F = 0.20004).

PointEstimate mean_irradiance_on_unit_square(const Scene& s, const Vec3& corner, const Vec3& u,
                                             const Vec3& v, const Vec3& normal) {
  const Tracer t(s, dark(), 0);
  return estimate_points(
      1, StreamKind::Probe,
      [&](std::size_t, Sampler& sampler) {
        const Vec2 r = sampler.next2();
        return t.integrator.irradiance(corner + u * r.x + v * r.y, normal, sampler);
      },
      fixed(65536), "square", nullptr)[0];
}

TEST(PathTrace, ParallelAndPerpendicularUnitSquaresMatchFormFactors) {
  for (const double exitance : {1000.0, 37.0}) {
    {
      SceneBuilder b(1.0);
      const MaterialId lamp = b.emitter("lamp", exitance, 0);
      const MaterialId black = b.diffuse("black", 0);
      b.quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, lamp);  // faces down
      b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, black);
      expect_estimate(
          mean_irradiance_on_unit_square(b.scene(), {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}),
          0.19982 * exitance, 0.01, 5e-5, "parallel");
    }
    {
      SceneBuilder b(1.0);
      const MaterialId lamp = b.emitter("lamp", exitance, 0);
      const MaterialId black = b.diffuse("black", 0);
      b.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, lamp);  // x = 0, faces +x
      b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, black);
      expect_estimate(
          mean_irradiance_on_unit_square(b.scene(), {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}),
          0.20004 * exitance, 0.01, 5e-5, "perpendicular");
    }
  }
}

// ---- A point light over a black floor: E = Φ/(4π) cos θ / r², at any offset.

TEST(PathTrace, PointLightFollowsInverseSquareCosineLaw) {
  SceneBuilder b(1.0);
  const MaterialId black = b.diffuse("floor", 0);
  b.quad({-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}, black);
  Scene s = b.scene();
  const double flux = 1200, height = 2.5;
  s.lights.push_back({"bulb", {0.3, -0.2, height}, flux, {1, 1, 1}, nullptr});
  for (const double x : {0.0, 0.7, 2.0, 6.0})
    s.sensors.push_back({"x", {0.3 + x, -0.2 + 0.5 * x, 0}, {0, 0, 1}});
  const Tracer t(s, dark(), 0);
  const auto e = estimate_sensors(t.integrator, t.scene.sensors, fixed(64), nullptr);
  for (std::size_t i = 0; i < e.size(); ++i) {
    const Vec3 v = t.scene.lights[0].position - t.scene.sensors[i].position;
    const double r = glm::length(v);
    const double reference = flux / (4 * kPi) * (v.z / r) / (r * r);
    // Exact but for the rays' start off the floor (1e-4 m here, 70 m from the centre).
    EXPECT_NEAR(e[i].mean.luminance(), reference, 2e-4 * reference) << "sensor " << i;
    EXPECT_LT(e[i].stderr_luminance, 1e-6 * reference) << "sensor " << i;  // rounding only
  }
}

// The same law for a photometric downlight aimed at a wall: I(C, γ) from the analytic
// distribution its IES table samples, within 0.5 %.
TEST(PathTrace, PhotometricLightFollowsItsDistribution) {
  SceneBuilder b(1.0);
  const MaterialId black = b.diffuse("wall", 0);
  b.quad({0, -50, -50}, {0, 50, -50}, {0, 50, 50}, {0, -50, 50}, black);  // x = 0, facing +x
  Scene s = b.scene();
  const auto f = test::cosine_downlight(700, 0.5);
  auto luminaire = std::make_shared<const LuminaireDistribution>(
      Photometry::parse_ies(test::ies_text(test::steps(0, 180, 5), test::steps(0, 180, 1), f, -1),
                            "spot.ies"),
      Vec3(-1, 0, 0), Vec3(0, 0, 1));
  const Vec3 lamp(2, 0.5, 1.5);
  s.lights.push_back({"spot", lamp, luminaire->table().luminaire_flux_lm(), {1, 1, 1}, luminaire});
  for (const Vec3 at : {Vec3(0, 0.5, 1.5), Vec3(0, 1.5, 2.5), Vec3(0, -1, 0.5), Vec3(0, 3, 1.5)})
    s.sensors.push_back({"wall", at, {1, 0, 0}});
  const Tracer t(s, dark(), 0);
  const auto e = estimate_sensors(t.integrator, t.scene.sensors, fixed(16), nullptr);
  const Vec3 c0(0, 0, 1), c90 = glm::cross(Vec3(1, 0, 0), c0);  // up × C0, up = −nadir
  for (std::size_t i = 0; i < e.size(); ++i) {
    const Vec3 d = t.scene.sensors[i].position - lamp;
    const double r = glm::length(d);
    const double gamma = std::acos(-d.x / r) / kDegree;
    const double c = std::atan2(glm::dot(d, c90), glm::dot(d, c0)) / kDegree;
    const double reference = f(c, gamma) * (-d.x / r) / (r * r);
    EXPECT_NEAR(e[i].mean.luminance(), reference, 0.005 * reference) << "sensor " << i;
  }
}

// ---- Symmetry: a room with a centred window under a sky and sun due south gives mirrored
// sensors (x ↔ 3 − x) the same illuminance.

TEST(PathTrace, SymmetricRoomGivesSymmetricSensors) {
  Scene s = test::window_room(test::Window::Glazed, 0.8);
  for (const double x : {0.6, 1.2})
    for (const double y : {0.8, 2.0}) {
      s.sensors.push_back({"west", {x, y, 0.85}, {0, 0, 1}});
      s.sensors.push_back({"east", {3 - x, y, 0.85}, {0, 0, 1}});
    }
  const Tracer t(s, sunlit(12, 35, 180, 60000), 0.2);
  const auto e = estimate_sensors(t.integrator, t.scene.sensors, fixed(65536), nullptr);
  for (std::size_t i = 0; i < e.size(); i += 2) {
    const double a = e[i].mean.luminance(), c = e[i + 1].mean.luminance();
    const double sigma = std::hypot(e[i].stderr_luminance, e[i + 1].stderr_luminance);
    EXPECT_NEAR(a, c, 4 * sigma) << "pair " << i / 2;
    EXPECT_LT(sigma, 0.025 * a) << "pair " << i / 2;
  }
}

// ---- Glazing passes light straight with its transmittance: in a black room lit only through
// its window, the same seed gives τ times the open window's values.

TEST(PathTrace, GlazingScalesLightThroughABlackRoomByTau) {
  for (const double tau : {0.3, 0.8}) {
    Scene open = test::window_room(test::Window::Open);
    Scene glazed = test::window_room(test::Window::Glazed, tau);
    for (Scene* s : {&open, &glazed}) {
      for (Material& m : s->materials)
        if (m.kind == MaterialKind::Diffuse) m.reflectance = Rgb::gray(0);
      s->sensors.push_back({"desk", {1.5, 1.0, 0.85}, {0, 0, 1}});
      s->sensors.push_back({"wall", {2.9, 1.5, 1.2}, {-1, 0, 0}});
    }
    const Daylight d = sunlit(9, 30, 200, 40000);
    const Tracer a(open, d, 0), b(glazed, d, 0);
    const auto eo = estimate_sensors(a.integrator, a.scene.sensors, fixed(2048), nullptr);
    const auto eg = estimate_sensors(b.integrator, b.scene.sensors, fixed(2048), nullptr);
    for (std::size_t i = 0; i < eo.size(); ++i) {
      ASSERT_GT(eo[i].mean.luminance(), 0);
      EXPECT_NEAR(eg[i].mean.luminance(), tau * eo[i].mean.luminance(),
                  1e-9 * eo[i].mean.luminance());
    }
  }
}

// ---- Determinism: the same seed gives the same bits for 1 and 3 threads; another seed not.

TEST(PathTrace, SameSeedSameResultForAnyThreadCount) {
  Scene s = test::window_room(test::Window::Glazed);
  s.sensors.push_back({"desk", {1.5, 1.0, 0.85}, {0, 0, 1}});
  s.sensors.push_back({"back", {1.5, 2.5, 0.85}, {0, 0, 1}});
  const Tracer t(s, sunlit(12, 40, 170, 50000), 0.2);
  EstimateSettings one, three;
  one.seed = three.seed = 5;
  one.threads = 1;
  three.threads = 3;
  one.target_error = three.target_error = 0.03;
  const auto a = estimate_sensors(t.integrator, t.scene.sensors, one, nullptr);
  const auto b = estimate_sensors(t.integrator, t.scene.sensors, three, nullptr);
  EstimateSettings other = three;
  other.seed = 6;
  const auto c = estimate_sensors(t.integrator, t.scene.sensors, other, nullptr);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].samples, b[i].samples);
    EXPECT_EQ(a[i].mean, b[i].mean);
    EXPECT_NE(a[i].mean, c[i].mean);
    EXPECT_LE(a[i].relative_error(), 0.03);
  }
}

// ---- Error control: rounds until the target, with the worst error in the progress line.

TEST(PathTrace, TargetErrorRoundsReportTheirWorstError) {
  Scene s = test::window_room(test::Window::Glazed);
  s.sensors.push_back({"desk", {1.5, 1.0, 0.85}, {0, 0, 1}});
  const Tracer t(s, sunlit(5, 30, 180, 0, false), 0.2);
  for (const double target : {0.05, 0.02}) {
    EstimateSettings settings;
    settings.target_error = target;
    settings.min_samples = 64;
    std::ostringstream log;
    const auto e = estimate_sensors(t.integrator, t.scene.sensors, settings, &log);
    EXPECT_LE(e[0].relative_error(), target);
    // Not far past it either: the rounds are sized from the error so far.
    EXPECT_GT(e[0].relative_error(), 0.5 * target) << e[0].samples << " samples";
    EXPECT_NE(log.str().find("sensors, round 2, worst error"), std::string::npos) << log.str();
  }
}

// ---- The ca-eval flags apply to the scene; materials the precompute keeps fixed may change.

TEST(PathTrace, EvalFlagsApplyToSceneMaterials) {
  Scene s = test::window_room(test::Window::Glazed);
  s.materials[0].editable = false;  // "wall"
  EvalRequest r;
  r.materials = {"wall=0.1,0.2,0.3"};
  r.transmittances = {"glass=0.5"};
  const MaterialState m = r.material_state(flag_model(s));
  EXPECT_EQ(m.reflectance[0], Rgb(0.1, 0.2, 0.3));
  EXPECT_EQ(m.transmittance[s.find_material("glass")->value], 0.5);
  r.materials = {"nosuch=0.1,0.2,0.3"};
  EXPECT_NE(
      test::message_of([&] { r.material_state(flag_model(s)); }).find("no material \"nosuch\""),
      std::string::npos);
}

// ---- The camera is the viewer's: a pixel's ray projects back onto that pixel through
// glm::lookAt and glm::perspective / glm::ortho (viewer/camera.cpp's matrices).

TEST(PathTrace, CameraRaysProjectBackOntoTheirPixels) {
  const Scene s = test::window_room(test::Window::Glazed);
  const int w = 320, h = 200;
  const double aspect = double(w) / h;
  for (const char* kind : {"perspective", "plan", "elevation-east"}) {
    ViewSpec view;
    view.kind = kind;
    view.fov_y_deg = 50;
    const PinholeCamera cam(s, view, w, h);
    const glm::dmat4 v = glm::lookAt(cam.eye(), cam.target(), cam.up());
    const glm::dmat4 p = cam.orthographic()
                             ? glm::ortho(-cam.half_height() * aspect, cam.half_height() * aspect,
                                          -cam.half_height(), cam.half_height(), 0.01, 1000.0)
                             : glm::perspective(cam.fov_y_deg() * kDegree, aspect, 0.02, 1000.0);
    for (const Vec2& px : {Vec2(0.5, 0.5), Vec2(160, 100), Vec2(300.25, 17.75)}) {
      const CameraRay r = cam.ray(px.x, px.y);
      const glm::dvec4 clip = p * v * glm::dvec4(r.origin + 3.0 * r.direction, 1.0);
      const Vec2 back((clip.x / clip.w + 1) * 0.5 * w, (1 - clip.y / clip.w) * 0.5 * h);
      EXPECT_NEAR(back.x, px.x, 1e-6) << kind;
      EXPECT_NEAR(back.y, px.y, 1e-6) << kind;
    }
  }
  // The default perspective looks at the window from inside the room (y > 0), horizontally.
  const PinholeCamera def(s, ViewSpec{}, w, h);
  EXPECT_NEAR(def.target().y, 0, 1e-9);
  EXPECT_GT(def.eye().y, 1);
  EXPECT_NEAR(def.eye().z, def.target().z, 1e-9);
}

// ---- Images: RGBE round trip, an .hdr read back, an .exr with its magic number.

TEST(PathTrace, ImageOfFurnaceIsUniformRadiosityInHdrAndExr) {
  SceneBuilder b(1.0);
  const MaterialId glow = b.emitter("glow", 100, 0.5);
  b.box({0, 3}, {0, 3}, {0, 3}, true, all(glow));
  const Tracer t(b.scene(), dark(), 0);
  ViewSpec view;
  view.eye = Vec3(1.5, 0.5, 1.5);
  view.target = Vec3(1.5, 3, 1.2);
  ImageSettings settings;
  settings.width = 24;
  settings.height = 16;
  settings.samples_per_pixel = 64;
  const PinholeCamera cam(t.scene, view, settings.width, settings.height);
  const HdrImage image = render_image(t.integrator, cam, settings, nullptr);
  const std::size_t pixels = image.rgb.size() / 3;
  double sum = 0;
  for (std::size_t i = 0; i < pixels; ++i)
    sum += Rgb(image.rgb[3 * i], image.rgb[3 * i + 1], image.rgb[3 * i + 2]).luminance();
  const double mean = sum / static_cast<double>(pixels);
  EXPECT_NEAR(mean, 200 / kPi, 0.02 * 200 / kPi);
  const auto dir = std::filesystem::path(CA_BINARY_DIR) / "test-output" / "pathtrace";
  std::filesystem::create_directories(dir);
  write_hdr_image(image, dir / "furnace.hdr", "--image");
  const HdrImage back = read_rgbe(dir / "furnace.hdr");
  ASSERT_EQ(back.width, image.width);
  ASSERT_EQ(back.height, image.height);
  for (std::size_t i = 0; i < image.rgb.size(); ++i)
    EXPECT_NEAR(back.rgb[i], image.rgb[i], 0.01 * image.rgb[i]);
  write_hdr_image(image, dir / "furnace.exr", "--image");
  std::ifstream exr(dir / "furnace.exr", std::ios::binary);
  unsigned char magic[4] = {};
  exr.read(reinterpret_cast<char*>(magic), 4);
  EXPECT_EQ(magic[0], 0x76);
  EXPECT_EQ(magic[1], 0x2f);
  EXPECT_EQ(magic[2], 0x31);
  EXPECT_EQ(magic[3], 0x01);
}

// ---- Bad input.

std::filesystem::path write_text(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::path(CA_BINARY_DIR) / "test-output" / "pathtrace";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

TEST(PathTrace, ProbeFileErrorsNameTheLine) {
  EXPECT_NE(test::message_of([&] {
              read_probes(write_text("p1.csv", "a,b\n"));
            }).find("p1.csv:1: expected the header"),
            std::string::npos);
  EXPECT_NE(test::message_of([&] {
              read_probes(write_text("p2.csv", "x,y,z,nx,ny,nz\n1,2,3,0,0,1\n1,2,zz,0,0,1\n"));
            }).find("p2.csv:3: z: \"zz\" is not a number"),
            std::string::npos);
  EXPECT_NE(test::message_of([&] {
              read_probes(write_text("p3.csv", "name,x,y,z,nx,ny,nz\nq,1,2,3,0,0,0\n"));
            }).find("p3.csv:2: the normal is zero"),
            std::string::npos);
  const auto ok =
      read_probes(write_text("p4.csv", "# probes\nname,x,y,z,nx,ny,nz\nq,1,2,3,0,0,2\n"));
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].name, "q");
  EXPECT_EQ(ok[0].normal, Vec3(0, 0, 1));
  // A probe in the air is refused with its line.
  const Tracer t(test::window_room(test::Window::Glazed), dark(), 0);
  EXPECT_NE(test::message_of([&] {
              probe_triangle(t.tracer, t.scene, Probe{"air", {1, 1, 1}, {0, 0, 1}, 9}, "p.csv");
            }).find("p.csv:9: probe \"air\": no surface"),
            std::string::npos);
  EXPECT_NE(
      test::message_of([&] {
        probe_triangle(t.tracer, t.scene, Probe{"pane", {1.5, 0, 1.4}, {0, 1, 0}, 4}, "p.csv");
      }).find("lies on glazing"),
      std::string::npos);
}

TEST(PathTrace, ContradictoryFlagsAreRefused) {
  auto message = [](auto change) {
    PathTraceRequest r;
    r.scene_file = "x.json";
    r.sensors_csv = "s.csv";
    change(r);
    return test::message_of([&] { r.check(); });
  };
  EXPECT_NE(message([](PathTraceRequest& r) { r.eval.no_tail = true; }).find("--no-tail"),
            std::string::npos);
  EXPECT_NE(message([](PathTraceRequest& r) { r.target_error = 0; }).find("--target-error"),
            std::string::npos);
  EXPECT_NE(message([](PathTraceRequest& r) { r.probes_csv = "p.csv"; }).find("--probe-out"),
            std::string::npos);
  EXPECT_NE(message([](PathTraceRequest& r) { r.image = "a.png"; }).find(".hdr"),
            std::string::npos);
  EXPECT_NE(message([](PathTraceRequest& r) { r.sensors_csv.clear(); }).find("nothing to do"),
            std::string::npos);
  EXPECT_NE(message([](PathTraceRequest& r) { r.samples = 0; }).find("--samples"),
            std::string::npos);
}

}  // namespace
}  // namespace ca::pathtrace
