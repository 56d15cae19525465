// Hand-made PatchMesh pieces for the ray tests and benchmarks (no scene file, no
// make_patches): rectangles cut into grids of right triangles.
#pragma once

#include <functional>

#include "common/scene/patches.h"
#include "precompute/form_factors.h"

namespace ca::test {

struct PatchRange {
  PatchId::Value begin = 0, end = 0;
  bool contains(PatchId p) const { return p.value >= begin && p.value < end; }
};

// Appends the rectangle corner + s u + t v (s, t in [0, 1]) as n × m cells of two right
// triangles each; the front (normal) side is cross(u, v). Vertices are shared inside the
// rectangle, not with earlier ones. The vertex → patch CSR is left empty.
inline PatchRange add_rectangle(PatchMesh& mesh, const Vec3& corner, const Vec3& u, const Vec3& v,
                                int n, int m, MaterialId material) {
  const auto first_vertex = static_cast<VertexId::Value>(mesh.vertices.size());
  for (int j = 0; j <= m; ++j) {
    for (int i = 0; i <= n; ++i) {
      mesh.vertices.push_back(corner + (static_cast<double>(i) / n) * u +
                              (static_cast<double>(j) / m) * v);
    }
  }
  const FaceId face(mesh.patches.empty() ? 0 : mesh.patches.back().face.value + 1);
  const Vec3 normal = glm::normalize(glm::cross(u, v));
  const auto vertex = [&](int i, int j) {
    return VertexId(first_vertex + static_cast<VertexId::Value>(j * (n + 1) + i));
  };
  PatchRange range{static_cast<PatchId::Value>(mesh.patches.size()), 0};
  const auto add = [&](VertexId a, VertexId b, VertexId c) {
    Patch p;
    p.vertices = {a, b, c};
    p.material = material;
    p.face = face;
    const Vec3& pa = mesh.vertices[a.value];
    const Vec3& pb = mesh.vertices[b.value];
    const Vec3& pc = mesh.vertices[c.value];
    p.area = 0.5 * glm::length(glm::cross(pb - pa, pc - pa));
    p.normal = normal;
    p.centroid = (pa + pb + pc) / 3.0;
    mesh.patches.push_back(p);
  };
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < n; ++i) {
      add(vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1));
      add(vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1));
    }
  }
  range.end = static_cast<PatchId::Value>(mesh.patches.size());
  return range;
}

// Area-weighted form factor from the patches `from` to the patches `to`, each entry scaled
// by `weight(glazing)` (1 by default: glazing ignored).
inline double total_form_factor(
    const PatchMesh& mesh, const std::vector<FormFactorRow>& rows, PatchRange from, PatchRange to,
    const std::function<double(const GlazingSymbol&)>& weight = [](const GlazingSymbol&) {
      return 1.0;
    }) {
  double area = 0, flux = 0;
  for (PatchId::Value i = from.begin; i < from.end; ++i) {
    const double a = mesh.patches[i].area;
    area += a;
    for (const FormFactorEntry& e : rows[i].entries) {
      if (to.contains(e.patch)) flux += a * e.value * weight(e.glazing);
    }
  }
  return flux / area;
}

}  // namespace ca::test
