// From the radiance of what is in view to display values: the two display models of ca-view
// (docs/viewer.md "Display models").
//
// Photographic: a camera. Exposure k = 1/(1.2·2^EV), EV from --exposure (auto: the median
//   luminance of the visible pixels ↦ Reinhard's key 0.18; p95: their 95th percentile ↦ 1),
//   Reinhard's curve on luminance, sRGB (viewer/tone_map.h).
// Perceived (default): a person in the room, adapted to what they see.
//   1. Adaptation luminance La: the log-average luminance of the visible pixels of the room,
//      not of the outside (sky, sun, ground, what is seen through glazing): a person in the
//      room adapts to the room. Only a view without any room pixel adapts to the outside.
//   2. Adapting light: the mean chromaticity of the light falling on what is in view of the
//      room (per pixel the irradiance of its surface, divided by its luminance, so that a
//      bright window does not outweigh the room and surface colours do not count), and
//      CAT16 (common/colour/colour.h) from it to D65 with CAM16's degree of adaptation D(La).
//   3. Luminance: Ward's (1994) contrast-based scale factor, a model of the visibility of
//      contrast at the eye's adaptation level (Blackwell's threshold data):
//        Ld = sf·L,  sf = [(1.219 + (Ldmax/2)^0.4) / (1.219 + La^0.4)]^2.5,
//      onto the sRGB reference display (white Ldmax = 80 cd/m², IEC 61966-2-1); lowered where
//      needed so that the surfaces' 95th-percentile luminance stays within Ldmax (the
//      lightest surfaces in view look white: the anchoring rule of Gilchrist et al. 1999).
//      Glazing, sky and sun pixels do not anchor; they and sunlit spots above the anchor are
//      compressed by a shoulder above 0.8·Ldmax instead of clipped.
//   4. Colour: the adapted radiance scaled to the display luminance (the hue kept), divided
//      by Ldmax; a colour beyond the display's gamut is scaled down until its largest
//      component is 1 (hue and saturation kept, not clipped per channel); sRGB-encoded.
// The renderer's display shader implements the same mapping from the uniforms below; the
// CPU version (display()) serves the colour card's lit swatches, the projector preview and
// the tests.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "common/base/types.h"
#include "viewer/tone_map.h"

namespace ca {

enum class DisplayMode { Perceived, Photographic };

// "perceived" or "photographic"; InputError naming --display otherwise.
DisplayMode parse_display_mode(const std::string& name);
const char* display_mode_name(DisplayMode mode);

// The display the perceived model maps onto: the sRGB reference display's white, cd/m².
inline constexpr double kDisplayWhiteLuminance = 80.0;

// One visible pixel.
struct ViewSample {
  Rgb radiance;         // cd/m² per channel
  Rgb light;            // the irradiance of the surface seen there (any scale); 0: use radiance
  bool surface = true;  // false for what shines by itself or through glazing (window, sky, sun)
  bool outside = false;  // the sky, the sun, the ground or anything seen through glazing
};

struct DisplayMapping {
  static constexpr int kCurvePoints = 64;

  DisplayMode mode = DisplayMode::Perceived;
  double ev = 0;  // photographic: the exposure; perceived: the photographic auto EV, for reference

  // Perceived.
  double adapting_luminance = 0;  // La, cd/m²
  Rgb adapting_white{1, 1, 1};    // linear sRGB of the adapting light, luminance 1
  double degree = 1;              // D of CAT16
  glm::dmat3 adaptation{1.0};     // linear sRGB → linear sRGB, adapted to D65
  double scale = 1;               // sf: display cd/m² per world cd/m²
  bool anchored = false;          // sf was lowered to keep the lightest surfaces within white
  // log10 of (display luminance / white) at log10 world luminance
  // log_lo + i·(log_hi − log_lo)/(kCurvePoints − 1); below, slope 1 from the first point;
  // above, the last value.
  double log_lo = 0, log_hi = 1;
  std::array<double, kCurvePoints> curve{};

  // log10(display fraction) of an adapted luminance (cd/m²) > 0.
  double log_display(double luminance) const;
  // Encoded sRGB (0..1) of a linear radiance (cd/m² per channel).
  Rgb display(const Rgb& radiance) const;
  // "perceived (Ward 1994 contrast scale 0.148, CAT16 D 1.00 to the light seen, La 379
  // cd/m2)" or "photographic, EV 9.5"
  std::string describe() const;
};

// The mapping for the visible pixels. Photographic takes the exposure setting; perceived
// takes a manual EV as fixing La = 0.18 / k(EV) (the luminance the photographic key would
// put at mid grey) and then does not anchor; auto and p95 are from the pixels.
DisplayMapping choose_display_mapping(DisplayMode mode, const ExposureSetting& exposure,
                                      const std::vector<ViewSample>& visible);

}  // namespace ca
