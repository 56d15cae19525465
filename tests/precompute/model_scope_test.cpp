// Model only what the scene requires (docs/extremes.md, "Model only what the scene requires"): no sky without windows, no monomials for
// fixed materials, no unseen sky nodes, no deeper bounces than the tolerance needs, and a
// report that says what was modelled.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "common/evaluation/compare.h"
#include "common/light/sky_dome.h"
#include "tests/precompute/code_scene.h"

namespace ca {
namespace {

using test::daylight;
using test::lamp_room;
using test::quick_settings;
using test::solve;
using test::Solved;
using test::Window;
using test::window_room;

// Bounce 1 exact, bounces 2 and 3 stored as symbolic terms: the path in which light and
// material variables appear in the stored equations.
PrecomputeSettings symbolic_settings() {
  PrecomputeSettings s = quick_settings();
  s.bounces = 3;
  s.exact_bounces = 1;
  return s;
}

std::size_t count_lights(const Model& model, LightKind kind) {
  std::size_t n = 0;
  for (const LightVariable& l : model.equations.lights) n += l.kind == kind ? 1 : 0;
  return n;
}

TEST(ModelScope, SceneWithoutWindowsHasNoSkyOrGroundVariables) {
  const PrecomputeResult closed = run_precompute(lamp_room(), symbolic_settings(), nullptr);
  EXPECT_EQ(closed.model.equations.lights.size(), 1u);
  EXPECT_EQ(count_lights(closed.model, LightKind::Emitter), 1u);
  EXPECT_EQ(closed.report["lights"]["sky_nodes"], 0);
  EXPECT_EQ(closed.report["sky_entries"], 0);
  EXPECT_TRUE(closed.model.equations.patches.sky_entries.empty());
  EXPECT_GT(closed.model.equations.patches.terms.size(), 0u);
  // The same settings with a window do model the sky and the ground.
  const PrecomputeResult open =
      run_precompute(window_room(Window::Open), symbolic_settings(), nullptr);
  EXPECT_GT(count_lights(open.model, LightKind::SkyNode), 0u);
  EXPECT_EQ(count_lights(open.model, LightKind::Ground), 1u);
  EXPECT_GT(open.report["sky_entries"].get<std::size_t>(), 0u);
}

TEST(ModelScope, FixedMaterialAddsNoVariableAndNoMonomial) {
  const Model editable = run_precompute(lamp_room(0.5, true), symbolic_settings(), nullptr).model;
  const Model fixed = run_precompute(lamp_room(0.5, false), symbolic_settings(), nullptr).model;
  EXPECT_EQ(editable.equations.variables.size(), 2u);
  EXPECT_EQ(fixed.equations.variables.size(), 0u);
  // Only the empty monomial is left: every fixed ρ is folded into the coefficients.
  EXPECT_EQ(fixed.equations.monomials.size(), 1u);
  EXPECT_GT(editable.equations.monomials.size(), 4u);
  std::printf(
      "lamp room, bounces 2..3 symbolic: %zu monomials with wall and lamp editable, %zu "
      "with both fixed\n",
      editable.equations.monomials.size(), fixed.equations.monomials.size());
  // Folding changes nothing at the default values.
  const Daylight d = daylight(5, 45, 180);
  const Solved a = solve(editable, MaterialState::defaults(editable), d);
  const Solved b = solve(fixed, MaterialState::defaults(fixed), d);
  ASSERT_EQ(editable.patch_count(), fixed.patch_count());
  for (std::size_t i = 0; i < fixed.patch_count(); ++i)
    ASSERT_NEAR(b.symbolic.patch_irradiance[i].g, a.symbolic.patch_irradiance[i].g,
                1e-3 * a.symbolic.patch_irradiance[i].g)
        << "patch " << i;
}

TEST(ModelScope, UnseenSkyNodesAreAbsent) {
  // Through a south window (y = 0, the room at y > 0) no direction with y ≥ 0 is seen.
  const PrecomputeResult r =
      run_precompute(window_room(Window::Open), symbolic_settings(), nullptr);
  const Model& model = r.model;
  const SkyDome dome(model.equations.sky_leaf_level);
  auto northern = [&](SkyNodeId id) {
    for (const Vec3& c : dome.node(id).corners)
      if (c.y < -1e-12) return false;
    return true;
  };
  const ReceiverEquations& eq = model.equations.patches;
  std::set<std::uint32_t> seen;
  for (const SkyTreeEntry& e : eq.sky_entries) {
    ASSERT_FALSE(northern(e.node)) << "sky node " << e.node.value << " is behind the window";
    ASSERT_GT(e.fraction, 0.0f);
    ASSERT_LE(e.fraction, 1.0f);
    seen.insert(e.node.value);
  }
  for (const LightVariable& l : model.equations.lights) {
    if (l.kind == LightKind::SkyNode) {
      EXPECT_FALSE(northern(SkyNodeId(l.ref))) << "light node " << l.ref;
    }
  }
  const std::size_t sky_lights = count_lights(model, LightKind::SkyNode);
  const auto possible = r.report["lights"]["sky_nodes_possible"].get<std::size_t>();
  std::printf(
      "south window: %zu distinct sky nodes in the trees of %zu dome nodes; %zu of %zu "
      "transfer nodes are light variables\n",
      seen.size(), dome.size(), sky_lights, possible);
  EXPECT_GT(sky_lights, 0u);
  EXPECT_LT(sky_lights, possible / 2 + 1);
}

TEST(ModelScope, AutomaticDepthStopsWhereTheToleranceIsMet) {
  // Fixed ρ = 0.5: the energy of a bounce falls by about half each time (editable ones are
  // bounded at 1 and would never fall).
  const Scene scene = lamp_room(0.5, false);
  int previous_depth = 0;
  for (double tolerance : {3e-2, 1e-2}) {
    PrecomputeSettings s = quick_settings();
    s.auto_bounces = true;
    s.bounces = 0;
    s.exact_bounces = 0;
    s.tolerance = tolerance;
    const PrecomputeResult r = run_precompute(scene, s, nullptr);
    const int depth = r.report["bounces"].get<int>();
    const std::vector<double> energy = r.report["bounce_energy"].get<std::vector<double>>();
    ASSERT_EQ(energy.size(), static_cast<std::size_t>(depth) + 1);
    // The criterion: the last bounce's energy against everything before it and itself.
    double total = 0;
    for (int d = 0; d < depth; ++d) total += energy[static_cast<std::size_t>(d)];
    const double last = energy.back() / (total + energy.back());
    const double before = energy[energy.size() - 2] / total;
    const Solved e = solve(r.model, MaterialState::defaults(r.model), daylight(5, 45, 180));
    const EvaluationError err = compare_evaluations(r.model, e.symbolic, e.exact);
    std::printf(
        "tolerance %.0e: %d bounces (last %.2e, the one before %.2e of the total), "
        "total illuminance error %.2e\n",
        tolerance, depth, last, before, err.total_illuminance_relative);
    EXPECT_LT(depth, Monomial::kMaxDegree);
    EXPECT_LT(last, tolerance);
    EXPECT_GE(before, tolerance);
    EXPECT_GT(depth, previous_depth);
    EXPECT_LT(err.total_illuminance_relative, 10 * tolerance);
    previous_depth = depth;
  }
}

TEST(ModelScope, ReportSaysWhatWasModelled) {
  Scene scene = window_room(Window::Glazed);
  Material unused;
  unused.name = "unused";
  unused.reflectance = Rgb::gray(0.5);
  scene.materials.push_back(unused);  // editable, but no surface has it
  scene.sensors.push_back({"desk", {1.5, 1.5, 0.85}, {0, 0, 1}});
  const PrecomputeResult r = run_precompute(scene, symbolic_settings(), nullptr);
  const Model& model = r.model;
  const nlohmann::json& report = r.report;
  EXPECT_EQ(nlohmann::json::parse(model.report_json), report);
  EXPECT_EQ(report["patches"], model.patch_count());
  for (const ModelMaterial& m : model.materials) {
    const nlohmann::json& entry = report["materials"][m.name];
    EXPECT_EQ(entry["patches"], m.patch_count) << m.name;
    EXPECT_EQ(entry["editable"], m.editable) << m.name;
    EXPECT_NEAR(entry["area_m2"].get<double>(), m.area_m2, 1e-9) << m.name;
  }
  EXPECT_EQ(report["materials"]["unused"]["patches"], 0);
  // Variables: the editable materials that occur, and nothing else.
  std::set<std::string> variables;
  for (const auto& v : report["variables"])
    variables.insert(v["material"].get<std::string>() + "/" + v["kind"].get<std::string>());
  EXPECT_EQ(variables, (std::set<std::string>{"wall/reflectance", "floor/reflectance",
                                              "glass/transmittance"}));
  EXPECT_EQ(report["monomials"], model.equations.monomials.size());
  EXPECT_EQ(report["lights"]["total"], model.equations.lights.size());
  EXPECT_EQ(report["lights"]["sky_nodes"], count_lights(model, LightKind::SkyNode));
  EXPECT_EQ(report["lights"]["sky_nodes_possible"],
            SkyDome::level_size(model.equations.transfer_level));
  EXPECT_EQ(report["lights"]["emitters"], 0);
  EXPECT_EQ(report["lights"]["point_lights"], 0);
  const nlohmann::json& terms = report["terms_per_patch"];
  EXPECT_EQ(terms["total"], model.equations.patches.terms.size());
  EXPECT_LE(terms["min"].get<double>(), terms["median"].get<double>());
  EXPECT_LE(terms["median"].get<double>(), terms["max"].get<double>());
  EXPECT_EQ(report["terms_per_sensor"]["total"], model.equations.sensors.terms.size());
  EXPECT_EQ(report["sky_entries"], model.equations.patches.sky_entries.size() +
                                       model.equations.sensors.sky_entries.size());
  EXPECT_EQ(report["bounces"], 3);
  EXPECT_EQ(report["exact_bounces"], 1);
  EXPECT_EQ(report["bounce_energy"].size(), 4u);
  const double pruned = report["pruned_energy_fraction"].get<double>();
  EXPECT_GE(pruned, 0.0);
  EXPECT_LT(pruned, 0.01);
  EXPECT_TRUE(report.contains("terms_pruned"));
  EXPECT_EQ(report["terms_over_degree_limit"], 0);
  EXPECT_TRUE(report["warnings"].empty()) << report["warnings"];
  EXPECT_EQ(report["dropped_triangles"]["total"], 0);
  EXPECT_EQ(report["settings"]["bounces"], 3);
}

}  // namespace
}  // namespace ca
