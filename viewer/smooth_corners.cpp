#include "viewer/smooth_corners.h"

#include <cmath>

#include "common/base/error.h"

namespace ca {

SmoothCorners smooth_corners(const Model& m) {
  std::vector<std::vector<std::uint32_t>> around(m.vertices.size());
  for (std::uint32_t p = 0; p < m.patch_count(); ++p)
    for (std::uint32_t v : m.patch_vertices[p]) around[v].push_back(p);
  const double cos_limit = std::cos(30 * kDegree);
  SmoothCorners c;
  c.offsets.assign(1, 0);
  for (std::uint32_t p = 0; p < m.patch_count(); ++p)
    for (std::uint32_t v : m.patch_vertices[p]) {
      for (std::uint32_t q : around[v])
        if (m.patch_material[q] == m.patch_material[p] &&
            glm::dot(m.patch_normal[q], m.patch_normal[p]) >= cos_limit)
          c.patches.push_back(q);
      c.offsets.push_back(static_cast<std::uint32_t>(c.patches.size()));
    }
  return c;
}

std::vector<Rgb> corner_values(const Model& m, const SmoothCorners& corners,
                               const std::vector<Rgb>& per_patch) {
  CA_CHECK_EQ(per_patch.size(), m.patch_count());
  CA_CHECK_EQ(corners.offsets.size(), 3 * m.patch_count() + 1);
  std::vector<Rgb> out(3 * m.patch_count());
  for (std::size_t c = 0; c < out.size(); ++c) {
    Rgb sum;
    double weight = 0;
    for (std::uint32_t k = corners.offsets[c]; k < corners.offsets[c + 1]; ++k) {
      const std::uint32_t q = corners.patches[k];
      sum += per_patch[q] * m.patch_area[q];
      weight += m.patch_area[q];
    }
    out[c] = weight > 0 ? sum / weight : per_patch[c / 3];
  }
  return out;
}

}  // namespace ca
