// The CPU evaluator: a Model plus material values and a light state give irradiance,
// radiosity and luminance on every patch and illuminance on every sensor (docs/method.md).
//
// Light values are photometric and linear sRGB: irradiance in lux per channel, radiosity in
// lm/m² per channel, luminance = Y(B) / π in cd/m².
#pragma once

#include <optional>
#include <vector>

#include "common/base/types.h"
#include "common/evaluation/model.h"
#include "common/light/sky_dome.h"

namespace ca {

// The user's material choices; starts from the model's defaults.
struct MaterialState {
  std::vector<Rgb> reflectance;       // per material (linear)
  std::vector<double> transmittance;  // per material (glazing)
  std::vector<double> emitter_scale;  // per material (emitters), 1 = as in the scene
  double ground_reflectance = 0.2;

  static MaterialState defaults(const Model& model);
  // Values of Equations::variables in order.
  std::vector<Rgb> variable_values(const Model& model) const;
};

// What the user asks of the daylight: CIE sky type, sun position and levels.
struct Daylight {
  int sky_type = 12;            // CIE 1..15
  Vec3 sun_direction{0, 0, 1};  // world frame, unit; shapes the sky even with the sun off
  bool sun = true;              // false: no direct sun and no sun share in the ground light
  double diffuse_horizontal_lx = 10000;
  // Direct normal illuminance of the sun; empty: the clear-sky model of common/light/sun.h at the
  // sun's altitude.
  std::optional<double> sun_normal_lx;
  Rgb sky_tint{1, 1, 1};  // luminance-1 colours of the sky and the sun light
  Rgb sun_tint{1, 1, 1};
};

// The light values of one daylight + ground state, shared by all receivers.
struct LightState {
  std::vector<Vec3> node_moment;  // per dome node: first moment M1 of luminance (lm/m² · vector)
  Rgb sky_tint{1, 1, 1};
  Vec3 sun_direction{0, 0, 1};
  double sun_normal_lx = 0;  // 0 when the sun is off or below the horizon
  Rgb sun_tint{1, 1, 1};
  std::vector<SkyNodeId> sun_nodes;  // the dome nodes holding the sun, leaf first, root last
  std::vector<Rgb> light_values;     // per Equations::lights
  double diffuse_horizontal_lx = 0;
  double sun_horizontal_lx = 0;
  int sky_type = 0;     // the CIE sky (1..15) the node moments come from; 0: not given
  Rgb ground_radiance;  // the uniform ground below the horizon, ρ_g (E_dh + E_sun,h) / π, cd/m²
};

LightState make_light_state(const Model& model, const SkyDome& dome, const Daylight& daylight,
                            const MaterialState& materials);
// The same with the dome of the model's leaf level made here (one-off evaluations; keep a
// dome for repeated ones).
LightState make_light_state(const Model& model, const Daylight& daylight,
                            const MaterialState& materials);

struct EvaluationOptions {
  bool tail_closure = true;  // close the series geometrically after the last bounce
  double max_ratio = 0.995;  // r_max of the closure (also capped by the largest reflectance)
  int threads = 0;           // for the per-receiver loops (0: all hardware threads); results do
                             // not depend on it
};

struct Evaluation {
  std::vector<Rgb> patch_irradiance;  // lux per channel
  std::vector<Rgb> patch_radiosity;   // lm/m² per channel
  std::vector<Rgb> sensor_irradiance;
  double patch_luminance(std::size_t i) const { return patch_radiosity[i].luminance() / kPi; }
};

// Direct irradiance of receiver i (patch or sensor set): full-resolution sky through the
// visibility tree and the sun from it. Bounce-0 terms are not included.
Rgb direct_sky_and_sun(const ReceiverEquations& eq, std::size_t i, const Vec3& normal,
                       const LightState& light, const std::vector<Rgb>& monomial_values);

// Irradiance on a plane of this normal under the open sky (nothing in the way): the sky
// from the dome's leaves, the sun, and the ground of this reflectance below the horizon.
// For showing what lies beyond a window; not part of the solution.
Rgb unobstructed_irradiance(const SkyDome& dome, const LightState& light, double ground_reflectance,
                            const Vec3& normal);

// Direct irradiance of receiver i: direct_sky_and_sun plus its bounce-0 terms (ground, emitters,
// point lights).
Rgb receiver_direct_irradiance(const ReceiverEquations& eq, std::size_t i, const Vec3& normal,
                               const LightState& light, const std::vector<Rgb>& monomial_values);

// Direct irradiance of every receiver: direct_sky_and_sun plus the bounce-0 terms (ground,
// emitters, point lights).
std::vector<Rgb> direct_irradiance(const ReceiverEquations& eq, const std::vector<Vec3>& normals,
                                   const LightState& light, const std::vector<Rgb>& monomial_values,
                                   int threads = 1);

// Σ_j F_ij · μ(τ) · reflected_j over receiver i's transport row.
Rgb transport_gather(const TransportRows& rows, std::size_t i, const std::vector<Rgb>& reflected,
                     const std::vector<Rgb>& monomial_values);

// ρ_j · H_j per patch (glazing reflects nothing).
std::vector<Rgb> reflected_light(const Model& model, const MaterialState& materials,
                                 const std::vector<Rgb>& irradiance);

// Value of every monomial of the model for these materials.
std::vector<Rgb> monomial_values(const Model& model, const MaterialState& materials);

Evaluation evaluate(const Model& model, const MaterialState& materials, const LightState& light,
                    const EvaluationOptions& options = {});

}  // namespace ca
