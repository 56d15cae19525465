// Polygons of the model into triangles, and the shape measures that decide which triangles
// are too degenerate to keep.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "common/base/types.h"

namespace ca {

using TriangleIndices = std::array<std::uint32_t, 3>;

// Appends the triangles of `polygon` (indices into `positions`, in winding order) to `out`,
// keeping the winding. Strictly convex polygons are fanned from their first vertex; others
// (concave ones such as an L-shaped floor, or ones with collinear vertices, where a fan
// would give triangles outside the polygon or of zero area) are ear-clipped in the plane of
// their Newell normal. Returns false when ear clipping found no ear (a self-intersecting or
// badly non-planar polygon); the rest is then fanned, so the caller can warn.
bool triangulate_polygon(std::span<const Vec3> positions, std::span<const std::uint32_t> polygon,
                         std::vector<TriangleIndices>* out);

struct TriangleShape {
  double area = 0;                // same units as the positions, squared
  double smallest_angle_rad = 0;  // 0 for a zero-area triangle
};
TriangleShape triangle_shape(const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace ca
