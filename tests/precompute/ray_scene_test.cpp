#include "precompute/ray_scene.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "tests/precompute/patch_grid.h"

namespace ca {
namespace {

using test::add_rectangle;

const MaterialId kWall(0);
const MaterialId kGlass(1);
const MaterialId kTintedGlass(2);

bool glazing(MaterialId m) { return m == kGlass || m == kTintedGlass; }

Ray ray_from(const Vec3& origin, const Vec3& direction) {
  Ray r;
  r.origin = origin;
  r.direction = glm::normalize(direction);
  return r;
}

// A unit square at height z facing down (-z), corner at `offset`.
PatchMesh ceiling(const Vec3& offset, double z, int cells) {
  PatchMesh mesh;
  add_rectangle(mesh, offset + Vec3(0, 0, z), {0, 1, 0}, {1, 0, 0}, cells, cells, kWall);
  return mesh;
}

static_assert(!std::is_copy_constructible_v<RayDevice>);
static_assert(std::is_nothrow_move_constructible_v<RayDevice>);
static_assert(!std::is_copy_constructible_v<SceneHandle>);
static_assert(std::is_nothrow_move_constructible_v<SceneHandle>);

TEST(RayScene, ClosestHitReportsDistanceAndFrontSide) {
  const RayDevice device;
  const PatchMesh mesh = ceiling({0, 0, 0}, 1.0, 1);
  const RayScene scene(device, mesh);
  const RayHit up = scene.closest_hit(ray_from({0.3, 0.6, 0}, {0, 0, 1}));
  ASSERT_FALSE(up.escaped());
  EXPECT_NEAR(up.distance, 1.0, 1e-6);
  EXPECT_TRUE(up.front);
  const RayHit down = scene.closest_hit(ray_from({0.3, 0.6, 3}, {0, 0, -1}));
  ASSERT_FALSE(down.escaped());
  EXPECT_NEAR(down.distance, 2.0, 1e-6);
  EXPECT_FALSE(down.front);
}

TEST(RayScene, PrimitiveIdIsPatchId) {
  const RayDevice device;
  const PatchMesh mesh = ceiling({0, 0, 0}, 1.0, 4);
  const RayScene scene(device, mesh);
  for (std::size_t i = 0; i < mesh.size(); ++i) {
    const Vec3 below = mesh.patches[i].centroid - Vec3(0, 0, 0.5);
    const RayHit hit = scene.closest_hit(ray_from(below, {0, 0, 1}));
    EXPECT_EQ(hit.patch, PatchId(static_cast<PatchId::Value>(i)));
  }
}

TEST(RayScene, RayPastTheGeometryEscapes) {
  const RayDevice device;
  const PatchMesh mesh = ceiling({0, 0, 0}, 1.0, 2);
  const RayScene scene(device, mesh);
  EXPECT_TRUE(scene.closest_hit(ray_from({2, 2, 0}, {0, 0, 1})).escaped());
  EXPECT_FALSE(scene.occluded(ray_from({2, 2, 0}, {0, 0, 1})));
  EXPECT_TRUE(scene.occluded(ray_from({0.5, 0.5, 0}, {0, 0, 1})));
}

TEST(RayScene, TfarLimitsTheRay) {
  const RayDevice device;
  const PatchMesh mesh = ceiling({0, 0, 0}, 1.0, 1);
  const RayScene scene(device, mesh);
  Ray r = ray_from({0.5, 0.5, 0}, {0, 0, 1});
  r.tfar = 0.9;
  EXPECT_TRUE(scene.closest_hit(r).escaped());
  EXPECT_FALSE(scene.occluded(r));
}

TEST(RayScene, EmptyMeshLetsEveryRayEscape) {
  const RayDevice device;
  const RayScene scene(device, PatchMesh{});
  EXPECT_EQ(scene.size(), 0u);
  EXPECT_TRUE(scene.closest_hit(ray_from({0, 0, 0}, {0, 0, 1})).escaped());
}

TEST(RayScene, TraceThroughGlazingCountsCrossingsPerMaterial) {
  PatchMesh mesh;
  // Opaque target at z = 3; glass panes at 0.5 and 1 (one facing each way), tinted at 2.
  add_rectangle(mesh, {-1, -1, 3}, {0, 2, 0}, {2, 0, 0}, 2, 2, kWall);
  add_rectangle(mesh, {-1, -1, 0.5}, {2, 0, 0}, {0, 2, 0}, 3, 3, kGlass);
  add_rectangle(mesh, {-1, -1, 1.0}, {0, 2, 0}, {2, 0, 0}, 3, 3, kGlass);
  add_rectangle(mesh, {-1, -1, 2.0}, {2, 0, 0}, {0, 2, 0}, 1, 1, kTintedGlass);
  const RayDevice device;
  const RayScene scene(device, mesh, glazing);
  const TracedRay t = scene.trace_through_glazing(ray_from({0.1, 0.2, 0}, {0.05, 0.02, 1}));
  ASSERT_FALSE(t.hit.escaped());
  EXPECT_EQ(mesh[t.hit.patch].material, kWall);
  EXPECT_TRUE(t.hit.front);
  EXPECT_EQ(t.glazing.crossings_of(kGlass), 2u);
  EXPECT_EQ(t.glazing.crossings_of(kTintedGlass), 1u);
  EXPECT_EQ(t.glazing.total_crossings(), 3u);
  // The plain closest hit stops at the first pane.
  const RayHit first = scene.closest_hit(ray_from({0.1, 0.2, 0}, {0.05, 0.02, 1}));
  EXPECT_EQ(mesh[first.patch].material, kGlass);
  EXPECT_NEAR(first.distance, 0.5 * glm::length(Vec3(0.05, 0.02, 1)), 1e-6);
}

TEST(RayScene, RayThroughAPaneEdgeCountsOneCrossing) {
  PatchMesh mesh;
  add_rectangle(mesh, {-1, -1, 1}, {2, 0, 0}, {0, 2, 0}, 2, 2, kGlass);
  const RayDevice device;
  const RayScene scene(device, mesh, glazing);
  // Along the shared edge x = 0 and through the shared corner (0, 0): several triangles
  // touch the ray at the same t.
  for (const Vec3& at : {Vec3(0, 0.37, 0), Vec3(0, 0, 0), Vec3(0.25, 0.25, 0)}) {
    const TracedRay t = scene.trace_through_glazing(ray_from(at, {0, 0, 1}));
    EXPECT_TRUE(t.hit.escaped());
    EXPECT_EQ(t.glazing.crossings_of(kGlass), 1u) << at.x << " " << at.y;
  }
}

TEST(RayScene, EscapeThroughGlazingKeepsTheSymbol) {
  PatchMesh mesh;
  add_rectangle(mesh, {-1, -1, 1}, {2, 0, 0}, {0, 2, 0}, 1, 1, kGlass);
  const RayDevice device;
  const RayScene scene(device, mesh, glazing);
  const TracedRay t = scene.trace_through_glazing(ray_from({0, 0, 0}, {0.1, 0, 1}));
  EXPECT_TRUE(t.hit.escaped());
  EXPECT_EQ(t.glazing.crossings_of(kGlass), 1u);
  EXPECT_TRUE(scene.occluded(ray_from({0, 0, 0}, {0.1, 0, 1})));  // occluded sees glass
}

TEST(GlazingSymbol, MergesAndSortsByMaterial) {
  GlazingSymbol s;
  s.add(MaterialId(7));
  s.add(MaterialId(3));
  s.add(MaterialId(7), 2);
  ASSERT_EQ(s.crossings().size(), 2u);
  EXPECT_EQ(s.crossings()[0], (GlazingCrossing{MaterialId(3), 1}));
  EXPECT_EQ(s.crossings()[1], (GlazingCrossing{MaterialId(7), 3}));
  const double tau = s.evaluate([](MaterialId m) { return m == MaterialId(3) ? 0.5 : 0.8; });
  EXPECT_DOUBLE_EQ(tau, 0.5 * 0.8 * 0.8 * 0.8);
  EXPECT_DOUBLE_EQ(GlazingSymbol{}.evaluate([](MaterialId) { return 0.1; }), 1.0);
}

TEST(RayScene, SceneOriginIsTheBoundingBoxCentre) {
  const RayDevice device;
  const Vec3 offset(512345.678, -487654.321, 1234.5);
  const PatchMesh mesh = ceiling(offset, 1.0, 2);
  const RayScene scene(device, mesh);
  EXPECT_NEAR(glm::length(scene.origin() - (offset + Vec3(0.5, 0.5, 1.0))), 0, 1e-9);
  EXPECT_NEAR(scene.extent(), std::sqrt(0.5), 1e-9);
  EXPECT_LT(scene.ray_epsilon(offset), 1e-5);  // relative to the scene, not the world
}

TEST(RayScene, FarFromOriginKeepsMicrometres) {
  const RayDevice device;
  const Vec3 offset(512345.678, -487654.321, 1234.5);
  const PatchMesh mesh = ceiling(offset, 1.0, 2);
  const RayScene scene(device, mesh);
  // In world float the ulp here is 6 cm; in scene-relative float it is 0.1 µm.
  const RayHit hit = scene.closest_hit(ray_from(offset + Vec3(0.3, 0.4, 0.2), {0, 0, 1}));
  ASSERT_FALSE(hit.escaped());
  EXPECT_NEAR(hit.distance, 0.8, 1e-6);
}

// Rays spawned from a surface never hit the surface they leave, even at grazing angles.
void expect_no_self_hits(const Vec3& offset) {
  const RayDevice device;
  PatchMesh mesh;
  add_rectangle(mesh, offset, {3, 0.1, 0.2}, {-0.3, 2, 0.1}, 8, 8, kWall);
  const RayScene scene(device, mesh);
  int hits = 0;
  for (const Patch& p : mesh.patches) {
    for (int k = 0; k < 16; ++k) {
      const double phi = 0.39 * k;
      const double z = 1e-3 + 0.06 * k;  // from grazing to steep, to either side
      const Vec3 frame_t = glm::normalize(glm::cross(p.normal, Vec3(0, 0, 1)));
      const Vec3 frame_b = glm::cross(p.normal, frame_t);
      const double s = (k % 2 == 0) ? 1.0 : -1.0;
      const Vec3 d =
          glm::normalize(std::cos(phi) * frame_t + std::sin(phi) * frame_b + s * z * p.normal);
      if (!scene.closest_hit(scene.spawn_ray(p.centroid, p.normal, d)).escaped()) ++hits;
    }
  }
  EXPECT_EQ(hits, 0);
}

TEST(RayScene, SpawnedRaysDoNotHitTheirOwnSurface) { expect_no_self_hits({0, 0, 0}); }

TEST(RayScene, SpawnedRaysDoNotHitTheirOwnSurfaceFarFromOrigin) {
  expect_no_self_hits({512345.678, -487654.321, 1234.5});
}

TEST(RayDevice, EmbreeErrorsBecomeExceptions) {
  const RayDevice device;
  const SceneHandle scene(device);
  try {
    rtcAttachGeometry(scene.get(), nullptr);
    FAIL() << "no exception";
  } catch (const EmbreeError& e) {
    EXPECT_NE(std::string(e.what()).find("Embree: invalid argument"), std::string::npos)
        << e.what();
  }
}

TEST(RayDevice, MovedFromDeviceIsEmpty) {
  RayDevice a;
  const RTCDevice raw = a.get();
  RayDevice b(std::move(a));
  EXPECT_EQ(b.get(), raw);
  EXPECT_EQ(a.get(), nullptr);  // NOLINT(bugprone-use-after-move): the moved-from state
}

TEST(RayScene, SceneOutlivesItsDevice) {
  const PatchMesh mesh = ceiling({0, 0, 0}, 1.0, 1);
  std::optional<RayScene> scene;
  {
    const RayDevice device;
    scene.emplace(device, mesh);
  }
  EXPECT_FALSE(scene->closest_hit(ray_from({0.5, 0.5, 0}, {0, 0, 1})).escaped());
}

TEST(ParallelFor, CoversEveryIndexOnce) {
  std::vector<std::atomic<int>> seen(1003);
  parallel_for(seen.size(), 3, 10, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) ++seen[i];
  });
  for (const auto& s : seen) EXPECT_EQ(s.load(), 1);
}

TEST(ParallelFor, RethrowsTheWorkersException) {
  EXPECT_THROW(parallel_for(100, 2, 1,
                            [](std::size_t b, std::size_t) {
                              if (b == 57) throw std::runtime_error("boom");
                            }),
               std::runtime_error);
}

TEST(RayScene, BatchDoesNotDependOnThreadCount) {
  PatchMesh mesh;
  add_rectangle(mesh, {0, 0, 2}, {0, 1, 0}, {1, 0, 0}, 4, 4, kWall);
  add_rectangle(mesh, {-1, -1, 1}, {3, 0, 0}, {0, 3, 0}, 2, 2, kGlass);
  const RayDevice device;
  const RayScene scene(device, mesh, glazing);
  std::vector<Ray> rays;
  for (int k = 0; k < 2000; ++k) {
    rays.push_back(ray_from({0.5, 0.5, 0}, {std::sin(0.1 * k) * 0.6, std::cos(0.13 * k) * 0.6, 1}));
  }
  const auto one = scene.trace_batch(rays, 1);
  const auto three = scene.trace_batch(rays, 3);
  ASSERT_EQ(one.size(), rays.size());
  int through_glass = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(one[i].hit.patch, three[i].hit.patch);
    EXPECT_EQ(one[i].hit.distance, three[i].hit.distance);
    EXPECT_EQ(one[i].glazing, three[i].glazing);
    through_glass += one[i].glazing.crossings_of(kGlass) == 1 ? 1 : 0;
  }
  EXPECT_EQ(through_glass, static_cast<int>(rays.size()));
}

}  // namespace
}  // namespace ca
