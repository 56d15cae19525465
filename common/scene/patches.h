// Cutting the scene's surfaces into patches: near-equilateral triangles whose edges are no
// longer than the global patch size (or their material's own size).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/base/types.h"
#include "common/scene/scene.h"

namespace ca {

struct Patch {
  std::array<VertexId, 3> vertices;  // counter-clockwise seen from the front (normal side)
  MaterialId material;
  FaceId face;      // source polygon of the model
  double area = 0;  // m²
  Vec3 normal;      // unit, world frame
  Vec3 centroid;    // world frame
};

struct PatchMesh {
  std::vector<Vec3> vertices;  // world frame, shared between neighbouring patches
  std::vector<Patch> patches;
  // Vertex → patches around it, CSR: the patches of vertex v are
  // vertex_patches[vertex_patch_offsets[v] .. vertex_patch_offsets[v + 1]).
  std::vector<std::uint32_t> vertex_patch_offsets;
  std::vector<PatchId> vertex_patches;

  std::size_t size() const { return patches.size(); }
  const Patch& operator[](PatchId id) const { return patches[id.value]; }
};

// Cuts every triangle of the scene. Edges shared by two triangles are split identically on
// both sides (no cracks, no T-junctions), using the smaller of the two sides' sizes.
// Edge-adjacent coplanar triangles of one material are cut as one surface (a long thin
// rectangle's diagonal would otherwise force slivers), so a patch may straddle two model
// polygons: its `face` and `normal` are those of the model triangle holding its centroid.
// Deterministic: the same scene gives the same patches, in the same order.
PatchMesh make_patches(const Scene& scene);

}  // namespace ca
