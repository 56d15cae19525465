#include "precompute/pathtrace/environment.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"
#include "common/light/sun.h"

namespace ca::pathtrace {

Environment::Environment(const Daylight& day, double ground_reflectance)
    : sky_(day.sky_type, day.sun_direction,
           SkyScale::diffuse_horizontal_illuminance(day.diffuse_horizontal_lx), day.sky_tint),
      sun_direction_(sky_.sun_direction()),
      sun_cos_radius_(std::cos(0.5 * kSunDiscDiameterDeg * kDegree)) {
  if (day.sun && sun_direction_.z > 0) {
    const double altitude_deg = std::asin(std::clamp(sun_direction_.z, -1.0, 1.0)) / kDegree;
    sun_normal_lx_ =
        day.sun_normal_lx ? *day.sun_normal_lx : sun_normal_illuminance_lx(altitude_deg);
    const double tint_luminance = day.sun_tint.luminance();
    CA_CHECK_GT(tint_luminance, 0.0);
    sun_tint_ = day.sun_tint / tint_luminance;
  }
  ground_radiance_ = (sky_.tint() * diffuse_horizontal_lx() + sun_tint_ * sun_horizontal_lx()) *
                     (ground_reflectance / kPi);
}

Rgb Environment::sky_or_ground(const Vec3& d) const {
  if (d.z < 0) return ground_radiance_;
  return sky_.luminance_rgb(d);
}

}  // namespace ca::pathtrace
