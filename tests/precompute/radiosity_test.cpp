// End-to-end properties of the precompute + evaluation against closed forms and the exact
// reference (docs/method.md): the furnace, symbolic = exact, energy, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/evaluation/compare.h"
#include "common/evaluation/evaluator.h"
#include "common/file/model_file.h"
#include "common/scene/scene.h"
#include "precompute/precompute.h"
#include "precompute/reference.h"

namespace ca {
namespace {

std::string example(const std::string& name) {
  return std::string(CA_SOURCE_DIR) + "/examples/" + name + "/scene.json";
}

Model precompute(const std::string& scene_file, const PrecomputeSettings& settings) {
  return run_precompute(load_scene(scene_file), settings, nullptr).model;
}

// Cheap settings for properties that do not depend on resolution.
PrecomputeSettings quick() {
  PrecomputeSettings s = PrecomputeSettings::preset_named("draft");
  s.sky_level = 4;
  return s;
}

Daylight daylight(int sky, double altitude, double azimuth, bool sun = true) {
  Daylight d;
  d.sky_type = sky;
  const double a = altitude * kDegree, z = azimuth * kDegree;
  d.sun_direction = Vec3(std::cos(a) * std::sin(z), std::cos(a) * std::cos(z), std::sin(a));
  d.sun = sun;
  return d;
}

struct Solved {
  Evaluation symbolic;
  Evaluation exact;
};

Solved solve(const Model& model, const MaterialState& materials, const Daylight& d,
             const EvaluationOptions& options = {}) {
  const SkyDome dome(model.equations.sky_leaf_level);
  const LightState light = make_light_state(model, dome, d, materials);
  return {evaluate(model, materials, light, options), reference_solve(model, materials, light)};
}

MaterialState with_reflectance(const Model& model, double rho) {
  MaterialState m = MaterialState::defaults(model);
  for (Rgb& r : m.reflectance) r = Rgb::gray(rho);
  return m;
}

// --- the furnace: a closed cube whose faces all emit E and reflect ρ: B = E / (1 − ρ).

class Furnace : public ::testing::TestWithParam<double> {
 protected:
  static void SetUpTestSuite() {
    PrecomputeSettings s = quick();
    s.patch_size = 0.5;
    model_ = new Model(precompute(example("furnace"), s));
  }
  static void TearDownTestSuite() { delete model_; }
  static Model* model_;
};
Model* Furnace::model_ = nullptr;

TEST_P(Furnace, RadiosityMatchesClosedFormWithTailClosure) {
  const double rho = GetParam();
  const MaterialState m = with_reflectance(*model_, rho);
  const Solved s = solve(*model_, m, daylight(5, 45, 180));
  EvaluationOptions no_tail;
  no_tail.tail_closure = false;
  const Evaluation truncated = solve(*model_, m, daylight(5, 45, 180), no_tail).symbolic;
  const double exitance = model_->materials[0].exitance.g;
  const double expected = exitance / (1 - rho);
  double worst = 0, worst_truncated = 0;
  for (std::size_t i = 0; i < model_->patch_count(); ++i) {
    worst = std::max(worst, std::abs(s.symbolic.patch_radiosity[i].g - expected) / expected);
    worst_truncated =
        std::max(worst_truncated, std::abs(truncated.patch_radiosity[i].g - expected) / expected);
  }
  std::printf("furnace rho %.2f: relative error %.2e with the tail closure, %.2e without\n", rho,
              worst, worst_truncated);
  EXPECT_LT(worst, 0.005);
  if (rho >= 0.5) {
    EXPECT_GT(worst_truncated, worst);
  }
}

INSTANTIATE_TEST_SUITE_P(Reflectances, Furnace, ::testing::Values(0.0, 0.5, 0.9, 0.99));

TEST(FurnaceSymbolic, StoredBouncesAndTailStayExact) {
  // The same closed form through the symbolic path: bounce 1 exact, bounces 2..4 stored
  // as terms, then the closure.
  PrecomputeSettings s = quick();
  s.patch_size = 0.5;
  s.bounces = 4;
  s.exact_bounces = 1;
  const Model model = precompute(example("furnace"), s);
  ASSERT_EQ(model.equations.exact_bounces, 1);
  ASSERT_GT(model.equations.patches.terms.size(), model.patch_count());
  const MaterialState m = with_reflectance(model, 0.9);
  const Solved solved = solve(model, m, daylight(5, 45, 180));
  const double expected = model.materials[0].exitance.g / (1 - 0.9);
  for (std::size_t i = 0; i < model.patch_count(); ++i)
    ASSERT_NEAR(solved.symbolic.patch_radiosity[i].g, expected, 0.005 * expected) << "patch " << i;
}

// --- energy

TEST(Energy, ZeroReflectanceMakesSymbolicAndExactIdentical) {
  const Model model = precompute(example("window-room"), quick());
  const Solved s = solve(model, with_reflectance(model, 0.0), daylight(12, 35, 190));
  for (std::size_t i = 0; i < model.patch_count(); ++i)
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(s.symbolic.patch_irradiance[i][c], s.exact.patch_irradiance[i][c],
                  1e-6 * (1 + s.exact.patch_irradiance[i][c]))
          << "patch " << i;
}

TEST(Energy, ClosedBoxWithoutEmittersIsZeroNotNaN) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "ca-dark-box";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::string(CA_SOURCE_DIR) + "/examples/furnace/furnace.obj",
                             dir / "furnace.obj", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(std::string(CA_SOURCE_DIR) + "/examples/furnace/furnace.mtl",
                             dir / "furnace.mtl", std::filesystem::copy_options::overwrite_existing);
  {
    std::FILE* f = std::fopen((dir / "scene.json").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("{\"geometry\": \"furnace.obj\", \"patches\": {\"size\": 0.5},"
               " \"materials\": {\"furnace\": {\"rgb\": [0.9, 0.9, 0.9]}}}\n", f);
    std::fclose(f);
  }
  const Model model = precompute((dir / "scene.json").string(), quick());
  const Solved s = solve(model, MaterialState::defaults(model), daylight(12, 60, 180));
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(s.symbolic.patch_radiosity[i][c], 0.0) << "patch " << i;
      ASSERT_EQ(s.exact.patch_radiosity[i][c], 0.0) << "patch " << i;
    }
  }
}

// --- determinism

TEST(Determinism, TwoRunsGiveIdenticalTerms) {
  const Model a = precompute(example("window-room"), quick());
  const Model b = precompute(example("window-room"), quick());
  ASSERT_EQ(a.equations.patches.terms.size(), b.equations.patches.terms.size());
  ASSERT_EQ(a.equations.patches.term_offsets, b.equations.patches.term_offsets);
  for (std::size_t k = 0; k < a.equations.patches.terms.size(); ++k) {
    const Term& x = a.equations.patches.terms[k];
    const Term& y = b.equations.patches.terms[k];
    ASSERT_TRUE(x.light == y.light && x.monomial == y.monomial && x.coefficient == y.coefficient)
        << "term " << k;
  }
  ASSERT_EQ(a.equations.patches.sky_entries.size(), b.equations.patches.sky_entries.size());
  for (std::size_t k = 0; k < a.equations.patches.sky_entries.size(); ++k)
    ASSERT_EQ(a.equations.patches.sky_entries[k].fraction, b.equations.patches.sky_entries[k].fraction);
}

TEST(Determinism, EvaluationDoesNotDependOnTheThreadCount) {
  const Model m = precompute(example("window-room"), quick());
  const MaterialState materials = MaterialState::defaults(m);
  const LightState light = make_light_state(m, daylight(12, 35, 200), materials);
  EvaluationOptions one, three;
  one.threads = 1;
  three.threads = 3;
  const Evaluation a = evaluate(m, materials, light, one), b = evaluate(m, materials, light, three);
  EXPECT_EQ(a.patch_irradiance, b.patch_irradiance);
  EXPECT_EQ(a.sensor_irradiance, b.sensor_irradiance);
}

// --- symbolic = exact: random materials × the skies of the issue × three sun positions.

struct Bound {
  double max_delta_e;
  double total_illuminance;
};

void expect_symbolic_matches_exact(const std::string& scene, const std::string& preset,
                                   const Bound& bound) {
  const Model model = precompute(example(scene), PrecomputeSettings::preset_named(preset));
  const SkyDome dome(model.equations.sky_leaf_level);
  std::mt19937_64 random(20261213);
  std::uniform_real_distribution<double> reflectance(0.02, 0.95), transmittance(0.1, 0.95);
  const int skies[] = {1, 5, 9, 12, 15};
  const double suns[][2] = {{30, 180}, {50, 135}, {15, 240}};  // altitude, azimuth
  double worst = 0, worst_total = 0;
  for (int choice = 0; choice < 20; ++choice) {
    MaterialState m = MaterialState::defaults(model);
    for (std::size_t k = 0; k < model.materials.size(); ++k) {
      if (model.materials[k].reflectance_variable >= 0)
        m.reflectance[k] = Rgb(reflectance(random), reflectance(random), reflectance(random));
      if (model.materials[k].transmittance_variable >= 0) m.transmittance[k] = transmittance(random);
    }
    for (int sky : skies) {
      for (const auto& sun : suns) {
        const LightState light = make_light_state(model, dome, daylight(sky, sun[0], sun[1]), m);
        const EvaluationError e = compare_evaluations(model, evaluate(model, m, light),
                                                      reference_solve(model, m, light));
        worst = std::max(worst, e.max_delta_e);
        worst_total = std::max(worst_total, e.total_illuminance_relative);
        ASSERT_LE(e.max_delta_e, bound.max_delta_e)
            << scene << " " << preset << ": choice " << choice << ", sky " << sky << ", sun "
            << sun[0] << "/" << sun[1] << ", worst patch " << e.worst_patch;
        ASSERT_LE(e.total_illuminance_relative, bound.total_illuminance);
      }
    }
  }
  std::printf("%s %s: max dE00 %.3f, max total illuminance error %.2e over 300 cases\n",
              scene.c_str(), preset.c_str(), worst, worst_total);
}

TEST(SymbolicVsExact, WindowRoomDefaultPreset) {
  expect_symbolic_matches_exact("window-room", "default", {1.0, 0.01});
}

TEST(SymbolicVsExact, CornellBoxDefaultPreset) {
  expect_symbolic_matches_exact("cornell-box", "default", {1.0, 0.01});
}

TEST(SymbolicVsExact, WindowRoomFinalPreset) {
  expect_symbolic_matches_exact("window-room", "final", {0.3, 0.01});
}

}  // namespace
}  // namespace ca
