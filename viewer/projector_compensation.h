// Radiometric compensation of a projected image (after Bimber et al. 2005, "Embedded
// entertainment with smart projectors"): choose the projector input per pixel so that the
// real, coloured surface, lit by the projector and the ambient light, shows a target colour.
// docs/projector.md explains the model and its units.
//
// Per pixel and channel c (linear sRGB, photometric units):
//   L_c = ρ_c / π · (A_c + E · w_c · P_c(i_c))
// ρ the real surface's reflectance, A the ambient illuminance (lx), E the illuminance the
// projector's full white gives at this point (lx), w its white (luminance 1), P_c the
// projector's response (input 0..1 → light 0..1 of full output), i_c the input. Bimber's
// R = EM + I·FM with EM = ρA/π and FM = ρEw/π; the inverse is i_c = P_c⁻¹((πT_c/ρ_c − A_c)/(E
// w_c)).
#pragma once

#include <array>
#include <vector>

#include "common/base/types.h"

namespace ca {

// The light a projector puts out for an input value, relative to its full output (input 1 →
// 1). Increasing; P(0) is the black level (the light of a "black" image).
class ProjectorResponse {
 public:
  // P(i) = black + (1 − black) · i^γ.
  static ProjectorResponse gamma(double gamma, double black_level = 0);
  // Piecewise linear through (input[k], light[c][k]); inputs increasing from 0 to 1, each
  // channel's light non-decreasing and already divided by its value at input 1.
  static ProjectorResponse table(std::vector<double> input,
                                 std::array<std::vector<double>, 3> light);

  double light(int channel, double input) const;
  // The smallest input giving `light` (clamped to [light(c, 0), 1]).
  double input_for(int channel, double light) const;
  double black(int channel) const { return light(channel, 0); }
  // The curve's parameters, for the GPU's copy of light() and input_for()
  // (viewer/projector_gpu.h): a table when table_input() is not empty, else the gamma curve.
  double gamma_exponent() const { return gamma_; }
  double black_level() const { return black_; }
  const std::vector<double>& table_input() const { return input_; }
  const std::vector<double>& table_light(int channel) const { return light_[channel]; }

 private:
  double gamma_ = 2.2, black_ = 0;
  std::vector<double> input_;  // empty: the gamma curve
  std::array<std::vector<double>, 3> light_;
};

// The projector's light output as a whole: how much light and of what colour.
struct ProjectorOutput {
  double flux_lm = 1000;  // full white (ANSI lumens), spread evenly over the pixels
  Rgb white{1, 1, 1};     // the colour of full white, luminance 1
  ProjectorResponse response = ProjectorResponse::gamma(2.2);
};

// What the compensation knows about the point a projector pixel lights.
struct SurfaceSample {
  Rgb reflectance;           // the real surface (linear)
  Rgb ambient_lx;            // illuminance without the projector, per channel
  double full_white_lx = 0;  // illuminance from the projector at input 1 (luminance)
};

// Forward model: the radiance (cd/m² per channel) seen for projector input `input` (0..1).
Rgb observed_radiance(const SurfaceSample& s, const ProjectorOutput& p, const Rgb& input);
// The brightest radiance per channel this point can show (input 1).
Rgb reachable_radiance(const SurfaceSample& s, const ProjectorOutput& p);

struct Compensation {
  Rgb input;                // projector input, 0..1 per channel (before any 8-bit rounding)
  Rgb radiance;             // what the point then shows: the target where reachable
  bool too_bright = false;  // the target needs more than full output (dimmed, hue kept)
  bool too_dark = false;    // a channel needs less than ambient + black level give
};

// The input that shows `target` (cd/m² per channel). A target too bright for the point is
// dimmed as a whole, keeping its chromaticity, until every channel is reachable (channels
// the surface cannot reflect at all are left out of that and just saturate); a channel
// below what ambient light and the black level already give stays at input 0.
Compensation compensate(const SurfaceSample& s, const ProjectorOutput& p, const Rgb& target);

// How far beyond reach `target` is: max over channels of target_c / reachable_c (> 1: too
// bright). Channels that can reach nothing are skipped; 0 when none can.
double overreach(const SurfaceSample& s, const ProjectorOutput& p, const Rgb& target);

// The scale s for targets T = s · L_designed such that the given fraction (0..1] of the
// points is within reach: 1 / quantile(overreach of L). 1 when every overreach is 0.
double fit_scale(std::vector<double> overreach_per_point, double fraction);

}  // namespace ca
