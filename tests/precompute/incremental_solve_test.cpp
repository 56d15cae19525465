// The incremental solve (docs/method.md, "The incremental solve"): it converges to the exact
// solution of the rows with a bound that holds, keeps converging to it across long sequences of
// edits, is deterministic for any thread count and any split of the work, and makes an exterior
// pane's τ edit a multiply-add.
#include "common/evaluation/incremental_solve.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <random>

#include "common/evaluation/compare.h"
#include "tests/precompute/code_scene.h"

namespace ca {
namespace {

Model precompute_with_default_bounces(const Scene& scene,
                                      std::optional<double> patch_size = std::nullopt) {
  PrecomputeSettings s = test::quick_settings();
  if (patch_size) s.patch_size = patch_size;
  s.bounces = s.exact_bounces = PrecomputeSettings::preset_named("default").bounces;
  return run_precompute(scene, s, nullptr).model;
}

const Model& small_room() {
  static const Model model =
      precompute_with_default_bounces(test::window_room(test::Window::Glazed));
  return model;
}

// The solve's bound holds patch by patch against the exact reference, and the colours agree.
void expect_within_bound_of_reference(const Model& model, const MaterialState& materials,
                                      const Daylight& d, const char* title) {
  const LightState light = make_light_state(model, d, materials);
  IncrementalSolve solve(model, materials, light);
  ASSERT_TRUE(solve.propagate());
  const Evaluation got = solve.evaluation();
  const Evaluation want = reference_solve(model, materials, light);
  const Rgb bound = solve.error_bound();
  double worst_over_bound = 0;
  for (std::size_t i = 0; i < model.patch_count(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double error = std::abs(got.patch_radiosity[i][c] - want.patch_radiosity[i][c]);
      // The reference itself is converged to 1e-9 relative.
      EXPECT_LE(error, bound[c] + 1e-8 * want.patch_radiosity[i][c] + 1e-12)
          << title << ", patch " << i << ", channel " << c;
      if (bound[c] > 0) worst_over_bound = std::max(worst_over_bound, error / bound[c]);
    }
  const EvaluationError e = compare_evaluations(model, got, want);
  std::printf("%s: max dE00 %.4f (bound %.3f dE00), error/bound %.3f, %d rounds\n", title,
              e.max_delta_e, solve.delta_e_bound(), worst_over_bound, solve.stats().rounds);
  EXPECT_LT(e.max_delta_e, 0.5) << title;
  EXPECT_LE(e.max_delta_e, solve.delta_e_bound() + 1e-6) << title;
  for (std::size_t s = 0; s < model.sensors.size(); ++s)
    EXPECT_NEAR(got.sensor_irradiance[s].luminance(), want.sensor_irradiance[s].luminance(),
                2e-3 * want.sensor_irradiance[s].luminance())
        << title;
}

TEST(IncrementalSolve, NearlyClosedBlueRoomBehindDimGlazingMatchesReference) {
  const Model model = precompute_with_default_bounces(
      test::bright_room({0.29, {0.3, 0.35, 0.87}, {0.3, 0.35, 0.84}, {0.3, 0.3, 0.64}}));
  expect_within_bound_of_reference(model, MaterialState::defaults(model),
                                   test::daylight(4, 28, 146), "tau 0.29, blue 0.87/0.84/0.64");
}

TEST(IncrementalSolve, BlueWallsDarkFloorBehindClearGlazingMatchesReference) {
  const Model model = precompute_with_default_bounces(
      test::bright_room({0.89, {0.3, 0.35, 0.85}, {0.3, 0.35, 0.41}, {0.3, 0.3, 0.42}}));
  expect_within_bound_of_reference(model, MaterialState::defaults(model),
                                   test::daylight(4, 28, 146), "tau 0.89, blue 0.85/0.41/0.42");
}

TEST(IncrementalSolve, SmallRoomMatchesReferenceAcrossAlbedos) {
  const Model& model = small_room();
  for (double rho : {0.05, 0.5, 0.95}) {
    char title[64];
    std::snprintf(title, sizeof title, "small room, rho %.2f", rho);
    expect_within_bound_of_reference(model, test::with_reflectance(model, rho),
                                     test::daylight(12, 35, 180), title);
  }
}

// One random edit: a material's reflectance up or down, the glass, the sky or the sun.
struct RandomEdits {
  const Model& model;
  std::mt19937 rng{12345};

  void apply(MaterialState* m, Daylight* d) {
    std::uniform_real_distribution<double> unit(0, 1);
    std::vector<std::uint32_t> diffuse, glazing;
    for (std::uint32_t k = 0; k < model.materials.size(); ++k)
      (model.materials[k].kind == MaterialKind::Glazing ? glazing : diffuse).push_back(k);
    const int kind = static_cast<int>(rng() % 8);
    if (kind < 5) {
      Rgb& rho = m->reflectance[diffuse[rng() % diffuse.size()]];
      for (int c = 0; c < 3; ++c) rho[c] = 0.02 + 0.93 * unit(rng);
    } else if (kind < 7) {
      m->transmittance[glazing[rng() % glazing.size()]] = 0.05 + 0.9 * unit(rng);
    } else {
      *d = test::daylight(1 + static_cast<int>(rng() % 15), 5 + 60 * unit(rng), 360 * unit(rng),
                          rng() % 4 != 0);
    }
  }
};

TEST(IncrementalSolve, ThreeHundredRandomEditsStayCloseToAFreshSolve) {
  const Model& model = small_room();
  MaterialState materials = MaterialState::defaults(model);
  Daylight d = test::daylight(12, 35, 180);
  IncrementalSolve solve(model, materials, make_light_state(model, d, materials));
  ASSERT_TRUE(solve.propagate());
  RandomEdits edits{model};
  double worst = 0;
  std::uint64_t entries = 0, fresh_entries = 0;
  for (int k = 0; k < 300; ++k) {
    edits.apply(&materials, &d);
    const LightState light = make_light_state(model, d, materials);
    solve.edit(materials, light);
    ASSERT_TRUE(solve.propagate());
    entries += solve.stats().entries;
    IncrementalSolve fresh(model, materials, light);
    ASSERT_TRUE(fresh.propagate());
    fresh_entries += fresh.stats().entries;
    worst = std::max(
        worst, compare_evaluations(model, solve.evaluation(), fresh.evaluation()).max_delta_e);
  }
  std::printf(
      "300 edits (%zu patches, %zu entries): worst dE00 vs fresh %.4f; entries read %.3g "
      "incremental, %.3g fresh\n",
      model.patch_count(), model.patch_transport.entries.size(), worst, double(entries),
      double(fresh_entries));
  EXPECT_LT(worst, 0.5);
  EXPECT_LT(entries, fresh_entries);  // edits propagate less than solving anew
}

TEST(IncrementalSolve, SameBitsForAnyThreadCountAndAnyBudget) {
  const Model& model = small_room();
  MaterialState materials = MaterialState::defaults(model);
  Daylight d = test::daylight(12, 35, 180);
  auto run = [&](int threads, std::uint64_t budget) {
    IncrementalOptions o;
    o.threads = threads;
    o.gather_share = 0.05;  // most rounds gather, in parallel
    MaterialState m = materials;
    Daylight day = d;
    IncrementalSolve solve(model, m, make_light_state(model, day, m), o);
    RandomEdits edits{model};
    int gathers = 0;
    for (int k = 0; k < 12; ++k) {
      while (!solve.propagate(budget)) {
      }
      edits.apply(&m, &day);
      solve.edit(m, make_light_state(model, day, m));
      gathers += solve.stats().gathers;
    }
    while (!solve.propagate(budget)) {
    }
    gathers += solve.stats().gathers;
    return std::make_pair(solve.evaluation(), gathers);
  };
  const auto [one, gathers] = run(1, ~std::uint64_t{0});
  EXPECT_GT(gathers, 0);  // the gathers over threads were part of it
  const std::pair<int, std::uint64_t> others[] = {{3, ~std::uint64_t{0}}, {2, 500}};
  for (const auto& [threads, budget] : others) {
    const Evaluation other = run(threads, budget).first;
    EXPECT_EQ(other.patch_radiosity, one.patch_radiosity) << threads << " threads";
    EXPECT_EQ(other.sensor_irradiance, one.sensor_irradiance) << threads << " threads";
  }
}

TEST(IncrementalSolve, ExteriorPaneEditIsAMultiplyAddOnceItsBasisIsBuilt) {
  const Model& model = small_room();
  std::uint32_t glass = 0;
  for (std::uint32_t k = 0; k < model.materials.size(); ++k)
    if (model.materials[k].kind == MaterialKind::Glazing) glass = k;
  MaterialState materials = MaterialState::defaults(model);
  const Daylight d = test::daylight(3, 30, 200);
  IncrementalSolve solve(model, materials, make_light_state(model, d, materials));
  ASSERT_TRUE(solve.propagate());
  for (double tau : {0.3, 0.65, 0.05}) {
    materials.transmittance[glass] = tau;
    const LightState light = make_light_state(model, d, materials);
    solve.edit(materials, light);
    const std::uint64_t edit_entries = solve.stats().entries;
    ASSERT_TRUE(solve.propagate());
    IncrementalSolve fresh(model, materials, light);
    ASSERT_TRUE(fresh.propagate());
    const EvaluationError e = compare_evaluations(model, solve.evaluation(), fresh.evaluation());
    EXPECT_LT(e.max_delta_e, 0.5) << "tau " << tau;
    EXPECT_LT(e.max_relative_luminance, 5e-3) << "tau " << tau;
    // The first edit builds the pane's basis; the others read no row.
    if (tau != 0.3) {
      EXPECT_EQ(edit_entries, 0u) << "tau " << tau;
    }
  }
}

TEST(IncrementalSolve, DarkeningAndBrighteningBothConverge) {
  const Model& model = small_room();
  MaterialState materials = test::with_reflectance(model, 0.5);
  const Daylight d = test::daylight(12, 35, 180);
  const LightState light = make_light_state(model, d, materials);
  IncrementalSolve solve(model, materials, light);
  ASSERT_TRUE(solve.propagate());
  for (double rho : {0.05, 0.9, 0.3}) {
    materials = test::with_reflectance(model, rho);
    solve.edit(materials, light);
    EXPECT_FALSE(solve.converged()) << rho;
    ASSERT_TRUE(solve.propagate());
    const Evaluation want = reference_solve(model, materials, light);
    EXPECT_LT(compare_evaluations(model, solve.evaluation(), want).max_delta_e, 0.5) << rho;
  }
}

// A closed room of perfect reflectors never loses its light: the solve stops after its fixed
// amount of work, not converged and saying so, while the same room at ρ 0.95 converges.
TEST(IncrementalSolve, ClosedRoomOfPerfectReflectorsStopsAndSaysSo) {
  const Model model = precompute_with_default_bounces(test::lamp_room(0.5));
  const std::uint64_t entries = model.patch_transport.entries.size();
  const LightState light = make_light_state(model, test::daylight(12, 35, 180),
                                            test::with_reflectance(model, 0.95));
  IncrementalSolve bright(model, test::with_reflectance(model, 0.95), light);
  EXPECT_TRUE(bright.propagate());
  EXPECT_FALSE(bright.stats().exhausted);
  IncrementalSolve perfect(model, test::with_reflectance(model, 1.0), light);
  EXPECT_FALSE(perfect.propagate());
  EXPECT_TRUE(perfect.stats().exhausted);
  EXPECT_FALSE(perfect.converged());
  EXPECT_LE(perfect.stats().entries, 1025 * entries);
  // An edit starts the count again, and a darker room converges.
  perfect.edit(test::with_reflectance(model, 0.5), light);
  EXPECT_TRUE(perfect.propagate());
  EXPECT_FALSE(perfect.stats().exhausted);
}

TEST(IncrementalSolve, ModelWithoutRowsIsAnInputError) {
  Model model = small_room();
  model.patch_transport = {};
  const MaterialState m = MaterialState::defaults(model);
  EXPECT_THROW(IncrementalSolve(model, m, make_light_state(model, test::daylight(12, 35, 180), m)),
               InputError);
}

}  // namespace
}  // namespace ca
