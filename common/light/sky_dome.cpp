#include "common/light/sky_dome.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/base/error.h"
#include "common/light/cie_sky.h"

namespace ca {

namespace {

std::array<Vec3, 3> child_corners(const std::array<Vec3, 3>& c, int child) {
  const Vec3 m01 = glm::normalize(c[0] + c[1]);
  const Vec3 m12 = glm::normalize(c[1] + c[2]);
  const Vec3 m20 = glm::normalize(c[2] + c[0]);
  switch (child) {
    case 0:
      return {c[0], m01, m20};
    case 1:
      return {m01, c[1], m12};
    case 2:
      return {m20, m12, c[2]};
    default:
      return {m01, m12, m20};
  }
}

// a·(b×c) as a·((b−a)×(c−a)): equal, with far less cancellation for small triangles.
double triple_product(const Vec3& a, const Vec3& b, const Vec3& c) {
  return glm::dot(a, glm::cross(b - a, c - a));
}

// Signed margin of `w` inside a triangle: the smallest of w·(c_i × c_{i+1}). A shared
// edge has the same normal (opposite sign) in both triangles, so comparing margins picks
// the right side of it.
double margin(const SkyNode& n, const Vec3& w) {
  double m = glm::dot(w, glm::cross(n.corners[0], n.corners[1]));
  m = std::min(m, glm::dot(w, glm::cross(n.corners[1], n.corners[2])));
  return std::min(m, glm::dot(w, glm::cross(n.corners[2], n.corners[0])));
}

// ---- Leaf quadrature -----------------------------------------------------------------

// Radon's 7-point rule, exact for polynomials of degree 5 on a triangle (barycentric
// points, weights summing to 1).
struct TrianglePoint {
  double b0, b1, b2, weight;
};
const std::array<TrianglePoint, 7>& triangle_rule() {
  static const std::array<TrianglePoint, 7> rule = [] {
    const double s = std::sqrt(15.0);
    const double a1 = (6 - s) / 21, w1 = (155 - s) / 1200;
    const double a2 = (6 + s) / 21, w2 = (155 + s) / 1200;
    return std::array<TrianglePoint, 7>{{{1.0 / 3, 1.0 / 3, 1.0 / 3, 9.0 / 40},
                                         {a1, a1, 1 - 2 * a1, w1},
                                         {a1, 1 - 2 * a1, a1, w1},
                                         {1 - 2 * a1, a1, a1, w1},
                                         {a2, a2, 1 - 2 * a2, w2},
                                         {a2, 1 - 2 * a2, a2, w2},
                                         {1 - 2 * a2, a2, a2, w2}}};
  }();
  return rule;
}

// Sub-triangles of a leaf are at most this many levels coarser than level 6 (≈1°).
constexpr int kFinestUniformLevel = 6;
// Around the sun and the antisolar point (the kinks of χ itself), cells are refined until
// their size is below kSunGrading times their distance: the rule's error then falls off
// geometrically away from the kink instead of as O(h³) over the neighbouring cells.
constexpr int kSunRefinement = 10;
constexpr double kSunGrading = 0.15;
// Cells on the horizon get this many extra levels where the gradation is steep there.
constexpr int kHorizonRefinement = 2;

struct LeafIntegrator {
  const CieSky& sky;
  Vec3 sun;
  int uniform_depth;  // sub-levels below the leaf everywhere
  int max_depth;      // sub-levels below the leaf next to the sun

  bool near_sun(const std::array<Vec3, 3>& c) const {
    const Vec3 centre = (c[0] + c[1] + c[2]) / 3.0;
    double radius = 0;
    for (const Vec3& corner : c) radius = std::max(radius, glm::length(corner - centre));
    const double distance = std::min(glm::length(sun - centre), glm::length(sun + centre));
    return radius > kSunGrading * distance;
  }
  // exp(b / cos Z) is flat at the horizon but steep just above it (on the scale
  // cos²Z/|b|), which a polynomial rule fits poorly on the lowest row of cells.
  bool steep_horizon(const std::array<Vec3, 3>& c) const {
    const CieSkyType& t = sky.type();
    if (t.a == 0 || std::min({c[0].z, c[1].z, c[2].z}) > 0) return false;
    const double z_hi = std::max({c[0].z, c[1].z, c[2].z});
    return std::abs(t.a) * std::exp(t.b / z_hi) > 1e-16;
  }

  // Adds ∫ L dω and ∫ L ω dω over the spherical triangle c (counter-clockwise).
  void add(const std::array<Vec3, 3>& c, int depth, double& m0, Vec3& m1) const {
    if (depth < uniform_depth || (depth < uniform_depth + kHorizonRefinement && steep_horizon(c)) ||
        (depth < max_depth && near_sun(c))) {
      for (int child = 0; child < 4; ++child) add(child_corners(c, child), depth + 1, m0, m1);
      return;
    }
    // ω = q/|q| with q on the flat triangle: dω = T/|q|³ dA_ref, T = c0·(c1×c2), and the
    // reference triangle has area 1/2.
    const double half_t = 0.5 * triple_product(c[0], c[1], c[2]);
    for (const TrianglePoint& p : triangle_rule()) {
      const Vec3 q = p.b0 * c[0] + p.b1 * c[1] + p.b2 * c[2];
      const double r = glm::length(q);
      const Vec3 w = q / r;
      const double l_domega = sky.luminance(w) * p.weight * half_t / (r * r * r);
      m0 += l_domega;
      m1 += l_domega * w;
    }
  }
};

}  // namespace

double spherical_triangle_solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double numerator = std::abs(triple_product(a, b, c));
  const double denominator = 1 + glm::dot(a, b) + glm::dot(b, c) + glm::dot(c, a);
  return 2 * std::atan2(numerator, denominator);
}

std::uint32_t SkyDome::level_size(int level) {
  CA_CHECK(level >= 0 && level <= kMaxLeafLevel);
  return 4u << (2 * level);
}

SkyNodeId SkyDome::first_id(int level) {
  CA_CHECK(level >= 0 && level <= kMaxLeafLevel + 1);
  return SkyNodeId(((4u << (2 * level)) - 4u) / 3u);
}

SkyDome::SkyDome(int leaf_level) : leaf_level_(leaf_level) {
  if (leaf_level < 0 || leaf_level > kMaxLeafLevel)
    throw InputError("sky dome leaf level " + std::to_string(leaf_level) + " is not in 0.." +
                     std::to_string(kMaxLeafLevel));
  nodes_.resize(first_id(leaf_level + 1).value);

  const Vec3 east(1, 0, 0), north(0, 1, 0), west(-1, 0, 0), south(0, -1, 0), zenith(0, 0, 1);
  const std::array<std::array<Vec3, 3>, 4> octants = {
      {{east, north, zenith}, {north, west, zenith}, {west, south, zenith}, {south, east, zenith}}};
  for (std::uint32_t k = 0; k < 4; ++k) nodes_[k].corners = octants[k];

  for (int level = 0; level <= leaf_level; ++level) {
    const std::uint32_t first = first_id(level).value;
    const std::uint32_t next = first_id(level + 1).value;
    for (std::uint32_t k = 0; k < level_size(level); ++k) {
      SkyNode& n = nodes_[first + k];
      const auto& c = n.corners;
      n.centre = glm::normalize(c[0] + c[1] + c[2]);
      n.solid_angle = spherical_triangle_solid_angle(c[0], c[1], c[2]);
      n.level = level;
      if (level == leaf_level) continue;
      n.first_child = SkyNodeId(next + 4 * k);
      for (int j = 0; j < 4; ++j) {
        SkyNode& child = nodes_[n.first_child.value + j];
        child.corners = child_corners(c, j);
        child.parent = SkyNodeId(first + k);
      }
    }
  }
}

std::span<const SkyNode> SkyDome::level_nodes(int level) const {
  CA_CHECK(level >= 0 && level <= leaf_level_);
  return std::span<const SkyNode>(nodes_).subspan(first_id(level).value, level_size(level));
}

const SkyNode& SkyDome::node(SkyNodeId id) const {
  CA_CHECK_LT(id.value, nodes_.size());
  return nodes_[id.value];
}

std::array<SkyNodeId, 4> SkyDome::children(SkyNodeId id) const {
  const SkyNodeId first = node(id).first_child;
  CA_CHECK(first.valid());
  return {first, SkyNodeId(first.value + 1), SkyNodeId(first.value + 2),
          SkyNodeId(first.value + 3)};
}

bool SkyDome::contains(SkyNodeId id, const Vec3& direction, double tolerance) const {
  const SkyNode& n = node(id);
  const Vec3 w = glm::normalize(direction);
  for (int i = 0; i < 3; ++i) {
    const Vec3 edge_normal = glm::normalize(glm::cross(n.corners[i], n.corners[(i + 1) % 3]));
    if (glm::dot(w, edge_normal) < -tolerance) return false;
  }
  return true;
}

SkyNodeId SkyDome::find(const Vec3& direction, int level) const {
  CA_CHECK(level >= 0 && level <= leaf_level_);
  const double length = glm::length(direction);
  CA_CHECK(length > 0);
  if (direction.z < 0) return SkyNodeId::invalid();
  const Vec3 w = direction / length;

  auto best_of = [&](SkyNodeId first) {
    SkyNodeId best = first;
    double best_margin = margin(nodes_[first.value], w);
    for (std::uint32_t j = 1; j < 4; ++j) {
      const double m = margin(nodes_[first.value + j], w);
      if (m > best_margin) {
        best_margin = m;
        best = SkyNodeId(first.value + j);
      }
    }
    return best;
  };
  SkyNodeId id = best_of(SkyNodeId(0));
  for (int l = 0; l < level; ++l) id = best_of(nodes_[id.value].first_child);
  return id;
}

SkyMoments sky_moments(const SkyDome& dome, const CieSky& sky) {
  SkyMoments out;
  out.m0.assign(dome.size(), 0.0);
  out.m1.assign(dome.size(), Vec3(0));

  const int uniform_depth = std::max(0, kFinestUniformLevel - dome.leaf_level());
  const LeafIntegrator integrator{sky, sky.sun_direction(), uniform_depth,
                                  uniform_depth + kSunRefinement};
  const std::uint32_t first_leaf = SkyDome::first_id(dome.leaf_level()).value;
  for (std::uint32_t i = first_leaf; i < dome.size(); ++i)
    integrator.add(dome.nodes()[i].corners, 0, out.m0[i], out.m1[i]);

  for (int level = dome.leaf_level() - 1; level >= 0; --level) {
    const std::uint32_t first = SkyDome::first_id(level).value;
    for (std::uint32_t i = first; i < first + SkyDome::level_size(level); ++i) {
      const std::uint32_t c = dome.nodes()[i].first_child.value;
      out.m0[i] = ((out.m0[c] + out.m0[c + 1]) + out.m0[c + 2]) + out.m0[c + 3];
      out.m1[i] = ((out.m1[c] + out.m1[c + 1]) + out.m1[c + 2]) + out.m1[c + 3];
    }
  }
  return out;
}

SkyMomentsRgb sky_moments_rgb(const SkyMoments& moments, const Rgb& tint) {
  SkyMomentsRgb out;
  out.m0.reserve(moments.m0.size());
  out.m1.reserve(moments.m1.size());
  for (double m0 : moments.m0) out.m0.push_back(tint * m0);
  for (const Vec3& m1 : moments.m1) out.m1.push_back({tint.r * m1, tint.g * m1, tint.b * m1});
  return out;
}

SkyMomentsRgb sky_moments_rgb(const SkyDome& dome, const CieSky& sky) {
  return sky_moments_rgb(sky_moments(dome, sky), sky.tint());
}

}  // namespace ca
