// Linear images of radiance (cd/m² per linear-sRGB channel): Radiance RGBE (.hdr, flat
// scanlines) and OpenEXR (.exr, 32-bit float R, G, B), chosen by extension. Written
// atomically (common/atomic_write.h).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "common/types.h"

namespace ca::pathtrace {

struct LinearImage {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;  // row-major, top row first
  const Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

// InputError for an extension other than .hdr or .exr (naming `flag`).
void check_image_path(const std::filesystem::path& path, const char* flag);
void write_image(const std::filesystem::path& path, const LinearImage& image);

// The RGBE bytes of one pixel (Greg Ward's shared-exponent encoding) and back.
std::array<unsigned char, 4> rgbe_encode(const Rgb& c);
Rgb rgbe_decode(const std::array<unsigned char, 4>& rgbe);
// Reads a flat (not run-length encoded) .hdr as written here; InputError otherwise.
LinearImage read_radiance_hdr(const std::filesystem::path& path);

}  // namespace ca::pathtrace
