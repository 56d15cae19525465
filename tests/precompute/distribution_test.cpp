#include "precompute/distribution.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/light/sky_dome.h"
#include "precompute/direct_light.h"
#include "precompute/ray_scene.h"
#include "tests/precompute/patch_grid.h"

namespace ca {
namespace {

TEST(BalancedRanges, EqualCostsSplitEvenly) {
  const std::vector<double> cost(10, 1.0);
  EXPECT_EQ(balanced_ranges(cost, 2), (std::vector<std::uint32_t>{0, 5, 10}));
  EXPECT_EQ(balanced_ranges(cost, 1), (std::vector<std::uint32_t>{0, 10}));
}

TEST(BalancedRanges, CheapItemsGoTogether) {
  // Four expensive items then eight nearly free ones (glazing): two ranges of two each.
  std::vector<double> cost(4, 1.0);
  cost.insert(cost.end(), 8, 0.01);
  const std::vector<std::uint32_t> starts = balanced_ranges(cost, 2);
  EXPECT_EQ(starts.front(), 0u);
  EXPECT_EQ(starts[1], 2u);
  EXPECT_EQ(starts.back(), 12u);
}

TEST(BalancedRanges, MorePartsThanItemsLeavesEmptyRanges) {
  const std::vector<double> cost(2, 1.0);
  const std::vector<std::uint32_t> starts = balanced_ranges(cost, 4);
  ASSERT_EQ(starts.size(), 5u);
  for (std::size_t r = 1; r < starts.size(); ++r) EXPECT_LE(starts[r - 1], starts[r]);
  EXPECT_EQ(starts.back(), 2u);
}

// A small budget: 4·4² = 64 leaves above the horizon and as many mirrored below it, 10
// form-factor rays.
RayBudget small_budget() {
  RayBudget b;
  b.sky_level = 2;
  b.form_factor_rays = 10;
  return b;
}

TEST(EstimatedRays, FloorSeesTheWholeSkyWallHalfOfEachCeilingTheWholeGround) {
  const RayBudget b = small_budget();
  EXPECT_DOUBLE_EQ(estimated_rays({0, 0, 1}, b), 64 + 10);
  EXPECT_DOUBLE_EQ(estimated_rays({1, 0, 0}, b), 32 + 32 + 10);
  EXPECT_DOUBLE_EQ(estimated_rays({0, 0, -1}, b), 64 + 10);
}

TEST(EstimatedRays, GrowWithPointsRaysPerPointAndShadowRays) {
  RayBudget b = small_budget();
  b.points = 4;
  b.rays_per_point = 2;
  b.emitter_patches = 3;
  b.point_lights = 1;
  EXPECT_DOUBLE_EQ(estimated_rays({0, 0, 1}, b), 4 * (2 * 64 + 3 + 1) + 10);
}

TEST(EstimatedRays, MatchTheRaysTheDirectLightTraces) {
  // Floor, wall, ceiling and a 45° roof, one cell each: blocked rays are traced too, so only
  // the normals matter. The estimate is the lune of the dome in front of each patch.
  PatchMesh mesh;
  const MaterialId wall(0);
  test::add_rectangle(mesh, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 1, wall);
  test::add_rectangle(mesh, {3, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1, 1, wall);
  test::add_rectangle(mesh, {6, 0, 1}, {0, 1, 0}, {1, 0, 0}, 1, 1, wall);
  test::add_rectangle(mesh, {9, 0, 0}, {1, 0, 1}, {0, 1, 0}, 1, 1, wall);
  const RayDevice device;
  const RayScene scene(device, mesh);
  RayBudget b;
  b.sky_level = 5;
  b.form_factor_rays = 0;
  const SkyDome dome(b.sky_level);
  const DirectLight direct(
      scene, mesh, dome, {}, [](PatchId) { return MaterialId::invalid(); }, {});
  for (std::uint32_t p = 0; p < mesh.size(); ++p) {
    const ReceiverDirectLight d = direct.compute(patch_receiver(mesh, PatchId(p), 1), p);
    const double estimate = estimated_rays(mesh.patches[p].normal, b);
    EXPECT_NEAR(static_cast<double>(d.rays), estimate, 0.01 * estimate) << "patch " << p;
  }
}

TEST(SplitWork, SensorsContinueThePatchOrder) {
  const std::vector<double> patches{1, 1, 1, 1}, sensors{2, 2};
  const WorkSplit two = split_work(patches, sensors, 2);
  EXPECT_EQ(two.patch_starts, (std::vector<std::uint32_t>{0, 4, 4}));
  EXPECT_EQ(two.sensor_starts, (std::vector<std::uint32_t>{0, 0, 2}));
  EXPECT_EQ(two.cost, (std::vector<double>{4, 4}));
  const WorkSplit three = split_work(patches, sensors, 3);
  EXPECT_EQ(three.patch_starts, (std::vector<std::uint32_t>{0, 3, 4, 4}));
  EXPECT_EQ(three.sensor_starts, (std::vector<std::uint32_t>{0, 0, 1, 2}));
  EXPECT_EQ(three.cost, (std::vector<double>{3, 3, 2}));
}

TEST(SplitWork, OnePartHoldsEverything) {
  const std::vector<double> patches{5, 1}, sensors{};
  const WorkSplit one = split_work(patches, sensors, 1);
  EXPECT_EQ(one.patch_starts, (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ(one.sensor_starts, (std::vector<std::uint32_t>{0, 0}));
  EXPECT_EQ(one.cost, (std::vector<double>{6}));
}

}  // namespace
}  // namespace ca
