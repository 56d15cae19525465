// What the renderer draws: per patch vec4 (float) — the radiosity r, g, b (for glazing the
// daylight it lets through, see glazing_view) and the illuminance (lux), both without the
// direct sun, which the renderer adds per pixel (shadow map) — in a GPU buffer, from the GPU
// evaluator or from the CPU evaluator (viewer/cpu_display.h); with the surfaces' reflectance
// and transmittance and the sun to add.
#pragma once

#include <string>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "common/light/sky_dome.h"
#include "viewer/gl.h"

namespace ca {

// Where the equations are evaluated: compute shaders, or the CPU evaluator (the whole model
// in CPU memory) — Auto takes the CPU where OpenGL is a software renderer (llvmpipe,
// softpipe, SwiftShader), whose compute shaders are far slower than the evaluator's loops.
enum class EvaluatorChoice { Auto, Gpu, Cpu };
// "auto", "gpu", "cpu"; InputError otherwise.
EvaluatorChoice parse_evaluator_choice(const std::string& name);

// The daylight the renderer draws per pixel: the direct sun it adds to the surfaces (shadow
// map), and what a perspective view sees where no surface is (through a window): the CIE
// sky, the sun's disc and the ground below the horizon (docs/viewer.md "Through the window").
struct DisplaySun {
  Vec3 direction{0, 0, 1};  // towards the sun, world frame, unit
  Rgb normal_lx;            // illuminance per channel on a plane facing the sun; 0: no sun
  int sky_type = 0;         // CIE 1..15; 0: no sky to draw
  double sky_diffuse_horizontal_lx = 0;
  Rgb sky_tint{1, 1, 1};  // luminance 1
  Rgb ground_radiance;    // cd/m² per channel
};
DisplaySun display_sun_of(const LightState& light);

// Per patch vec4: the reflectance r, g, b (0 for glazing) and the transmittance (glazing; 0
// elsewhere) of `materials`.
std::vector<float> patch_surface_values(const Model& tables, const MaterialState& materials);

class DisplaySource {
 public:
  virtual ~DisplaySource() = default;
  virtual const gl::Buffer& patch_display() const = 0;
  // Per patch the irradiance (lx per channel) of the last evaluation, on the CPU: the colour
  // of the light that falls on what is in view, for the display's chromatic adaptation.
  virtual std::vector<Rgb> patch_irradiance() const = 0;
  // Per patch vec4 (float): patch_surface_values of the materials evaluated.
  virtual const gl::Buffer& patch_surface() const = 0;
  virtual DisplaySun display_sun() const = 0;
};

// Per patch: 0 for opaque patches; for glazing, τ times the unobstructed daylight on its
// front (common/evaluation/evaluator.h unobstructed_irradiance), i.e. the window as if the outside
// were uniformly bright: what the renderer shows where it does not draw the outside (orthographic
// views, the unfolded room, projectors) and the glazing's illuminance. The front is the side the
// pane's normal points to.
std::vector<Rgb> glazing_view(const Model& tables, const SkyDome& dome, const LightState& light,
                              const MaterialState& materials);

}  // namespace ca
