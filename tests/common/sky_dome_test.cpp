#include "common/light/sky_dome.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/base/error.h"
#include "common/light/cie_sky.h"

namespace ca {
namespace {

// Structure tests use leaf level 5 or lower where the property does not depend on the
// level (it is built the same way at every level) and level 6, the default, where it is
// the default dome that matters.

TEST(SkyDome, NodeCountsAndBreadthFirstIds) {
  const SkyDome dome(4);
  std::size_t total = 0;
  for (int level = 0; level <= 4; ++level) {
    EXPECT_EQ(SkyDome::level_size(level), 4u * (1u << (2 * level)));
    EXPECT_EQ(SkyDome::first_id(level).value, total);
    const auto nodes = dome.level_nodes(level);
    EXPECT_EQ(nodes.size(), SkyDome::level_size(level));
    for (const SkyNode& n : nodes) EXPECT_EQ(n.level, level);
    total += nodes.size();
  }
  EXPECT_EQ(dome.size(), total);
  EXPECT_EQ(SkyDome(6).leaves().size(), 16384u);
  EXPECT_THROW(SkyDome(-1), InputError);
  EXPECT_THROW(SkyDome(SkyDome::kMaxLeafLevel + 1), InputError);
}

TEST(SkyDome, ParentAndChildrenNavigate) {
  const SkyDome dome(4);
  for (std::uint32_t i = 0; i < dome.size(); ++i) {
    const SkyNodeId id(i);
    const SkyNode& n = dome.node(id);
    if (n.level == 0) {
      EXPECT_FALSE(n.parent.valid());
    }
    if (dome.is_leaf(id)) {
      EXPECT_FALSE(n.first_child.valid());
      continue;
    }
    for (SkyNodeId child : dome.children(id)) {
      EXPECT_EQ(dome.parent(child), id);
      EXPECT_EQ(dome.node(child).level, n.level + 1);
    }
  }
}

TEST(SkyDome, LeafSolidAnglesSumToHemisphere) {
  const SkyDome dome;  // the default, level 6
  double sum = 0;
  double smallest = 1, largest = 0;
  for (const SkyNode& leaf : dome.leaves()) {
    sum += leaf.solid_angle;
    smallest = std::min(smallest, leaf.solid_angle);
    largest = std::max(largest, leaf.solid_angle);
  }
  EXPECT_NEAR(sum, 2 * kPi, 1e-12);
  // ≈1° leaves: 2π/16384 sr ≈ (1.1°)², and no sliver.
  EXPECT_LT(largest / smallest, 2.5);
}

TEST(SkyDome, ChildrenSolidAnglesSumToParent) {
  const SkyDome dome(5);
  for (std::uint32_t i = 0; i < SkyDome::first_id(5).value; ++i) {
    const SkyNodeId id(i);
    double sum = 0;
    for (SkyNodeId c : dome.children(id)) sum += dome.node(c).solid_angle;
    EXPECT_NEAR(sum, dome.node(id).solid_angle, 1e-14) << i;
  }
}

TEST(SkyDome, CornersAreUnitAndHorizonEdgesStayOnHorizon) {
  const SkyDome dome(5);
  for (const SkyNode& n : dome.nodes()) {
    for (const Vec3& c : n.corners) {
      EXPECT_NEAR(glm::length(c), 1.0, 1e-15);
      EXPECT_GE(c.z, 0.0);
      if (c.z < 1e-12) {
        EXPECT_EQ(c.z, 0.0);  // exactly on the horizon, not just near it
      }
    }
    // Counter-clockwise from outside.
    EXPECT_GT(glm::dot(n.corners[0], glm::cross(n.corners[1], n.corners[2])), 0.0);
  }
}

std::vector<Vec3> test_directions() {
  std::vector<Vec3> dirs = {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}, {1, 1, 0}, {1, 0, 1}, {-1, -2, 0}};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1), up(0, 1);
  for (int i = 0; i < 300; ++i) dirs.emplace_back(u(rng), u(rng), up(rng));
  return dirs;
}

TEST(SkyDome, FindReturnsNodeContainingDirection) {
  const SkyDome dome(6);
  for (const Vec3& d : test_directions()) {
    SkyNodeId above = SkyNodeId::invalid();
    for (int level = 0; level <= 6; ++level) {
      const SkyNodeId id = dome.find(d, level);
      ASSERT_TRUE(id.valid());
      EXPECT_EQ(dome.node(id).level, level);
      EXPECT_TRUE(dome.contains(id, d)) << d.x << " " << d.y << " " << d.z << " level " << level;
      if (above.valid()) {
        EXPECT_EQ(dome.parent(id), above);
      }
      above = id;
    }
    EXPECT_EQ(dome.find_leaf(d), above);
  }
  EXPECT_FALSE(dome.find(Vec3(0, 1, -0.01), 3).valid());
  EXPECT_FALSE(dome.contains(dome.find_leaf(Vec3(0, 0, 1)), Vec3(1, 0, 0.1)));
}

// Horizontal illuminance from the leaves' first moments against the sky's own integral:
// two different quadratures (triangle rules on the dome, Gauss–Kronrod around the sun).
TEST(SkyMoments, HorizontalIlluminanceMatchesSkyForAllTypes) {
  const SkyDome dome;  // level 6, the default
  const std::uint32_t first_leaf = SkyDome::first_id(dome.leaf_level()).value;
  double worst = 0;
  for (int t = 1; t <= 15; ++t)
    for (double altitude : {0.0, 5.0, 30.0, 60.0, 90.0}) {
      const CieSky sky(t, AltitudeAzimuth{altitude, 123.4});
      const SkyMoments m = sky_moments(dome, sky);
      double e = 0;
      for (std::uint32_t i = first_leaf; i < dome.size(); ++i) e += m.m1[i].z;
      const double expected = sky.diffuse_horizontal_illuminance();
      EXPECT_NEAR(e, expected, 1e-6 * expected) << "type " << t << " sun " << altitude;
      worst = std::max(worst, std::abs(e / expected - 1));
    }
  std::printf("worst relative difference of sum(z*M1) from E_dh, level 6: %.2e\n", worst);
}

TEST(SkyMoments, CoarseNodesAreExactSumsOfChildren) {
  const SkyDome dome(4);
  const CieSky sky(12, AltitudeAzimuth{25, 200});
  const SkyMoments m = sky_moments(dome, sky);
  for (std::uint32_t i = 0; i < SkyDome::first_id(4).value; ++i) {
    const auto c = dome.children(SkyNodeId(i));
    const auto at = [&](int j) { return c[static_cast<std::size_t>(j)].value; };
    EXPECT_EQ(m.m0[i], ((m.m0[at(0)] + m.m0[at(1)]) + m.m0[at(2)]) + m.m0[at(3)]);
    EXPECT_EQ(m.m1[i], ((m.m1[at(0)] + m.m1[at(1)]) + m.m1[at(2)]) + m.m1[at(3)]);
  }
  double root_sum = 0;
  for (std::uint32_t i = 0; i < 4; ++i) root_sum += m.m1[i].z;
  EXPECT_NEAR(root_sum, sky.diffuse_horizontal_illuminance(), 1e-6 * root_sum);
}

TEST(SkyMoments, UniformSkyNodeIntegralIsLuminanceTimesSolidAngle) {
  const SkyDome dome(3);  // coarse leaves: the sub-triangle rule must still be exact enough
  const CieSky sky(5, AltitudeAzimuth{50, 0}, SkyScale::zenith_luminance(2));
  const SkyMoments m = sky_moments(dome, sky);
  for (std::uint32_t i = 0; i < dome.size(); ++i) {
    const SkyNode& n = dome.node(SkyNodeId(i));
    EXPECT_NEAR(m.m0[i], 2 * n.solid_angle, 1e-11 * n.solid_angle);
    // The first moment points at the node's centre of mass, inside the node.
    EXPECT_TRUE(dome.contains(SkyNodeId(i), m.m1[i]));
  }
}

TEST(SkyMoments, RgbMomentsAreTintTimesPhotometric) {
  const SkyDome dome(2);
  const CieSky sky(8, AltitudeAzimuth{40, 90}, {}, Rgb(0.8, 1.0, 1.3));
  const SkyMoments m = sky_moments(dome, sky);
  const SkyMomentsRgb rgb = sky_moments_rgb(dome, sky);
  const Vec3 n = glm::normalize(Vec3(0.3, -1, 0.4));
  for (std::uint32_t i = 0; i < dome.size(); ++i) {
    const SkyNodeId id(i);
    EXPECT_NEAR(rgb.m0[i].luminance(), m.m0[i], 1e-12 * m.m0[i]);
    EXPECT_NEAR(rgb.m0[i].b / rgb.m0[i].r, 1.3 / 0.8, 1e-12);
    EXPECT_NEAR(rgb.plane_illuminance(id, n).luminance(), m.plane_illuminance(id, n),
                1e-12 * m.m0[i]);
  }
}

// Σ max(0, n·M1) over the nodes of one level approximates the illuminance on a vertical
// plane: only the nodes that straddle the plane's horizon are wrong, and they shrink.
TEST(SkyMoments, VerticalIlluminanceConvergesWithLevel) {
  const int top = 7;
  const SkyDome dome(top);
  const CieSky sky(12, AltitudeAzimuth{35, 160});
  const SkyMoments m = sky_moments(dome, sky);
  struct Plane {
    const char* name;
    Vec3 normal;
    bool exact;
  };
  // South: its horizon runs along octant edges, so every level is exact.
  const Plane planes[] = {{"south", Vec3(0, -1, 0), true},
                          {"sun azimuth 160", direction_from_altitude_azimuth(0, 160), false},
                          {"west-south-west 250", direction_from_altitude_azimuth(0, 250), false}};
  std::printf("vertical illuminance, CIE 12, sun 35/160, E_dh %.0f lx\n",
              sky.diffuse_horizontal_illuminance());
  std::printf("%-22s %5s %14s %12s\n", "plane", "level", "sum max(0,n.M1)", "rel. error");
  for (const Plane& p : planes) {
    const double reference = sky.plane_illuminance(p.normal);
    double previous_error = 1e300;
    for (int level = 0; level <= top; ++level) {
      double e = 0;
      const std::uint32_t first = SkyDome::first_id(level).value;
      for (std::uint32_t i = first; i < first + SkyDome::level_size(level); ++i)
        e += std::max(0.0, m.plane_illuminance(SkyNodeId(i), p.normal));
      const double error = std::abs(e / reference - 1);
      std::printf("%-22s %5d %14.6f %12.3e\n", p.name, level, e, error);
      if (p.exact) {
        EXPECT_LT(error, 1e-6) << level;
      } else if (level >= 2) {
        EXPECT_LT(error, previous_error) << p.name << " level " << level;
      }
      previous_error = error;
    }
    if (!p.exact) {
      EXPECT_LT(previous_error, 1e-3) << p.name;
    }
  }
}

TEST(SkyMoments, SunBelowHorizonGivesFinitePositiveMoments) {
  const SkyDome dome(3);
  const CieSky sky(13, AltitudeAzimuth{-10, 300});
  const SkyMoments m = sky_moments(dome, sky);
  for (std::uint32_t i = 0; i < dome.size(); ++i) {
    EXPECT_TRUE(std::isfinite(m.m0[i]) && m.m0[i] > 0);
    EXPECT_GE(m.m1[i].z, 0.0);
  }
  double e = 0;
  for (std::uint32_t i = 0; i < 4; ++i) e += m.m1[i].z;
  EXPECT_NEAR(e, sky.diffuse_horizontal_illuminance(), 1e-6 * e);
}

TEST(SkyDome, SolidAngleFormulaMatchesOctant) {
  EXPECT_NEAR(spherical_triangle_solid_angle(Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)), kPi / 2,
              1e-15);
}

}  // namespace
}  // namespace ca
