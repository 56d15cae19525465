// Radiometric calibration of a projector with a camera (docs/projector.md, "Radiometric
// calibration"): the projector shows a dark frame (switched off: ambient light only), grey
// flat fields and Gray-code stripes; from the camera's pictures of them come the projector's
// response curve per channel (the calibration file's `output.response_table`) and the real
// surfaces' reflectance per projector pixel (the `--projector-surface` PNG).
//
// Model, per camera pixel and channel c (the projector's, docs/projector.md):
//   C_c = k_c · ρ_c/π · (A_c + E · w_c · P_c(i)),  k_c the camera's unknown gain.
// The dark frame gives k ρ A/π; the flat fields minus it are k ρ E w P(i), so
// P_c(i)/P_c(1) = (C_c(i) − C_c(off)) / (C_c(1) − C_c(off)) whatever k, ρ, E and A; and
// ρ_c ∝ (C_c(1) − C_c(off)) / E, anchored by a reference card of known reflectance.
// The camera must be linear or its response known (linearise() undoes it); the projector's
// channels are taken as independent, as the compensation does.
#pragma once

#include <cstdint>
#include <vector>

#include "common/base/types.h"
#include "viewer/projector_compensation.h"
#include "viewer/renderer.h"

namespace ca {

// The sequence to project, in this order: the dark frame (the projector off: shown black
// here, but switch it off or cap the lens, its black level is measured against it), one grey
// flat field per level, then per bit of the column index (most significant first) its Gray-code
// stripes and their inverse, then the same for the row index.
struct RadiometricPatterns {
  int width = 0, height = 0;
  std::vector<double> levels;  // rising, from 0 to 1
  int column_bits = 0, row_bits = 0;

  RadiometricPatterns(int width, int height, std::vector<double> levels);
  int count() const { return 1 + int(levels.size()) + 2 * (column_bits + row_bits); }
  // The projector input (0..1, grey) of pattern `index` at pixel (x, y).
  double input(int index, int x, int y) const;
  Image image(int index) const;  // 8-bit, as a projector shows it
};

// A camera picture in linear light (any unit), row-major.
struct Capture {
  int width = 0, height = 0;
  std::vector<Rgb> linear;
};

// Undoes a camera's response: `response` maps the camera's value (0..1) to its light, as a
// ProjectorResponse maps input to light (gamma 1 for RAW).
Capture linearise(int width, int height, const std::vector<Rgb>& values,
                  const ProjectorResponse& response);

struct ReferenceCard {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // projector pixels, inclusive, inside the card
  Rgb reflectance{0.18, 0.18, 0.18};   // linear
};

struct RadiometryResult {
  int width = 0, height = 0;                 // the projector's
  std::vector<double> levels;                // the flat fields' inputs
  std::array<std::vector<double>, 3> light;  // P_c(level)/P_c(1), non-decreasing
  std::vector<Rgb> reflectance;              // per projector pixel (filled where unseen)
  std::vector<std::uint8_t> seen;            // per projector pixel: decoded camera pixels there
  double seen_fraction = 0;
  ProjectorResponse response() const;  // the table as a response
  Image surface_image() const;         // sRGB-encoded, for --projector-surface
};

// `captures` in the patterns' order; `full_white_lx` per projector pixel (ProjectorView's,
// the geometry's illuminance of full white). InputError when the captures do not match the
// patterns (count, sizes), when no camera pixel decodes, or when the card is not seen.
RadiometryResult calibrate_radiometry(const RadiometricPatterns& patterns,
                                      const std::vector<Capture>& captures,
                                      const std::vector<float>& full_white_lx,
                                      const ReferenceCard& card);

}  // namespace ca
