// Meshing one planar region (a polygon with holes, in its own 2D frame) into near-equilateral
// triangles no longer than a given size, keeping every boundary point and segment as given:
// the caller splits shared boundaries once, so neighbouring regions meet without cracks.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/base/types.h"

namespace ca {

struct PlanarRegion {
  std::vector<Vec2> points;  // boundary points; all of them are vertices of the result
  // Boundary segments between points, directed so that the region lies on their left (outer
  // loops counter-clockwise, holes clockwise). Each must be no longer than `size`.
  std::vector<std::array<std::uint32_t, 2>> segments;
  double size = 0;  // longest edge allowed
};

struct PlanarMeshOptions {
  double min_angle_deg = 28;  // triangles below it are refined where the boundary allows
  int smoothing_passes = 4;
};

struct PlanarMesh {
  // The region's points (same indices), followed by the interior points added.
  std::vector<Vec2> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise
};

// Constrained Delaunay triangulation of the boundary, filled with a triangular lattice, refined
// until no edge exceeds `size` and (where no boundary segment is in the way) no angle is below
// `min_angle_deg`, then smoothed. No point is added on a boundary segment. Topology decisions
// use exact integer predicates on coordinates snapped to a 2^27 grid over the region's extent;
// the returned coordinates are the unsnapped ones. Throws InternalError when the segments
// cross or do not close into loops.
PlanarMesh mesh_planar_region(const PlanarRegion& region, const PlanarMeshOptions& options = {});

// Smallest interior angle of a triangle, in radians (0 when degenerate).
double smallest_angle(const Vec2& a, const Vec2& b, const Vec2& c);

}  // namespace ca
