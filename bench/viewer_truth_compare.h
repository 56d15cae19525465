// The viewer's HDR picture against ca-pathtrace's image of the same camera (docs/viewer.md,
// "The picture against the path tracer"): per-pixel luminance error and where the sun
// patch's edge lies in each.
#pragma once

#include <cstdint>
#include <vector>

namespace ca {

// Which pixels a comparison takes, per pixel (row-major, top row first).
enum class PixelClass : std::uint8_t {
  Skip,     // nothing drawn, the sun's disc (not drawn by the path tracer) or its rim
  Room,     // an opaque surface
  Outside,  // seen through glazing or the open sky
};

struct LuminanceError {
  std::size_t pixels = 0;
  double median = 0, p95 = 0;  // of |L_viewer − L_truth| / L_truth
};

// Over the pixels of `which` class where the truth is > 0.
LuminanceError luminance_error(const std::vector<double>& viewer, const std::vector<double>& truth,
                               const std::vector<PixelClass>& classes, PixelClass which);

struct EdgeOffset {
  std::size_t edge_pixels = 0;  // on the viewer's sun-patch edge
  double median = 0, p95 = 0;   // distance (pixels) to the truth's edge
  double threshold_cdm2 = 0;    // lit above it
};

// The sun patch on the pixels of `floor` (true: the floor is seen there): lit where the
// luminance exceeds a threshold that splits the viewer's floor pixels into two classes in log
// luminance (isodata: midway between the classes' mean logs; the same threshold for both
// pictures), the truth first smoothed 3×3 over floor pixels against its sampling noise. Edge
// pixels within 2 pixels of the picture's border are left out (an edge along the border has no
// counterpart to be found). The edge is a lit floor pixel next to an unlit floor pixel.
// Empty (0 edge pixels) where the viewer shows no edge.
EdgeOffset sun_patch_edge_offset(const std::vector<double>& viewer,
                                 const std::vector<double>& truth, const std::vector<bool>& floor,
                                 int width, int height);

}  // namespace ca
