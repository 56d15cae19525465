// Linear HDR images on disk: Radiance RGBE (.hdr, "#?RADIANCE", FORMAT=32-bit_rle_rgbe, flat
// scanlines, top row first) and OpenEXR (.exr, 32-bit float
// R, G, B, no compression loss). Both are written atomically (common/file/atomic_write.h): a
// failure leaves no partial file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ca {

// r, g, b floats per pixel, top row first; values are linear (e.g. cd/m² per channel).
struct HdrImage {
  int width = 0, height = 0;
  std::vector<float> rgb;
  const float* pixel(int x, int y) const { return &rgb[3 * (std::size_t(y) * width + x)]; }
};

enum class HdrFormat { Rgbe, Exr };

// By the extension: .hdr or .pic → RGBE, .exr → OpenEXR; InputError naming `flag` otherwise.
HdrFormat hdr_format_of(const std::filesystem::path& path, const std::string& flag);

// Writes `image` in the format of the extension; InputError starting with `flag` and naming
// the path when it cannot be written. RGBE: the values as given (cd/m² per channel) with
// EXPOSURE=179 and sRGB PRIMARIES in the header, so that Radiance's tools, which divide by
// the exposure, read radiance in W/sr/m² (Radiance's luminous efficacy 179 lm/W) and
// luminance in cd/m².
void write_hdr_image(const HdrImage& image, const std::filesystem::path& path,
                     const std::string& flag);

// Reads an RGBE file (flat or run-length encoded scanlines); InputError on a bad file. For
// the tests and for comparisons.
HdrImage read_rgbe(const std::filesystem::path& path);

// One pixel as RGBE bytes and back (Ward's shared-exponent encoding, in Graphics Gems II).
void rgbe_from_float(const float rgb[3], unsigned char rgbe[4]);
void float_from_rgbe(const unsigned char rgbe[4], float rgb[3]);

}  // namespace ca
