// The openings of an envelope, found from the patches alone (docs/method.md, "Direct light").
// The envelope is any chosen set of patches; its openings are its glazing and its holes, i.e.
// the loops of its boundary edges (edges used by an odd number of its patches: the mod-2
// boundary), each closed by a cap (a fan of triangles from its first vertex).
//
// The envelope plus the caps is closed (every edge used an even number of times). A point is
// inside it when a ray from it crosses that surface an odd number of times; then EVERY ray
// from the point crosses it, so a ray that escapes to the sky or the ground, which crosses no
// opaque patch, crosses a glazing patch or a cap of the envelope. From such a point a
// direction that meets no opening cannot escape: that is what direct light may skip. This
// holds for any choice of envelope; the choice (portal_culling.h) only decides how much.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "common/base/types.h"
#include "common/scene/patches.h"

namespace ca {

// A bounding sphere of a part (about 0.1 m) of one opening: a connected group of glazing
// patches, or one hole's cap.
struct Opening {
  Vec3 centre;
  double radius = 0;
  bool glazing = false;  // false: a hole
};

struct Openings {
  std::vector<Opening> openings;
  std::vector<std::array<Vec3, 3>> caps;  // the holes' cap triangles
  std::size_t boundary_edges = 0;         // used by an odd number of patches
  std::size_t holes = 0;                  // boundary loops
  std::size_t panes = 0;                  // connected groups of glazing patches
};

// `is_glazing(patch)`: rays pass through the patch; `in_envelope(patch)`: the envelope.
Openings find_openings(const PatchMesh& mesh, const std::function<bool(PatchId)>& is_glazing,
                       const std::function<bool(PatchId)>& in_envelope);

}  // namespace ca
