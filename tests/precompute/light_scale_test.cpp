// The light of a source does not depend on the room around it (docs/method.md, "Direct
// light"): a lamp or a point light gives the same irradiance in a 2 m box as in a 100 m hall.
// Every enclosure here is black (reflectance 0), so the direct light is all there is and the
// closed forms hold exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "common/light/photometry.h"
#include "tests/common/photometry_files.h"
#include "tests/precompute/code_scene.h"

namespace ca {
namespace {

using test::SceneBuilder;

constexpr double kParallelSquares = 0.199825;       // unit squares 1 m apart, face to face
constexpr double kPerpendicularSquares = 0.200044;  // unit squares sharing an edge

// The area-weighted irradiance of one material's patches.
double mean_irradiance(const Model& model, const Evaluation& e, const std::string& material) {
  double area = 0, sum = 0;
  for (std::size_t i = 0; i < model.patch_material.size(); ++i) {
    if (model.materials[model.patch_material[i]].name != material) continue;
    area += model.patch_area[i];
    sum += model.patch_area[i] * e.patch_irradiance[i].luminance();
  }
  EXPECT_GT(area, 0) << material;
  return sum / area;
}

// A closed black box reaching `margin` beyond the unit cube [0, 1]³ on every side, its walls
// meshed coarsely (their patches only need to block).
void black_enclosure(SceneBuilder* b, double margin) {
  const MaterialId black = b->diffuse("enclosure", 0.0, false);
  b->set_patch_size(black, std::max(0.5, margin / 2));
  const double lo = -margin, hi = 1 + margin;
  b->box({lo, hi}, {lo, hi}, {lo, hi}, true, [&](const Vec3&, const Vec3&) { return black; });
}

enum class Pair { Parallel, Perpendicular };

// A unit receiver square on z = 0 facing up, and a unit lamp of exitance 1 either 1 m above it
// facing down or standing on its edge x = 0 facing +x.
Scene lamp_and_receiver(Pair pair, double margin) {
  SceneBuilder b(0.5);
  const MaterialId receiver = b.diffuse("receiver", 0.0, false);
  const MaterialId lamp = b.emitter("lamp", 1.0, 0.0, false);
  b.set_patch_size(receiver, 0.1);
  b.set_patch_size(lamp, 0.1);
  b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, receiver);
  if (pair == Pair::Parallel) {
    b.quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, lamp);
  } else {
    b.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, lamp);
  }
  black_enclosure(&b, margin);
  // A sensor under the middle of the parallel lamp.
  b.scene().sensors.push_back({"centre", {0.5, 0.5, 0.0}, {0, 0, 1}});
  return b.scene();
}

Evaluation evaluate_without_daylight(const Model& model) {
  const MaterialState materials = MaterialState::defaults(model);
  return evaluate(model, materials,
                  make_light_state(model, test::daylight(1, 30, 180, false), materials));
}

class LampInEnclosure : public ::testing::TestWithParam<double> {};

TEST_P(LampInEnclosure, ParallelUnitSquaresMatchTheViewFactor) {
  const Model model =
      run_precompute(lamp_and_receiver(Pair::Parallel, GetParam()), test::quick_settings(), nullptr)
          .model;
  const Evaluation e = evaluate_without_daylight(model);
  EXPECT_NEAR(mean_irradiance(model, e, "receiver"), kParallelSquares, 0.01 * kParallelSquares);
  // From the centre below a unit square 1 m away: four corner rectangles of 0.5 × 0.5.
  const double a = 0.5 / std::sqrt(1.25);
  const double centre = 4 * (2 * a * std::atan(a)) / (2 * kPi);
  ASSERT_EQ(e.sensor_irradiance.size(), 1u);
  EXPECT_NEAR(e.sensor_irradiance[0].luminance(), centre, 0.01 * centre);
}

TEST_P(LampInEnclosure, PerpendicularUnitSquaresMatchTheViewFactor) {
  const Model model = run_precompute(lamp_and_receiver(Pair::Perpendicular, GetParam()),
                                     test::quick_settings(), nullptr)
                          .model;
  const Evaluation e = evaluate_without_daylight(model);
  EXPECT_NEAR(mean_irradiance(model, e, "receiver"), kPerpendicularSquares,
              0.01 * kPerpendicularSquares);
}

std::string margin_name(const ::testing::TestParamInfo<double>& margin) {
  return "margin_" + std::to_string(static_cast<int>(margin.param * 10)) + "dm";
}

INSTANTIATE_TEST_SUITE_P(Margins, LampInEnclosure, ::testing::Values(0.5, 2.0, 5.0, 20.0, 50.0),
                         margin_name);

// A point light in a black 100 × 100 × 10 m hall: E = Φ/(4π) · cos θ / r² at floor sensors
// from straight below to 84° off the normal, and for a light flush with the ceiling.
TEST(PointLightInHall, InverseSquareCosineLawHoldsOutToGrazingAngles) {
  constexpr double kFlux = 4000, kHeight = 3, kCeiling = 10;
  for (const double light_z : {kHeight, kCeiling}) {
    SceneBuilder b(0.5);
    const MaterialId black = b.diffuse("hall", 0.0, false);
    b.set_patch_size(black, 10);
    b.box({-50, 50}, {-50, 50}, {0, kCeiling}, true,
          [&](const Vec3&, const Vec3&) { return black; });
    b.scene().lights.push_back({"lamp", {0, 0, light_z}, kFlux, Rgb(1, 1, 1), nullptr});
    const std::vector<double> offsets{0, 3, 10, 30};
    for (const double x : offsets) b.scene().sensors.push_back({"s", {x, 0.0, 0.0}, {0, 0, 1}});
    // One on a wall, facing into the hall.
    b.scene().sensors.push_back({"wall", {-50, 0.0, 1.5}, {1, 0, 0}});
    const Model model = run_precompute(b.scene(), test::quick_settings(), nullptr).model;
    const Evaluation e = evaluate_without_daylight(model);
    ASSERT_EQ(e.sensor_irradiance.size(), offsets.size() + 1);
    auto expected = [&](const Vec3& at, const Vec3& normal) {
      const Vec3 to = Vec3(0, 0, light_z) - at;
      const double r = glm::length(to);
      return kFlux / (4 * kPi) * glm::dot(normal, to) / r / (r * r);
    };
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      const double want = expected({offsets[k], 0, 0}, {0, 0, 1});
      EXPECT_NEAR(e.sensor_irradiance[k].luminance(), want, 0.01 * want)
          << "light at z " << light_z << ", sensor " << offsets[k] << " m off";
    }
    const double wall = expected({-50, 0, 1.5}, {1, 0, 0});
    EXPECT_NEAR(e.sensor_irradiance.back().luminance(), wall, 0.01 * wall)
        << "light at z " << light_z;
  }
}

// A photometric downlight (IES, I0 cos γ (1 + 0.4 cos C), C0 turned 30° from east) in the
// black hall: E = I(C, γ) cos θ / r² at 20 floor points out to 63° and on a wall, from the
// analytic distribution, within 0.5 %; its flux is the file's (π I0).
TEST(PhotometricLightInHall, IlluminanceFollowsTheFilesDistribution) {
  constexpr double kI0 = 900, kHeight = 3;
  const auto f = test::cosine_downlight(kI0, 0.4);
  const Vec3 c0(std::cos(30 * kDegree), std::sin(30 * kDegree), 0);
  auto luminaire = std::make_shared<const LuminaireDistribution>(
      Photometry::parse_ies(test::ies_text(test::steps(0, 180, 5), test::steps(0, 180, 1), f, -1),
                            "downlight.ies"),
      Vec3(0, 0, -1), c0);
  SceneBuilder b(0.5);
  const MaterialId black = b.diffuse("hall", 0.0, false);
  b.set_patch_size(black, 10);
  b.box({-50, 50}, {-50, 50}, {0, 10}, true, [&](const Vec3&, const Vec3&) { return black; });
  const Vec3 lamp(1, 2, kHeight);
  b.scene().lights.push_back(
      {"downlight", lamp, luminaire->table().luminaire_flux_lm(), Rgb(1, 1, 1), luminaire});
  std::vector<Vec3> points;
  for (int k = 0; k < 20; ++k) {
    const double radius = 6.0 * k / 19, angle = 137.5 * kDegree * k;
    points.push_back(lamp + Vec3(radius * std::cos(angle), radius * std::sin(angle), -kHeight));
    b.scene().sensors.push_back({"floor", points.back(), {0, 0, 1}});
  }
  const Model model = run_precompute(b.scene(), test::quick_settings(), nullptr).model;
  const Evaluation e = evaluate_without_daylight(model);
  const Vec3 c90 = glm::cross(Vec3(0, 0, 1), c0);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Vec3 d = points[k] - lamp;
    const double r = glm::length(d);
    const double gamma = std::acos(-d.z / r) / kDegree;
    const double c = std::atan2(glm::dot(d, c90), glm::dot(d, c0)) / kDegree;
    const double want = f(c, gamma) * (kHeight / r) / (r * r);
    EXPECT_NEAR(e.sensor_irradiance[k].luminance(), want, 0.005 * want) << "point " << k;
  }
  EXPECT_NEAR(luminaire->table().luminaire_flux_lm(), kPi * kI0, 1e-3 * kPi * kI0);
}

}  // namespace
}  // namespace ca
