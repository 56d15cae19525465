// The tail closure after the last evaluated bounce (docs/method.md, "Tail closure") in rooms
// whose parts decay at different rates: a nearly closed bright room behind dim glazing next to
// its exterior. The evaluation must stay close to the exact solve of the same rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "common/evaluation/compare.h"
#include "tests/precompute/code_scene.h"

namespace ca {
namespace {

using test::SceneBuilder;

using test::bright_room;
using test::BrightRoom;

void expect_close_to_exact(const BrightRoom& r, const Daylight& d, const char* title) {
  PrecomputeSettings s = test::quick_settings();
  s.bounces = s.exact_bounces = PrecomputeSettings::preset_named("default").bounces;
  const Model model = run_precompute(bright_room(r), s, nullptr).model;
  const MaterialState materials = MaterialState::defaults(model);
  const test::Solved solved = test::solve(model, materials, d);
  // Per channel on the interior (the exterior is dark): where a channel's decay differs most.
  double worst[3] = {0, 0, 0};
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    if (model.materials[model.patch_material[i]].name == "outside") continue;
    const Rgb& got = solved.symbolic.patch_radiosity[i];
    const Rgb& want = solved.exact.patch_radiosity[i];
    for (int c = 0; c < 3; ++c)
      if (want[c] > 0) worst[c] = std::max(worst[c], std::abs(got[c] / want[c] - 1));
  }
  const double worst_de = compare_evaluations(model, solved.symbolic, solved.exact).max_delta_e;
  std::printf("%s: worst relative error r %.4f g %.4f b %.4f, max dE00 %.3f\n", title, worst[0],
              worst[1], worst[2], worst_de);
  for (int c = 0; c < 3; ++c) EXPECT_LT(worst[c], 0.03) << title << ", channel " << c;
  EXPECT_LT(worst_de, 0.5) << title;
}

TEST(TailClosure, NearlyClosedBrightRoomBehindDimGlazing) {
  expect_close_to_exact({0.29, {0.3, 0.35, 0.87}, {0.3, 0.35, 0.84}, {0.3, 0.3, 0.64}},
                        test::daylight(4, 28, 146), "tau 0.29, blue 0.87/0.84/0.64");
}

TEST(TailClosure, BrightWallsDarkFloorAndCeilingBehindClearGlazing) {
  expect_close_to_exact({0.89, {0.3, 0.35, 0.85}, {0.3, 0.35, 0.41}, {0.3, 0.3, 0.42}},
                        test::daylight(4, 28, 146), "tau 0.89, blue 0.85/0.41/0.42");
}

TEST(TailClosure, WhiteRoomUnderOvercastSky) {
  expect_close_to_exact({0.6, Rgb::gray(0.9), Rgb::gray(0.8), Rgb::gray(0.92)},
                        test::daylight(1, 40, 180, false), "tau 0.6, white 0.9/0.8/0.92");
}

}  // namespace
}  // namespace ca
