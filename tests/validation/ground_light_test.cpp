// The externally reflected component: the light of the ground seen through a façade opening
// (CIE 171:2006 case 5.11 geometry), at the default preset a user gets. The ground is a
// uniform Lambertian plane of luminance ρ_g (E_dh + E_sun,h)/π below the horizon, so a point
// that sees it through the opening receives ρ_g (E_dh + E_sun,h) · C, C the configuration
// factor of the part of the opening below the point's horizon (Lambert's closed form). The
// ground component is isolated as E(ρ_g) − E(0): the ground reflectance is a variable of the
// equations, and nothing else depends on it. Ceilings see the ground as a band only a few
// degrees wide, side walls see the opening at grazing angles: docs/method.md ("Ground").
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/precompute/code_scene.h"
#include "tests/validation/cie171_references.h"

namespace ca {
namespace {

using test::SceneBuilder;
using validation::configuration_factor;

constexpr double kGround = 0.3;
constexpr double kDiffuseLx = 10000;
constexpr double kTolerance = 0.02;  // of the reference

struct Opening {
  double x0, x1, sill, head;
  std::optional<double> glazing;  // its transmittance; none: an open hole
};

struct Probe {
  std::string name;
  Vec3 position, normal;
};

// The configuration factor of the opening's part below the horizon of a point (the part that
// shows the ground).
double ground_configuration_factor(const Opening& o, const Vec3& p, const Vec3& n) {
  const double top = std::clamp(p.z, o.sill, o.head);
  if (top <= o.sill) return 0;
  return configuration_factor(
      p, n, {{o.x0, 0, o.sill}, {o.x1, 0, o.sill}, {o.x1, 0, top}, {o.x0, 0, top}});
}

// A black 4 × 4 × 3 m room, the opening in its south wall (y = 0); the ceiling is meshed at
// 0.5 m (its patches are checked too), the rest coarsely.
Scene facade_room(const Opening& o, const std::vector<Probe>& probes) {
  SceneBuilder b(1.0);
  b.scene().ground_reflectance = kGround;
  const MaterialId black = b.diffuse("black", 0, false);
  const MaterialId ceiling = b.diffuse("ceiling", 0, false);
  b.set_patch_size(ceiling, 0.5);
  std::vector<double> xs{0}, zs{0};
  for (double x : {o.x0, o.x1})
    if (x > 0 && x < 4) xs.push_back(x);
  for (double z : {o.sill, o.head})
    if (z > 0 && z < 3) zs.push_back(z);
  xs.push_back(4);
  zs.push_back(3);
  b.box(xs, {0, 4}, zs, true, [&](const Vec3& n, const Vec3& c) {
    const bool in_opening = n.y > 0 && c.x > o.x0 && c.x < o.x1 && c.z > o.sill && c.z < o.head;
    if (in_opening) return MaterialId::invalid();
    return n.z < 0 ? ceiling : black;
  });
  if (o.glazing) {
    const MaterialId glass = b.glazing("glass", *o.glazing, false);
    b.quad({o.x0, 0, o.sill}, {o.x0, 0, o.head}, {o.x1, 0, o.head}, {o.x1, 0, o.sill}, glass);
  }
  for (const Probe& p : probes) b.scene().sensors.push_back({p.name, p.position, p.normal});
  return b.scene();
}

// The CIE 171 5.11 points on the ceiling and the north wall, and two on the side walls that
// see the opening at grazing angles.
std::vector<Probe> probes() {
  std::vector<Probe> out;
  const char* ceiling[] = {"G'", "H'", "I'", "J'", "K'", "L'", "M'", "N'"};
  for (int k = 0; k < 8; ++k) out.push_back({ceiling[k], {2, 3.75 - 0.5 * k, 3}, {0, 0, -1}});
  const char* wall[] = {"A", "B", "C", "D", "E", "F"};
  for (int k = 0; k < 6; ++k) out.push_back({wall[k], {2, 4, 2.75 - 0.5 * k}, {0, -1, 0}});
  out.push_back({"west", {0, 0.5, 1.2}, {1, 0, 0}});
  out.push_back({"east", {4, 1.5, 0.6}, {-1, 0, 0}});
  return out;
}

// The four stratified sample points of a patch (docs/method.md, "Direct light"): the centroids
// of its midpoint subdivision.
std::array<Vec3, 4> sample_points(const Model& model, std::size_t patch) {
  const auto& v = model.patch_vertices[patch];
  const Vec3 a = model.vertices[v[0]], b = model.vertices[v[1]], c = model.vertices[v[2]];
  const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
  return {(a + ab + ca) / 3.0, (ab + b + bc) / 3.0, (ca + bc + c) / 3.0, (ab + bc + ca) / 3.0};
}

Daylight daylight(bool sun) {
  Daylight d = test::daylight(sun ? 12 : 5, 40, 180, sun);
  d.diffuse_horizontal_lx = kDiffuseLx;
  return d;
}

void check_ground_component(const Opening& o, bool sun, const char* title) {
  const std::vector<Probe> points = probes();
  const Model model =
      run_precompute(facade_room(o, points), PrecomputeSettings::preset_named("default"), nullptr)
          .model;
  MaterialState lit = MaterialState::defaults(model), unlit = lit;
  lit.ground_reflectance = kGround;
  unlit.ground_reflectance = 0;
  const LightState light = make_light_state(model, daylight(sun), lit);
  const Evaluation with = evaluate(model, lit, light);
  const Evaluation without = evaluate(model, unlit, make_light_state(model, daylight(sun), unlit));
  // The ground's illuminance scale ρ_g (E_dh + E_sun,h) and what the opening lets through.
  const double scale =
      kGround * (light.diffuse_horizontal_lx + light.sun_horizontal_lx) * o.glazing.value_or(1.0);
  ASSERT_GT(scale, 0);

  std::printf("\n%s: ground component, DF %% of the ground's illuminance scale\n", title);
  double worst = 0;
  auto check = [&](const std::string& name, double got, double want, bool checked = true) {
    const double deviation = 100 * (got - want) / want;
    if (checked) worst = std::max(worst, std::abs(deviation));
    std::printf("  %-16s closed form %8.4f  ca-eval %8.4f  %+6.2f %%%s\n", name.c_str(),
                100 * want / scale * kGround, 100 * got / scale * kGround, deviation,
                checked ? "" : "  (not checked)");
    if (checked) {
      EXPECT_NEAR(got, want, kTolerance * want) << title << ", " << name;
    }
  };
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double want =
        scale * ground_configuration_factor(o, points[k].position, points[k].normal);
    if (want <= 0) continue;
    check(points[k].name,
          with.sensor_irradiance[k].luminance() - without.sensor_irradiance[k].luminance(), want);
  }
  // Ceiling patches: the closed form at the patch's own sample points. Within 0.3 m of the
  // façade a point sees the ground through the opening as a band narrower than one sky leaf,
  // every leaf of it partly visible, and one ray per point and leaf leaves a few per cent of
  // noise there (printed, not checked; docs/method.md, "Ground").
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    if (model.materials[model.patch_material[i]].name != "ceiling") continue;
    const bool checked = model.patch_centroid[i].y >= 0.3;
    double c = 0;
    for (const Vec3& p : sample_points(model, i))
      c += 0.25 * ground_configuration_factor(o, p, {0, 0, -1});
    // Far from the opening the band is too thin to matter: 0.2 % of the ground's scale.
    if (c < 2e-3) continue;
    const Vec3 centre = model.patch_centroid[i];
    char name[40];
    std::snprintf(name, sizeof name, "patch %.2f %.2f", centre.x, centre.y);
    check(name, with.patch_irradiance[i].luminance() - without.patch_irradiance[i].luminance(),
          scale * c, checked);
  }
  std::printf("  worst |deviation| of the checked values: %.2f %%\n", worst);
}

TEST(GroundLight, ThroughOpening2x1MatchesTheClosedFormOnCeilingAndWalls) {
  check_ground_component({1, 3, 1, 2, std::nullopt}, false, "2 x 1 m opening, sill 1 m");
}

TEST(GroundLight, ThroughGlazingScalesByTheTransmittance) {
  check_ground_component({1, 3, 1, 2, 0.7}, false, "2 x 1 m glazing, tau 0.7");
}

TEST(GroundLight, SunlitGroundAddsTheSunsHorizontalIlluminance) {
  check_ground_component({1, 3, 1, 2, std::nullopt}, true,
                         "2 x 1 m opening, CIE 12 with the sun at 40 deg");
}

TEST(GroundLight, ThroughAWideLowOpening) {
  check_ground_component({0.5, 3.5, 0.3, 2.5, std::nullopt}, false,
                         "3 x 2.2 m opening, sill 0.3 m");
}

}  // namespace
}  // namespace ca
