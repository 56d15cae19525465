// Smooth shading's corner values (docs/viewer.md): each patch corner gets the area-weighted
// average of the patches around that vertex with the same material and a normal within 30°,
// so creases such as wall/floor edges stay sharp. The renderer's shader applies the same
// rule on the GPU; this CPU version serves the projector output, which needs linear values.
#pragma once

#include <cstdint>
#include <vector>

#include "common/base/types.h"
#include "common/evaluation/model.h"

namespace ca {

// Per patch corner (3 per patch, in patch_vertices order): the patches averaged there are
// patches[offsets[c] .. offsets[c + 1]).
struct SmoothCorners {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> patches;
};

SmoothCorners smooth_corners(const Model& model);

// The value at each corner (3 per patch) from one value per patch.
std::vector<Rgb> corner_values(const Model& model, const SmoothCorners& corners,
                               const std::vector<Rgb>& per_patch);

}  // namespace ca
