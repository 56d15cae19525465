// Whether anything lies in front of a plane (precompute/half_space_clearance.h).
#include "precompute/half_space_clearance.h"

#include <gtest/gtest.h>

#include <random>

#include "common/scene/patches.h"
#include "tests/precompute/code_scene.h"

namespace ca {
namespace {

using test::SceneBuilder;

PatchMesh outside_of_box(const Vec3& lo, const Vec3& hi, double patch_size) {
  SceneBuilder b(patch_size);
  const MaterialId wall = b.diffuse("wall", 0.5);
  b.box({lo.x, hi.x}, {lo.y, hi.y}, {lo.z, hi.z}, false,
        [&](const Vec3&, const Vec3&) { return wall; });
  return make_patches(b.scene());
}

// The answer by looking at every vertex.
bool clear_by_every_vertex(const PatchMesh& mesh, const Vec3& p, const Vec3& n, double tol) {
  for (const Vec3& v : mesh.vertices)
    if (glm::dot(n, v - p) > tol) return false;
  return true;
}

TEST(HalfSpaceClearance, TheFacesOfABoxHaveNothingInFront) {
  const PatchMesh mesh = outside_of_box({0, 0, 0}, {4, 3, 2.5}, 0.4);
  const HalfSpaceClearance clearance(mesh);
  for (const Patch& p : mesh.patches) EXPECT_TRUE(clearance.clear(p.centroid, p.normal, 1e-7));
  // Turned inwards, or tilted, a face's plane has the rest of the box in front of it.
  for (const Patch& p : mesh.patches) {
    EXPECT_FALSE(clearance.clear(p.centroid, -p.normal, 1e-7));
    const Vec3 tilted = glm::normalize(p.normal + 0.3 * Vec3(0.3, 0.5, 0.8));
    EXPECT_EQ(clearance.clear(p.centroid, tilted, 1e-7),
              clear_by_every_vertex(mesh, p.centroid, tilted, 1e-7));
  }
}

TEST(HalfSpaceClearance, AgreesWithEveryVertexOnRandomPlanes) {
  const PatchMesh mesh = outside_of_box({-3, 1, 0}, {5, 2.5, 7}, 0.3);
  const HalfSpaceClearance clearance(mesh);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int clear = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 n = glm::normalize(Vec3(u(rng), u(rng), u(rng)));
    const Vec3 p(9 * u(rng) + 1, 9 * u(rng) + 1.75, 9 * u(rng) + 3.5);
    const bool expected = clear_by_every_vertex(mesh, p, n, 1e-6);
    ASSERT_EQ(clearance.clear(p, n, 1e-6), expected) << k;
    clear += expected ? 1 : 0;
  }
  EXPECT_GT(clear, 100);  // both answers occur
  EXPECT_LT(clear, 1900);
}

TEST(HalfSpaceClearance, ToleranceDecidesForAVertexJustInFront) {
  const PatchMesh mesh = outside_of_box({0, 0, 0}, {1, 1, 1}, 0.5);
  const HalfSpaceClearance clearance(mesh);
  // The top face's plane lifted by 1e-5: nothing 1e-6 above it, everything below.
  EXPECT_TRUE(clearance.clear(Vec3(0.5, 0.5, 1 - 1e-5), Vec3(0, 0, 1), 2e-5));
  EXPECT_FALSE(clearance.clear(Vec3(0.5, 0.5, 1 - 1e-5), Vec3(0, 0, 1), 5e-6));
  EXPECT_TRUE(HalfSpaceClearance().clear(Vec3(0), Vec3(0, 0, 1), 0));
}

}  // namespace
}  // namespace ca
