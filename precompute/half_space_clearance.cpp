#include "precompute/half_space_clearance.h"

#include <algorithm>
#include <limits>

namespace ca {

namespace {

constexpr std::uint32_t kLeafTriangles = 8;

// The largest n·x over a box.
double support(const Vec3& n, const Vec3& lo, const Vec3& hi) {
  double s = 0;
  for (int k = 0; k < 3; ++k) s += std::max(n[k] * lo[k], n[k] * hi[k]);
  return s;
}

}  // namespace

HalfSpaceClearance::HalfSpaceClearance(const PatchMesh& mesh) {
  triangles_.reserve(mesh.size());
  for (const Patch& p : mesh.patches)
    triangles_.push_back({mesh.vertices[p.vertices[0].value], mesh.vertices[p.vertices[1].value],
                          mesh.vertices[p.vertices[2].value]});
  if (!triangles_.empty()) build(0, static_cast<std::uint32_t>(triangles_.size()));
}

// Median split along the box's longest axis, by triangle centroid; the root is node 0.
std::uint32_t HalfSpaceClearance::build(std::uint32_t begin, std::uint32_t end) {
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back({});
  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (std::uint32_t t = begin; t < end; ++t)
    for (const Vec3& v : triangles_[t]) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
  nodes_[index].lo = lo;
  nodes_[index].hi = hi;
  nodes_[index].begin = begin;
  nodes_[index].end = end;
  if (end - begin <= kLeafTriangles) return index;
  const Vec3 size = hi - lo;
  const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
  const std::uint32_t mid = begin + (end - begin) / 2;
  auto centre = [axis](const std::array<Vec3, 3>& t) {
    return t[0][axis] + t[1][axis] + t[2][axis];
  };
  std::nth_element(triangles_.begin() + begin, triangles_.begin() + mid, triangles_.begin() + end,
                   [&](const auto& a, const auto& b) { return centre(a) < centre(b); });
  const std::uint32_t left = build(begin, mid);
  const std::uint32_t right = build(mid, end);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

bool HalfSpaceClearance::clear(const Vec3& point, const Vec3& normal, double tolerance) const {
  if (nodes_.empty()) return true;
  std::vector<std::uint32_t> stack{0};
  while (!stack.empty()) {
    const Node& node = nodes_[stack.back()];
    stack.pop_back();
    if (support(normal, node.lo - point, node.hi - point) <= tolerance)
      continue;  // wholly behind or on it
    if (node.left == 0) {
      for (std::uint32_t t = node.begin; t < node.end; ++t)
        for (const Vec3& v : triangles_[t])
          if (glm::dot(normal, v - point) > tolerance) return false;
      continue;
    }
    stack.push_back(node.right);
    stack.push_back(node.left);
  }
  return true;
}

}  // namespace ca
