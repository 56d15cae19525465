// Whether anything of the scene lies in front of a receiver's plane (docs/method.md, "Direct
// light"). When nothing does, every ray a receiver casts into its front half-space escapes:
// its sky and ground are visible through no glazing, proven with no ray. This is what an
// outside wall or a roof of a building without overhangs is, and those are the receivers the
// culling through openings (precompute/portal_culling.h) cannot help.
//
// A bounding-box tree over the patches; a query visits only the boxes that reach past the
// plane, so a receiver on the building's hull costs a few boxes along its plane.
//
// Why it is exact: rays leave a receiver from eps(p) in front of its plane (RayScene::
// spawn_ray) and move away from it. A triangle none of whose vertices is more than a quarter
// of the smallest eps above the plane lies wholly below every origin by at least 3/4 eps,
// and the float rounding of origins and vertices is below eps/16 (RayScene's eps is 2⁻²⁰ of
// the scene's size, float rounding 2⁻²⁴), so no such ray can meet it. Coplanar neighbours
// and the receiver's own patch are of this kind.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/base/types.h"
#include "common/scene/patches.h"

namespace ca {

class HalfSpaceClearance {
 public:
  // Finds nothing in front of any plane (an empty scene).
  HalfSpaceClearance() = default;
  explicit HalfSpaceClearance(const PatchMesh& mesh);

  // Whether no patch vertex lies more than `tolerance` in front of the plane through
  // `point` with unit `normal`.
  bool clear(const Vec3& point, const Vec3& normal, double tolerance) const;

 private:
  struct Node {
    Vec3 lo, hi;  // bounding box of the node's triangles
    // A leaf holds triangles_[begin, end); an inner node (left ≠ 0) has two children.
    std::uint32_t begin = 0, end = 0;
    std::uint32_t left = 0, right = 0;
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end);

  std::vector<std::array<Vec3, 3>> triangles_;
  std::vector<Node> nodes_;
};

}  // namespace ca
