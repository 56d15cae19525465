#include "common/scene/triangulate.h"

#include <gtest/gtest.h>

#include <numeric>
#include <vector>

namespace ca {
namespace {

double total_area(const std::vector<Vec3>& p, const std::vector<TriangleIndices>& tris) {
  double a = 0;
  for (const auto& t : tris) a += triangle_shape(p[t[0]], p[t[1]], p[t[2]]).area;
  return a;
}

std::vector<std::uint32_t> iota_indices(std::size_t n) {
  std::vector<std::uint32_t> v(n);
  std::iota(v.begin(), v.end(), 0u);
  return v;
}

// Every triangle keeps the polygon's winding: its normal points the same way (+z here).
void expect_all_facing_up(const std::vector<Vec3>& p, const std::vector<TriangleIndices>& tris) {
  for (const auto& t : tris) {
    EXPECT_GT(glm::cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]).z, 0);
  }
}

TEST(Triangulate, ConvexQuadGivesTwoTrianglesOfItsArea) {
  const std::vector<Vec3> p = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  std::vector<TriangleIndices> tris;
  EXPECT_TRUE(triangulate_polygon(p, iota_indices(4), &tris));
  ASSERT_EQ(tris.size(), 2u);
  EXPECT_DOUBLE_EQ(total_area(p, tris), 2.0);
  expect_all_facing_up(p, tris);
}

TEST(Triangulate, ConcaveLShapeStaysInsideThePolygon) {
  // An L-shaped floor of area 3; a fan from vertex 1 would cover the missing square.
  const std::vector<Vec3> p = {{1, 1, 0}, {2, 1, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 0}, {1, 0, 0}};
  std::vector<TriangleIndices> tris;
  EXPECT_TRUE(triangulate_polygon(p, iota_indices(6), &tris));
  ASSERT_EQ(tris.size(), 4u);
  EXPECT_NEAR(total_area(p, tris), 3.0, 1e-12);
  expect_all_facing_up(p, tris);
}

TEST(Triangulate, CollinearVertexMakesNoZeroAreaTriangle) {
  // A rectangle with an extra vertex in the middle of its first edge.
  const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  std::vector<TriangleIndices> tris;
  EXPECT_TRUE(triangulate_polygon(p, iota_indices(5), &tris));
  ASSERT_EQ(tris.size(), 3u);
  for (const auto& t : tris) EXPECT_GT(triangle_shape(p[t[0]], p[t[1]], p[t[2]]).area, 0.1);
  EXPECT_NEAR(total_area(p, tris), 2.0, 1e-12);
}

TEST(Triangulate, ConcavePolygonFarFromOriginKeepsItsArea) {
  // The L-shape at UTM-sized offsets, tilted out of every coordinate plane.
  const Vec3 o(500000.123, 5600000.456, 200.0);
  const Vec3 u = glm::normalize(Vec3(1, 1, 0)), v = glm::normalize(Vec3(-1, 1, 1));
  const std::vector<Vec2> q = {{1, 1}, {2, 1}, {2, 2}, {0, 2}, {0, 0}, {1, 0}};
  std::vector<Vec3> p;
  for (const Vec2& c : q) p.push_back(o + c.x * u + c.y * glm::normalize(v - glm::dot(v, u) * u));
  std::vector<TriangleIndices> tris;
  EXPECT_TRUE(triangulate_polygon(p, iota_indices(6), &tris));
  EXPECT_NEAR(total_area(p, tris), 3.0, 1e-6);
}

TEST(TriangleShape, SmallestAngleOfRightIsoscelesIs45Degrees) {
  const TriangleShape s = triangle_shape({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_DOUBLE_EQ(s.area, 0.5);
  EXPECT_NEAR(s.smallest_angle_rad / kDegree, 45.0, 1e-9);
}

TEST(TriangleShape, ThinTriangleAngleMatchesAtan) {
  const TriangleShape s = triangle_shape({0, 0, 0}, {10, 0, 0}, {10, 0.005, 0});
  EXPECT_NEAR(s.smallest_angle_rad, std::atan(0.005 / 10), 1e-12);
}

}  // namespace
}  // namespace ca
