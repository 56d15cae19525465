// From light to display values (docs/viewer.md): exposure, the tone curve, sRGB encoding and
// the false-colour scale. The shaders of viewer/renderer.cpp implement the same formulas;
// these CPU versions pick the exposure and the scale from the patches and serve the tests.
//
//   k  = 1 / (1.2 · 2^EV)                 exposure scale of EV (ISO 100, saturation-based)
//   c  = k · L                            L: linear sRGB radiance, cd/m² per channel
//   Y  = luminance(c);  Y' = Y / (1 + Y)  Reinhard's curve, on luminance (keeps the hue)
//   c' = clamp(c · Y'/Y, 0, 1);  pixel = sRGB-encode(c')
#pragma once

#include <string>
#include <vector>

#include "common/base/types.h"

namespace ca {

enum class ExposureMode {
  Manual,      // the EV given
  AutoMedian,  // the area-weighted median luminance maps to Reinhard's key 0.18
  AutoP95,     // the area-weighted 95th percentile maps to 1 (display 0.5 before sRGB)
};

// "auto", "p95" or a number (EV); InputError otherwise.
struct ExposureSetting {
  ExposureMode mode = ExposureMode::AutoMedian;
  double ev = 0;
  static ExposureSetting parse(const std::string& text);
};

double exposure_scale_of_ev(double ev);  // k
double ev_of_exposure_scale(double k);

// Area-weighted quantile q (0..1) of `values`; 0 if the weights sum to 0.
double weighted_quantile(const std::vector<double>& values, const std::vector<double>& weights,
                         double q);

// The EV for the patches' luminances (cd/m²) and areas.
double choose_ev(const ExposureSetting& setting, const std::vector<double>& luminance,
                 const std::vector<double>& area);

// Display value (encoded sRGB, 0..1) of radiance `radiance` at exposure scale k.
Rgb tone_map(const Rgb& radiance, double k);

// False colour: log10 scale between lo and hi onto a blue–cyan–green–yellow–red ramp.
Rgb false_colour(double value, double lo, double hi);  // linear 0..1 display colour, not encoded
// Decades around the 2nd–98th area-weighted percentiles of the positive values.
void false_colour_range(const std::vector<double>& values, const std::vector<double>& area,
                        double* lo, double* hi);

}  // namespace ca
