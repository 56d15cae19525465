// Validation against references that share nothing with the solver (docs/validation.md):
// CIE 171:2006 test cases 5.6, 5.8, 5.9 and 5.11 built in code, precomputed, evaluated with
// the CPU evaluator and the exact reference solve, and compared at the cases' measurement
// points with closed forms (Lambert's configuration factor, the integrating-sphere
// expression) or with an independent quadrature of the CIE sky over the opening. Each test
// prints its table of deviations; docs/validation.md collects them and states where the
// geometry and the tolerances come from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "common/scene/scene.h"
#include "precompute/precompute.h"
#include "precompute/reference.h"
#include "tests/validation/cie171_references.h"

namespace ca {
namespace {

using validation::configuration_factor;
using validation::GeneralSky;
using validation::Rectangle;

// ---------------------------------------------------------------------------------------
// Scenes in code

class SceneInCode {
 public:
  SceneInCode(const std::string& name, double patch_size) {
    scene_.scene_file = name + ".json";  // no such file: the inputs hash reads nothing
    scene_.geometry_file = name + ".obj";
    scene_.patches.size = patch_size;
    scene_.ground_reflectance = 0;
  }

  MaterialId diffuse(const std::string& name, double rho, bool editable) {
    Material m;
    m.name = name;
    m.reflectance = Rgb::gray(rho);
    m.editable = editable;
    m.defined_at = FileLoc{scene_.scene_file.string(), 0};
    scene_.materials.push_back(m);
    return MaterialId(static_cast<MaterialId::Value>(scene_.materials.size() - 1));
  }

  // The quad a b c d, counter-clockwise seen from its front.
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, MaterialId m) {
    const auto first = static_cast<std::uint32_t>(scene_.mesh.positions.size());
    for (const Vec3& p : {a, b, c, d}) scene_.mesh.positions.push_back(p);
    const FaceId face(next_face_++);
    scene_.mesh.triangles.push_back({{first, first + 1, first + 2}, m, face, 0});
    scene_.mesh.triangles.push_back({{first, first + 2, first + 3}, m, face, 0});
  }

  // The six faces of the box spanned by the outer breaks, facing inwards, cut on every break
  // of every axis (so neighbouring faces share whole edges). `cell(normal, centre)` gives the
  // material of a cell, or invalid() for an opening.
  using Cell = std::function<MaterialId(const Vec3& normal, const Vec3& centre)>;
  void room(const std::vector<double>& xs, const std::vector<double>& ys,
            const std::vector<double>& zs, const Cell& cell) {
    const std::vector<double>* axes[3] = {&xs, &ys, &zs};
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        Vec3 normal(0);
        normal[axis] = side == 0 ? 1 : -1;  // into the room
        const double at = side == 0 ? axes[axis]->front() : axes[axis]->back();
        const std::vector<double>& us = *axes[u];
        const std::vector<double>& vs = *axes[v];
        for (std::size_t i = 0; i + 1 < us.size(); ++i) {
          for (std::size_t j = 0; j + 1 < vs.size(); ++j) {
            const auto corner = [&](std::size_t a, std::size_t b) {
              Vec3 p(0);
              p[axis] = at;
              p[u] = us[a];
              p[v] = vs[b];
              return p;
            };
            const Vec3 p00 = corner(i, j), p10 = corner(i + 1, j), p11 = corner(i + 1, j + 1),
                       p01 = corner(i, j + 1);
            const MaterialId m = cell(normal, 0.25 * (p00 + p10 + p11 + p01));
            if (!m.valid()) continue;
            // (u, v, axis) is right-handed, so p00 p10 p11 p01 faces +axis.
            if (side == 0)
              quad(p00, p10, p11, p01, m);
            else
              quad(p00, p01, p11, p10, m);
          }
        }
      }
    }
  }

  void sensor(const std::string& name, const Vec3& position, const Vec3& normal) {
    scene_.sensors.push_back({name, position, glm::normalize(normal)});
  }

  Scene& scene() { return scene_; }

 private:
  Scene scene_;
  FaceId::Value next_face_ = 0;
};

// ---------------------------------------------------------------------------------------
// Measuring and reporting

struct Point {
  std::string name;
  Vec3 position;
  Vec3 normal;
  double reference = 0;  // in the unit of the table
};

struct Tolerance {
  double relative = 0;
  double absolute = 0;  // floor for small references, same unit as the reference
  double of(double reference) const { return std::max(relative * std::abs(reference), absolute); }
};

// Sensor illuminance (lux) of the evaluator and of the exact reference solve.
struct SensorValues {
  std::vector<double> evaluator, exact;
};

SensorValues sensor_values(const Model& model, const MaterialState& materials, const Daylight& d) {
  const LightState light = make_light_state(model, d, materials);
  const Evaluation symbolic = evaluate(model, materials, light);
  const Evaluation exact = reference_solve(model, materials, light);
  SensorValues v;
  for (std::size_t k = 0; k < model.sensors.size(); ++k) {
    v.evaluator.push_back(symbolic.sensor_irradiance[k].luminance());
    v.exact.push_back(exact.sensor_irradiance[k].luminance());
  }
  return v;
}

// Prints the table of one comparison and checks every point (evaluator and reference solve)
// against its tolerance. `scale` turns lux into the table's unit.
void compare(const std::string& title, const std::string& unit, const std::vector<Point>& points,
             const SensorValues& values, double scale, const Tolerance& tolerance) {
  std::printf("\n%s\n", title.c_str());
  std::printf("  %-6s %-20s %-12s %12s %12s %12s %9s %9s\n", "point", "position (m)", "normal",
              ("ref " + unit).c_str(), "evaluator", "exact", "dev eval", "dev exact");
  double worst = 0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Point& p = points[k];
    const double e = values.evaluator[k] * scale;
    const double x = values.exact[k] * scale;
    const double ref = p.reference;
    const auto dev = [&](double v) { return ref != 0 ? 100 * (v - ref) / ref : 0.0; };
    char pos[64], nrm[32];
    std::snprintf(pos, sizeof pos, "%.2f %.2f %.2f", p.position.x, p.position.y, p.position.z);
    std::snprintf(nrm, sizeof nrm, "%+.0f %+.0f %+.0f", p.normal.x, p.normal.y, p.normal.z);
    std::printf("  %-6s %-20s %-12s %12.5g %12.5g %12.5g %+8.2f%% %+8.2f%%\n", p.name.c_str(), pos,
                nrm, ref, e, x, dev(e), dev(x));
    worst = std::max(worst, std::abs(dev(e)));
    EXPECT_NEAR(e, ref, tolerance.of(ref)) << title << ", point " << p.name << " (evaluator)";
    EXPECT_NEAR(x, ref, tolerance.of(ref)) << title << ", point " << p.name << " (reference solve)";
  }
  std::printf("  worst |deviation| of the evaluator: %.2f %%\n", worst);
}

void add_sensors(SceneInCode& s, const std::vector<Point>& points) {
  for (const Point& p : points) s.sensor(p.name, p.position, p.normal);
}

// The precompute, saying what was modelled (the tables' context).
Model precompute(const Scene& scene, const PrecomputeSettings& settings, const char* what) {
  Model model = run_precompute(scene, settings, nullptr).model;
  std::printf(
      "\n%s: %zu patches (size %.2f m), %zu sensors, sky leaf level %d, %d form-factor "
      "rays, %d rays per sky leaf and sensor\n",
      what, model.patch_count(), settings.patch_size.value_or(scene.patches.size),
      model.sensors.size(), settings.sky_level, settings.rays, settings.sensor_rays);
  return model;
}

// A CIE sky without the sun's own light (the sun position still shapes the sky).
Daylight sky_only_daylight(int sky, const Vec3& sun) {
  Daylight d;
  d.sky_type = sky;
  d.sun_direction = sun;
  d.sun = false;
  d.diffuse_horizontal_lx = 10000;
  return d;
}

Vec3 sun_at(double altitude_deg, double azimuth_deg) {
  const double a = altitude_deg * kDegree, z = azimuth_deg * kDegree;
  return {std::cos(a) * std::sin(z), std::cos(a) * std::cos(z), std::sin(a)};
}

// A black room: only the openings and the sky (and the ground) light its sensors, so a
// coarse patching is enough; the sky and the ground are resolved finely instead.
PrecomputeSettings daylight_settings() {
  PrecomputeSettings s = PrecomputeSettings::preset_named("final");
  s.bounces = 1;
  s.exact_bounces = 1;
  s.rays = 16;          // the transport rows carry nothing in a black room
  s.sample_points = 1;  // patches: irrelevant to the sensors here
  s.sky_level = 6;      // leaves of ≈1°
  s.sensor_rays = 64;   // jittered rays per leaf and sensor
  return s;
}

// Per point: 2 % of the reference or 0.1 DF points, whichever is larger. CIE 171 sets no
// limits; this is the error budget of the method at these settings, worked out before the
// runs (docs/validation.md): ≈1° sky leaves with 64 jittered rays per sensor, or 16,384
// stratified form-factor rays, stay below 1.5 % at 3σ at every point of these cases.
constexpr Tolerance kExactReferenceTolerance{0.02, 0.1};

// ---------------------------------------------------------------------------------------
// 5.6 Light reflection over diffuse surfaces: a uniformly lit Lambertian surface S2 of
// reflectance ρ gives a point the illuminance ρ·E·C, C the point's configuration factor to
// S2. S2 is a 4 × 4 m horizontal square lit by the sun at the zenith (E = 10 klx) and
// nothing else (sky 1e-6 lx, ground black); the points are vertical ones along one edge of
// S2 (where a black wall S1-v would stand: it would only block, so it is left out) and
// downward-facing ones 3 m above it.

TEST(CIE171, Case5_6_ReflectionOverDiffuseSurfaceMatchesConfigurationFactor) {
  SceneInCode s("cie171-5.6", 0.5);
  const MaterialId s2 = s.diffuse("S2", 0.5, true);
  s.quad({0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, s2);
  const std::vector<Vec3> s2_polygon = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}};
  std::vector<Point> points;
  const char* vertical[] = {"A", "B", "C", "D", "E"};
  for (int k = 0; k < 5; ++k)  // at y = 0, x = 2, facing S2
    points.push_back({vertical[k], {2, 0, 0.5 + 0.5 * k}, {0, 1, 0}, 0});
  points.push_back({"F", {0.5, 0, 1.0}, {0, 1, 0}, 0});
  const char* horizontal[] = {"G", "H", "I", "J"};
  const Vec3 above[] = {{2, 2, 3}, {1, 1, 3}, {0.25, 2, 3}, {0.25, 0.25, 3}};
  for (int k = 0; k < 4; ++k) points.push_back({horizontal[k], above[k], {0, 0, -1}, 0});
  for (Point& p : points) p.reference = configuration_factor(p.position, p.normal, s2_polygon);
  add_sensors(s, points);

  PrecomputeSettings settings = PrecomputeSettings::preset_named("default");
  settings.rays = 16384;  // the sensors' form-factor rows are the quantity measured here
  settings.sky_level = 4;
  const Model model = precompute(s.scene(), settings, "CIE 171 5.6");

  for (double rho : {0.2, 0.5, 0.8}) {
    MaterialState m = MaterialState::defaults(model);
    m.reflectance[s2.value] = Rgb::gray(rho);
    m.ground_reflectance = 0;
    Daylight d;
    d.sky_type = 5;
    d.sun_direction = {0, 0, 1};
    d.sun_normal_lx = 10000;
    d.diffuse_horizontal_lx = 1e-6;
    const SensorValues v = sensor_values(model, m, d);
    // The table's unit: E / (ρ·E_S2), which is the configuration factor.
    compare("CIE 171 5.6, rho(S2) = " + std::to_string(rho).substr(0, 3) +
                ": E / (rho * E_S2) against the configuration factor C",
            "C", points, v, 1 / (rho * 10000), Tolerance{0.02, 0.001});
  }
}

// ---------------------------------------------------------------------------------------
// 5.8 Internal reflected component in a cube: 4 × 4 × 4 m, every surface of reflectance ρ,
// an isotropic point source of Φ = 10,000 lm at the centre. The standard's reference is the
// integrating-sphere expression E_ind = Φ ρ / (S_T (1 − ρ)) (S_T = 96 m²) at every point.
// It is exact for the area mean of the indirect illuminance in any closed room of uniform ρ
// (all flux is absorbed: Φ = (1 − ρ) Σ A H), but a cube is no sphere: pointwise the indirect
// light keeps part of the non-uniformity of the first reflection. Written E_ind(p) =
// Σ_k ρ^k F_k(p), every bounce has the area mean Φ/S_T and each bounce smooths the last, so
// a point's relative departure from the expression lies between 0 and that of the first
// bounce, d1(p) = F_1(p) S_T / Φ − 1. F_1 is integrated here independently (the point
// source's direct illuminance times the point-to-point kernel over the five faces the point
// sees); the test checks the solver's first bounce against it, the area mean against the
// expression, and every point against the band [min(0, d1), max(0, d1)] widened by the 2 %
// of the exact references.

constexpr double kCubeFlux = 10000;

// F_1(p): the indirect illuminance of the first reflection per unit ρ.
double cube_first_bounce(const Point& p) {
  const Vec3 source(2, 2, 2);
  const double intensity = kCubeFlux / (4 * kPi);
  double total = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      Vec3 nq(0);
      nq[axis] = side == 0 ? 1 : -1;
      const double at = side == 0 ? 0 : 4;
      if (std::abs(p.position[axis] - at) < 1e-9 && glm::dot(nq, p.normal) > 0.5) continue;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto integrand = [&](double a, double b) {
        Vec3 q(0);
        q[axis] = at;
        q[u] = a;
        q[v] = b;
        const Vec3 to_source = source - q;
        const double ds = glm::length(to_source);
        const double direct = intensity * glm::dot(nq, to_source) / (ds * ds * ds);
        const Vec3 d = q - p.position;
        const double r2 = glm::dot(d, d);
        const double kernel = std::max(0.0, glm::dot(p.normal, d)) *
                              std::max(0.0, -glm::dot(nq, d)) / (kPi * r2 * r2);
        return direct * kernel;
      };
      total += validation::integrate_2d(integrand, 0, 4, 0, 4, 1e-6);
    }
  }
  return total;
}

// Indirect illuminance at the sensors and over the patches: E(ρ) − E(ρ = 0).
struct CubeIndirect {
  std::vector<double> evaluator, exact;  // per sensor
  double mean = 0, mean_exact = 0;       // area mean over the patches
};

CubeIndirect cube_indirect(const Model& model, MaterialId wall, double rho) {
  MaterialState lit = MaterialState::defaults(model);
  lit.reflectance[wall.value] = Rgb::gray(rho);
  MaterialState black = lit;
  black.reflectance[wall.value] = Rgb::gray(0);
  const Daylight d = sky_only_daylight(5, {0, 0, 1});  // no opening: the sky sees nothing
  const LightState light = make_light_state(model, d, lit);
  const Evaluation with = evaluate(model, lit, light), exact = reference_solve(model, lit, light);
  const Evaluation direct = evaluate(model, black, make_light_state(model, d, black));
  CubeIndirect out;
  double area = 0;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    const double a = model.patch_area[i], e0 = direct.patch_irradiance[i].luminance();
    area += a;
    out.mean += a * (with.patch_irradiance[i].luminance() - e0);
    out.mean_exact += a * (exact.patch_irradiance[i].luminance() - e0);
  }
  out.mean /= area;
  out.mean_exact /= area;
  for (std::size_t k = 0; k < model.sensors.size(); ++k) {
    const double e0 = direct.sensor_irradiance[k].luminance();
    out.evaluator.push_back(with.sensor_irradiance[k].luminance() - e0);
    out.exact.push_back(exact.sensor_irradiance[k].luminance() - e0);
  }
  return out;
}

TEST(CIE171, Case5_8_InternalReflectedComponentInCube) {
  SceneInCode s("cie171-5.8", 0.25);
  const MaterialId wall = s.diffuse("cube", 0.5, true);
  s.room({0, 4}, {0, 4}, {0, 4}, [&](const Vec3&, const Vec3&) { return wall; });
  s.scene().lights.push_back({"source", {2, 2, 2}, kCubeFlux, {1, 1, 1}, nullptr});
  std::vector<Point> points = {
      {"floor-c", {2, 2, 0}, {0, 0, 1}, 0},       {"floor-e", {2, 0.25, 0}, {0, 0, 1}, 0},
      {"floor-k", {0.25, 0.25, 0}, {0, 0, 1}, 0}, {"wall-c", {0, 2, 2}, {1, 0, 0}, 0},
      {"wall-lo", {0, 2, 0.25}, {1, 0, 0}, 0},    {"ceil-c", {2, 2, 4}, {0, 0, -1}, 0},
      {"ceil-k", {3.75, 3.75, 4}, {0, 0, -1}, 0}};
  add_sensors(s, points);

  PrecomputeSettings settings = PrecomputeSettings::preset_named("final");
  settings.rays = 256;
  settings.sky_level = 2;  // closed: the sky and the ground (its mirror) are never seen
  settings.transfer_level = 2;
  const Model model = precompute(s.scene(), settings, "CIE 171 5.8");
  const double uniform = kCubeFlux / 96;  // Φ / S_T

  // The first reflection: ρ → 0 (ρ = 1e-3 leaves ρ·F_2/F_1 ≈ 0.1 % of higher bounces).
  constexpr double kSmall = 1e-3;
  const CubeIndirect first = cube_indirect(model, wall, kSmall);
  std::vector<double> d1;
  for (Point& p : points) {
    p.reference = cube_first_bounce(p);
    d1.push_back(p.reference / uniform - 1);
  }
  compare(
      "CIE 171 5.8, first reflection F_1 = E_ind / rho (rho -> 0, lx per unit rho) against "
      "an independent quadrature",
      "lx", points, {first.evaluator, first.exact}, 1 / kSmall, kExactReferenceTolerance);

  for (double rho : {0.2, 0.5, 0.8}) {
    const CubeIndirect ind = cube_indirect(model, wall, rho);
    const double formula = uniform * rho / (1 - rho);
    std::printf(
        "\nCIE 171 5.8, rho = %.1f: rho*Phi/(S_T(1-rho)) = %.3f lx; area mean of the "
        "indirect illuminance %.3f lx (evaluator, %+.2f %%), %.3f lx (exact, %+.2f %%)\n",
        rho, formula, ind.mean, 100 * (ind.mean / formula - 1), ind.mean_exact,
        100 * (ind.mean_exact / formula - 1));
    EXPECT_NEAR(ind.mean, formula, 0.01 * formula) << "rho " << rho;
    EXPECT_NEAR(ind.mean_exact, formula, 0.01 * formula) << "rho " << rho;
    std::printf("  %-8s %12s %12s %12s %9s %9s   %s\n", "point", "ref lx", "evaluator", "exact",
                "dev eval", "dev exact", "band [min(0,d1), max(0,d1)] +- 2 %");
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double dev = ind.evaluator[k] / formula - 1, dev_exact = ind.exact[k] / formula - 1;
      const double lo = std::min(0.0, d1[k]) - 0.02, hi = std::max(0.0, d1[k]) + 0.02;
      std::printf("  %-8s %12.4g %12.4g %12.4g %+8.2f%% %+8.2f%%   [%+.1f %%, %+.1f %%]\n",
                  points[k].name.c_str(), formula, ind.evaluator[k], ind.exact[k], 100 * dev,
                  100 * dev_exact, 100 * lo, 100 * hi);
      EXPECT_GE(dev, lo) << "rho " << rho << ", point " << points[k].name;
      EXPECT_LE(dev, hi) << "rho " << rho << ", point " << points[k].name;
      EXPECT_GE(dev_exact, lo) << "rho " << rho << ", point " << points[k].name;
      EXPECT_LE(dev_exact, hi) << "rho " << rho << ", point " << points[k].name;
    }
  }
}

// ---------------------------------------------------------------------------------------
// 5.9 Sky component under a roof opening: a black 4 × 4 × 3 m room with an unglazed,
// centred opening in the roof; SC = E / E_h (%) on the floor and on the south wall.

struct SkyCase {
  int type;
  Vec3 sun;
  const char* name;
};
const SkyCase kSkies[] = {{5, {0, 0, 1}, "CIE 5 (uniform)"},
                          {1, {0, 0, 1}, "CIE 1 (overcast, steep gradation)"},
                          {12, sun_at(30, 180), "CIE 12 (clear, sun 30 deg S, sun excluded)"}};

// SC (%) at a point through a rectangle under a sky, by quadrature (the uniform sky also
// in closed form: SC = 100·C).
double sky_component(const Point& p, const Rectangle& opening, const SkyCase& sky) {
  const GeneralSky g = GeneralSky::type(sky.type, sky.sun);
  const double eh = g.horizontal_ratio();
  const double e = validation::illuminance_through(
      p.position, p.normal, opening, [&](const Vec3& w) { return g.relative_luminance(w); }, 1e-9);
  return 100 * e / eh;
}

void run_roof_opening(double width) {
  SceneInCode s("cie171-5.9", 1.0);
  const MaterialId black = s.diffuse("black", 0, false);
  const double o0 = 2 - width / 2, o1 = 2 + width / 2;
  std::vector<double> xs = {0, 4}, ys = {0, 4};
  if (width < 4) xs = ys = {0, o0, o1, 4};
  s.room(xs, ys, {0, 3}, [&](const Vec3& n, const Vec3& c) {
    const bool in_opening = n.z < 0 && c.x > o0 && c.x < o1 && c.y > o0 && c.y < o1;
    return in_opening ? MaterialId::invalid() : black;
  });
  const Rectangle opening{{o0, o0, 3}, {width, 0, 0}, {0, width, 0}};
  std::vector<Point> points;
  const char* wall[] = {"A", "B", "C", "D", "E", "F"};
  for (int k = 0; k < 6; ++k)  // south wall, x = 2, from the top down
    points.push_back({wall[k], {2, 0, 2.75 - 0.5 * k}, {0, 1, 0}, 0});
  const char* floor[] = {"G", "H", "I", "J", "K", "L", "M", "N"};
  for (int k = 0; k < 8; ++k)  // floor, x = 1 (off the axis), from the south wall north
    points.push_back({floor[k], {1, 0.25 + 0.5 * k, 0}, {0, 0, 1}, 0});
  add_sensors(s, points);
  const Model model = precompute(s.scene(), daylight_settings(), "CIE 171 5.9");

  for (const SkyCase& sky : kSkies) {
    std::vector<Point> rows = points;
    for (Point& p : rows) {
      p.reference = sky_component(p, opening, sky);
      if (sky.type == 5) {  // the quadrature against Lambert's closed form
        const double closed = 100 * configuration_factor(p.position, p.normal, opening.polygon());
        EXPECT_NEAR(p.reference, closed, 1e-6 * std::max(closed, 1.0)) << "point " << p.name;
      }
    }
    MaterialState m = MaterialState::defaults(model);
    m.ground_reflectance = 0;
    const SensorValues v = sensor_values(model, m, sky_only_daylight(sky.type, sky.sun));
    char title[160];
    std::snprintf(title, sizeof title,
                  "CIE 171 5.9, roof opening %.0f x %.0f m, %s: sky component SC (%%)", width,
                  width, sky.name);
    compare(title, "SC %", rows, v, 100 / 10000.0, kExactReferenceTolerance);
  }
}

TEST(CIE171, Case5_9_SkyComponentUnderRoofOpening1x1) { run_roof_opening(1); }
TEST(CIE171, Case5_9_SkyComponentUnderRoofOpening4x4) { run_roof_opening(4); }

// ---------------------------------------------------------------------------------------
// 5.11 Sky and externally reflected components through a façade opening: a black
// 4 × 4 × 3 m room, an unglazed opening centred in the south wall (y = 0), an infinite
// ground of reflectance 0.2 and uniform luminance ρ_g·E_h/π. Points on the north wall
// (SC + ERC), on the floor (SC) and on the ceiling (ERC only, independent of the sky).

struct FacadeOpening {
  double width, height, sill;
};

void run_facade_opening(const FacadeOpening& o) {
  constexpr double kGround = 0.2;
  SceneInCode s("cie171-5.11", 1.0);
  s.scene().ground_reflectance = kGround;
  const MaterialId black = s.diffuse("black", 0, false);
  const double x0 = 2 - o.width / 2, x1 = 2 + o.width / 2, z0 = o.sill, z1 = o.sill + o.height;
  std::vector<double> xs = {0}, zs = {0};
  for (double x : {x0, x1})
    if (x > 0 && x < 4) xs.push_back(x);
  for (double z : {z0, z1})
    if (z > 0 && z < 3) zs.push_back(z);
  xs.push_back(4);
  zs.push_back(3);
  s.room(xs, {0, 4}, zs, [&](const Vec3& n, const Vec3& c) {
    const bool in_opening = n.y > 0 && c.x > x0 && c.x < x1 && c.z > z0 && c.z < z1;
    return in_opening ? MaterialId::invalid() : black;
  });
  std::vector<Point> points;
  const char* wall[] = {"A", "B", "C", "D", "E", "F"};
  for (int k = 0; k < 6; ++k)  // north wall, x = 2, from the top down, facing the opening
    points.push_back({wall[k], {2, 4, 2.75 - 0.5 * k}, {0, -1, 0}, 0});
  const char* floor[] = {"G", "H", "I", "J", "K", "L", "M", "N"};
  for (int k = 0; k < 8; ++k) points.push_back({floor[k], {2, 0.25 + 0.5 * k, 0}, {0, 0, 1}, 0});
  const char* ceiling[] = {"G'", "H'", "I'", "J'", "K'", "L'", "M'", "N'"};
  for (int k = 0; k < 8; ++k) points.push_back({ceiling[k], {2, 0.25 + 0.5 * k, 3}, {0, 0, -1}, 0});
  add_sensors(s, points);
  const Model model = precompute(s.scene(), daylight_settings(), "CIE 171 5.11");

  for (const SkyCase& sky : kSkies) {
    const GeneralSky g = GeneralSky::type(sky.type, sky.sun);
    const double eh = g.horizontal_ratio();
    // Above the horizon the sky, below it the ground: L_g / L_z = ρ_g (E_h / L_z) / π.
    const auto radiance = [&](const Vec3& w) {
      return w.z > 0 ? g.relative_luminance(w) : kGround * eh / kPi;
    };
    std::vector<Point> rows = points;
    for (Point& p : rows) {
      // Split the opening at the point's horizon so each part's integrand is smooth.
      double e = 0;
      const double zh = std::clamp(p.position.z, z0, z1);
      for (auto [lo, hi] : {std::pair{z0, zh}, std::pair{zh, z1}}) {
        if (hi - lo <= 0) continue;
        const Rectangle part{{x0, 0, lo}, {o.width, 0, 0}, {0, 0, hi - lo}};
        e += validation::illuminance_through(p.position, p.normal, part, radiance, 1e-9);
      }
      p.reference = 100 * e / eh;
      if (sky.type == 5) {  // uniform sky: SC + ERC = 100 (C_above + ρ_g C_below)
        const Rectangle above{{x0, 0, zh}, {o.width, 0, 0}, {0, 0, z1 - zh}};
        const Rectangle below{{x0, 0, z0}, {o.width, 0, 0}, {0, 0, zh - z0}};
        double closed = 0;
        if (z1 > zh) closed += configuration_factor(p.position, p.normal, above.polygon());
        if (zh > z0)
          closed += kGround * configuration_factor(p.position, p.normal, below.polygon());
        EXPECT_NEAR(p.reference, 100 * closed, 1e-6 * std::max(100 * closed, 1.0))
            << "point " << p.name;
      }
    }
    MaterialState m = MaterialState::defaults(model);
    m.ground_reflectance = kGround;
    const SensorValues v = sensor_values(model, m, sky_only_daylight(sky.type, sky.sun));
    char title[200];
    std::snprintf(title, sizeof title,
                  "CIE 171 5.11, facade opening %.0f x %.0f m (sill %.0f m), %s: SC + ERC (%%)",
                  o.width, o.height, o.sill, sky.name);
    compare(title, "DF %", rows, v, 100 / 10000.0, kExactReferenceTolerance);
  }
}

TEST(CIE171, Case5_11_SkyAndExternallyReflectedThroughFacadeOpening2x1) {
  run_facade_opening({2, 1, 1});
}
TEST(CIE171, Case5_11_SkyAndExternallyReflectedThroughFacadeOpening4x3) {
  run_facade_opening({4, 3, 0});
}

// ---------------------------------------------------------------------------------------
// The daylight factor of examples/window-room under the CIE overcast sky (CIE general sky 1;
// the traditional CIE overcast sky of Moon and Spencer, which the BRE formula assumes, is not
// one of the 15 general skies: its zenith/horizon ratio is 3 against 2.99 for type 1), on a
// 0.5 m grid at the work plane (0.85 m), against the BRE split-flux estimate of the mean
// (Littlefair; BRE Digest 310, BR 209): DF = T·W·θ / (A (1 − R²)) %, with the room's own
// glazing transmittance T, glazed area W, visible sky angle θ (90°: the glazing sits in the
// outer face of the wall and nothing obstructs it), total area A of the interior surfaces
// (the window included) and their area-weighted luminous reflectance R.

// The band: the formula is an integrating-sphere estimate for a plain room; we hold the
// simulated mean to within 25 % of it (stated before the first run; docs/validation.md says
// why and that no published accuracy figure for the formula could be retrieved here).
constexpr double kSplitFluxBand = 0.25;

TEST(SplitFlux, WindowRoomMeanDaylightFactorWithinBandOfBreEstimate) {
  Scene scene = load_scene(std::string(CA_SOURCE_DIR) + "/examples/window-room/scene.json");
  scene.sensors.clear();
  // Model coordinates: x 0.25..4.75 (west to east), z 0.25..3.75 (north to the window wall).
  constexpr int kColumns = 10, kRows = 8;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {
      const Vec3 model_point(0.25 + 0.5 * c, 0.85, 0.25 + 0.5 * r);
      char name[16];
      std::snprintf(name, sizeof name, "g%d-%d", r, c);
      scene.sensors.push_back({name, model_to_world_point(scene, model_point),
                               model_to_world_direction(scene, {0, 1, 0})});
    }
  }
  PrecomputeSettings settings = PrecomputeSettings::preset_named("draft");
  settings.patch_size = 0.5;  // the jamb keeps its own 0.1 m
  settings.rays = 256;
  settings.sensor_rays = 4;
  const Model model = precompute(scene, settings, "Window room");

  MaterialState m = MaterialState::defaults(model);
  const Daylight d = sky_only_daylight(1, {0, 0, 1});
  const SensorValues v = sensor_values(model, m, d);
  const double eh = d.diffuse_horizontal_lx;  // no sun: E_h is the sky's

  std::printf(
      "\nWindow room, CIE sky 1, work plane 0.85 m: daylight factor (%%), evaluator "
      "(window wall at the bottom)\n        ");
  for (int c = 0; c < kColumns; ++c) std::printf(" x=%4.2f", 0.25 + 0.5 * c);
  std::printf("\n");
  double mean = 0, mean_exact = 0, lowest = 1e9;
  for (int r = 0; r < kRows; ++r) {
    std::printf("  z=%4.2f", 0.25 + 0.5 * r);
    for (int c = 0; c < kColumns; ++c) {
      const std::size_t k = static_cast<std::size_t>(r * kColumns + c);
      const double df = 100 * v.evaluator[k] / eh;
      std::printf(" %6.2f", df);
      mean += df;
      mean_exact += 100 * v.exact[k] / eh;
      lowest = std::min(lowest, df);
    }
    std::printf("\n");
  }
  mean /= kRows * kColumns;
  mean_exact /= kRows * kColumns;

  // The BRE inputs from the model itself.
  double area = 0, reflected = 0, glazed = 0, tau = 0;
  for (const ModelMaterial& mat : model.materials) {
    if (mat.name == "facade") continue;  // the outside of the building
    area += mat.area_m2;
    if (mat.kind == MaterialKind::Glazing) {
      glazed += mat.area_m2;
      tau = mat.transmittance;  // glazing reflects nothing in this model: R counts it as 0
    } else {
      reflected += mat.area_m2 * mat.reflectance.luminance();
    }
  }
  const double r = reflected / area, theta = 90;
  const double bre = tau * glazed * theta / (area * (1 - r * r));
  std::printf(
      "  mean DF %.3f %% (evaluator), %.3f %% (exact); minimum %.3f %%, uniformity "
      "%.2f\n  BRE: T %.2f, W %.3f m2, theta %.0f deg, A %.3f m2, R %.3f -> DF %.3f %%; "
      "mean / BRE = %.3f\n",
      mean, mean_exact, lowest, lowest / mean, tau, glazed, theta, area, r, bre, mean / bre);
  EXPECT_NEAR(mean / bre, 1, kSplitFluxBand);
  EXPECT_NEAR(mean_exact / bre, 1, kSplitFluxBand);
}

}  // namespace
}  // namespace ca
