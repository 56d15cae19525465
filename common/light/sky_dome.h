// The sky dome: the upper hemisphere as a hierarchy of spherical triangles, and the light of
// a CIE sky integrated over every node.
//
// Level 0 is the 4 octant triangles of the upper hemisphere (NE, NW, SW, SE: each two
// horizon corners and the zenith). A node's 4 children come from its corners and its
// normalised edge midpoints; since an arc's midpoint stays on its great circle, the
// children tile the parent exactly and edges on the horizon stay exactly on it (z == 0).
// Level L has 4·4^L nodes; level 6 has 16,384 leaves of ≈1°.
//
// All nodes lie in one array, breadth-first: level 0 first (ids 0..3), then level 1
// (4..19), ... The children of the k-th node of level L are the nodes
// first_id(L+1) + 4k + 0..3, in the order: corner 0, corner 1, corner 2, centre.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/base/types.h"

namespace ca {

class CieSky;

struct SkyNode {
  std::array<Vec3, 3> corners;  // unit; counter-clockwise seen from outside the sphere
  Vec3 centre;                  // unit: the normalised sum of the corners
  double solid_angle = 0;       // sr, exact (Van Oosterom–Strackee)
  int level = 0;
  SkyNodeId parent;       // invalid at level 0
  SkyNodeId first_child;  // children first_child + 0..3; invalid at the leaf level
};

class SkyDome {
 public:
  static constexpr int kDefaultLeafLevel = 6;
  static constexpr int kMaxLeafLevel = 10;  // 5.6 M nodes; finer is never useful

  // leaf_level in 0..kMaxLeafLevel; throws InputError otherwise.
  explicit SkyDome(int leaf_level = kDefaultLeafLevel);

  int leaf_level() const { return leaf_level_; }
  std::size_t size() const { return nodes_.size(); }

  // Breadth-first numbering, independent of the leaf level.
  static std::uint32_t level_size(int level);  // 4·4^level
  static SkyNodeId first_id(int level);        // 4·(4^level − 1)/3

  std::span<const SkyNode> nodes() const { return nodes_; }
  std::span<const SkyNode> level_nodes(int level) const;  // level 0..leaf_level
  std::span<const SkyNode> leaves() const { return level_nodes(leaf_level_); }
  const SkyNode& node(SkyNodeId id) const;
  SkyNodeId parent(SkyNodeId id) const { return node(id).parent; }
  bool is_leaf(SkyNodeId id) const { return node(id).level == leaf_level_; }
  // CA_CHECKs that `id` is not a leaf.
  std::array<SkyNodeId, 4> children(SkyNodeId id) const;

  // Whether `direction` (need not be unit) lies in the node, its edges included up to
  // `tolerance` (a distance on the unit sphere).
  bool contains(SkyNodeId id, const Vec3& direction, double tolerance = 1e-12) const;
  // The node of `level` (0..leaf_level) that contains `direction` (need not be unit,
  // non-zero); on a shared edge or corner one of the nodes that share it. Directions below
  // the horizon (z < 0) are in no node: invalid().
  SkyNodeId find(const Vec3& direction, int level) const;
  SkyNodeId find_leaf(const Vec3& direction) const { return find(direction, leaf_level_); }

 private:
  int leaf_level_;
  std::vector<SkyNode> nodes_;
};

// The light of one sky over every node of a dome, indexed by SkyNodeId::value.
//
//   m0 = ∫ L dω         in cd·sr/m² = lm/m² (lux-dimensioned): the illuminance the node
//                       would give a surface that faced every one of its directions
//   m1 = ∫ L ω dω       in lx, a vector: n·m1 is the illuminance on a plane with unit
//                       normal n from the node when all of it is in front of the plane
//
// Leaves are integrated with a 7-point degree-5 triangle rule on sub-triangles of ≤ 1°
// (the leaf itself at level ≥ 6), refined 10 levels further around the sun, where the
// indicatrix has a kink. Coarser nodes are the sums of their children, added in the order
// ((c0 + c1) + c2) + c3, so every node equals the sum of its children to the bit.
struct SkyMoments {
  std::vector<double> m0;
  std::vector<Vec3> m1;

  double plane_illuminance(SkyNodeId id, const Vec3& normal) const {
    return glm::dot(normal, m1[id.value]);
  }
};
SkyMoments sky_moments(const SkyDome& dome, const CieSky& sky);

// The same per colour channel: the photometric moments times the sky's tint (luminance 1).
struct SkyMomentsRgb {
  std::vector<Rgb> m0;
  std::vector<std::array<Vec3, 3>> m1;  // r, g, b

  Rgb plane_illuminance(SkyNodeId id, const Vec3& normal) const {
    const auto& m = m1[id.value];
    return {glm::dot(normal, m[0]), glm::dot(normal, m[1]), glm::dot(normal, m[2])};
  }
};
SkyMomentsRgb sky_moments_rgb(const SkyMoments& moments, const Rgb& tint);
SkyMomentsRgb sky_moments_rgb(const SkyDome& dome, const CieSky& sky);

// Solid angle of the spherical triangle with unit corners a, b, c (Van Oosterom–Strackee):
// tan(Ω/2) = |a·(b×c)| / (1 + a·b + b·c + c·a).
double spherical_triangle_solid_angle(const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace ca
