// The reflectance of the real surfaces a projector lights (docs/projector.md): the model's
// own materials (the scene file's colours, i.e. the surfaces as they are), a JSON map of
// material name → colour that overrides some of them, or a PNG per projector pixel.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/base/types.h"
#include "common/evaluation/model.h"

namespace ca {

class SurfaceReflectance {
 public:
  // `path`: "" (the model's materials), a .json map {"wall": [r, g, b] | "#rrggbb", ...}
  // (linear rgb or sRGB hex, as in the scene file; unnamed materials keep the scene file's
  // colour) or a .png of width × height projector pixels (sRGB-encoded, 8 or 16 bits).
  // InputError with file:line for unknown or glazing materials, values outside 0..1, a PNG
  // of another size or one that can't be read.
  static SurfaceReflectance load(const std::string& path, const Model& model, int width,
                                 int height);

  // The reflectance at projector pixel (x, y) showing `material`.
  Rgb at(std::uint32_t material, int x, int y) const;
  // "the model's materials", "per material from F (n named)", "per pixel from F".
  const std::string& description() const { return description_; }

 private:
  std::vector<Rgb> per_material_;
  std::vector<Rgb> per_pixel_;  // row-major, top row first; empty: per material
  int width_ = 0;
  std::string description_;
};

}  // namespace ca
