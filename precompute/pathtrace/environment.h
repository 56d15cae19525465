// What a ray that leaves the scene sees (docs/pathtrace.md, "Environment"):
// - above the horizon (d_z ≥ 0) the CIE general sky, its luminance evaluated for that very
//   direction (common/light/cie_sky.h), tinted;
// - below it (d_z < 0) the ground: a uniform Lambertian of radiance ρ_g (E_dh + E_sun,h) / π,
//   the same definition as the precompute's (common/evaluation/evaluator.cpp, make_light_state): no
//   ground geometry, just the lower hemisphere of directions;
// - the sun as a disc of 0.533° with uniform radiance E_sun,n / Ω_disc. It is NOT part of
//   sky_or_ground(): the integrator reaches it only by sampling the disc (next-event
//   estimation), so nothing is counted twice.
#pragma once

#include "common/base/types.h"
#include "common/evaluation/evaluator.h"
#include "common/light/cie_sky.h"

namespace ca::pathtrace {

inline constexpr double kSunDiscDiameterDeg = 0.533;

class Environment {
 public:
  // The sun's direct normal illuminance is `day.sun_normal_lx`, or the clear-sky model
  // of common/light/sun.h at the sun's altitude; none with the sun off or below the horizon.
  Environment(const Daylight& day, double ground_reflectance);

  // Radiance (cd/m² per channel) of unit direction `d` leaving the scene, the sun excluded.
  Rgb sky_or_ground(const Vec3& d) const;

  bool has_sun() const { return sun_normal_lx_ > 0; }
  const Vec3& sun_direction() const { return sun_direction_; }
  double sun_normal_lx() const { return sun_normal_lx_; }
  // Direct normal illuminance per channel (tint of luminance 1).
  Rgb sun_normal_rgb() const { return sun_tint_ * sun_normal_lx_; }
  // cos of the disc's angular radius; the disc's solid angle is 2π (1 − this).
  double sun_cos_radius() const { return sun_cos_radius_; }

  double diffuse_horizontal_lx() const { return sky_.diffuse_horizontal_illuminance(); }
  double sun_horizontal_lx() const { return sun_normal_lx_ * std::max(0.0, sun_direction_.z); }
  const Rgb& ground_radiance() const { return ground_radiance_; }
  const CieSky& sky() const { return sky_; }

 private:
  CieSky sky_;
  Vec3 sun_direction_;
  double sun_normal_lx_ = 0;
  Rgb sun_tint_{1, 1, 1};
  double sun_cos_radius_ = 1;
  Rgb ground_radiance_;
};

}  // namespace ca::pathtrace
