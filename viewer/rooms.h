// Rooms found in a model, and the unfolded interior elevation of one (docs/viewer.md): the floor
// in the middle, the walls folded out around it, the ceiling folded out beyond one wall, each
// surface showing its lit colours.
//
// A room is a connected floor (upward-facing diffuse patches, ≥ 1 m²) with a ceiling above
// it (downward-facing patches covering at least half of it) and every patch between the two
// that faces into the space above the floor — and, within 0.6 m of the floor's edge (in the
// wall's thickness), the glazing and the reveals, sills and soffits that see the inside
// (from the file's transport rows).
//
// Unfolding works on the room's planes (coplanar patches, whatever their material): a tree
// grows from the floor; a plane that shares a vertex with a plane of the tree is folded
// about their common line onto it (rotated until their normals agree), and a plane parallel
// to one of the tree (glazing behind a reveal, a table top over the floor) is moved onto it
// along the normal. Rotations keep the interior faces facing up, so the layout is seen from
// above like a plan. Deeper planes lie slightly higher, so a folded reveal covers the glass
// it frames.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/evaluation/model.h"
#include "common/file/model_file.h"

namespace ca {

struct Room {
  std::string name;                // "room 1 (floor: oak, 20.0 m²)"
  double floor_z = 0, height = 0;  // m
  double floor_area_m2 = 0;
  Vec3 centre;                         // of the floor, at mid height
  std::vector<std::uint32_t> patches;  // ascending
};

// For each of `receivers` (patch ids, ascending), the patches it sees.
using SeenFrom = std::function<std::vector<std::vector<std::uint32_t>>(
    const std::vector<std::uint32_t>& receivers)>;

// From the file's transport rows; empty function when the file has none.
SeenFrom seen_from_transport(const ModelFile& file);

// Rooms ordered by floor height, then by the floor's centre (x, then y); names number them.
std::vector<Room> find_rooms(const Model& tables, const SeenFrom& seen_from);

struct UnfoldedRoom {
  // Per patch of the model, its three corners in the layout (world units; z the floor's
  // height plus the depth offset). Patches outside the room have all corners at one point.
  std::vector<std::array<Vec3, 3>> corners;
  std::vector<bool> shown;                     // per patch
  Vec3 lo, hi;                                 // bounds of the shown corners
  std::size_t planes = 0, planes_dropped = 0;  // dropped: attached to nothing
};

UnfoldedRoom unfold_room(const Model& tables, const Room& room);

}  // namespace ca
