// The CIE Standard General Sky (CIE S 011/E:2003 = ISO 15469:2004): 15 relative luminance
// distributions, from heavily overcast to cloudless, each the product of a gradation
// function of the zenith angle Z and a scattering indicatrix of the angle χ to the sun:
//
//   φ(Z) = 1 + a·exp(b / cos Z)                          (φ(90°) = 1: all b are negative)
//   f(χ) = 1 + c·(exp(d·χ) − exp(d·π/2)) + e·cos²χ
//   L / L_z = f(χ)·φ(Z) / (f(Z_s)·φ(0))                 (Z_s: the sun's zenith angle)
//
// World frame: x east, y north, z up. Angles in degrees at the interface, azimuth from north
// towards east (as the SPA and the command lines). The sky lives on the upper hemisphere.
//
// The sun may be anywhere, at the zenith or below the horizon: the standard's formula is
// evaluated unchanged with Z_s > 90° (f stays positive for every type, ≥ 0.8), which gives a
// continuous, finite and positive twilight sky whose brightest part faces the sun's azimuth.
// The standard itself only fits skies with the sun above the horizon; below it the formula
// is an extrapolation, kept because it is smooth through sunset.
#pragma once

#include <span>
#include <string_view>

#include "common/base/types.h"

namespace ca {

// One of the 15 standard skies: its number, the five coefficients of CIE S 011 Table 1 and
// the standard's description.
struct CieSkyType {
  int number = 0;              // 1..15
  double a = 0, b = 0;         // gradation
  double c = 0, d = 0, e = 0;  // indicatrix
  const char* name = "";

  // φ(Z) from cos Z. cos Z ≤ 0 (the horizon and below) gives the limit 1, never NaN/inf.
  double gradation(double cos_zenith) const;
  // f(χ), χ in radians, 0..π.
  double indicatrix(double chi) const;
};

// All 15 types in order (index = number − 1).
std::span<const CieSkyType> cie_sky_types();
// Type 1..15; throws InputError naming the value otherwise.
const CieSkyType& cie_sky_type(int number);

// ---- Directions ----------------------------------------------------------------------

struct AltitudeAzimuth {
  double altitude_deg = 0;  // above the horizon, -90..90
  double azimuth_deg = 0;   // from north towards east
};

// Unit vector for an altitude and an azimuth (x east, y north, z up).
Vec3 direction_from_altitude_azimuth(double altitude_deg, double azimuth_deg);
inline Vec3 direction_from_altitude_azimuth(const AltitudeAzimuth& aa) {
  return direction_from_altitude_azimuth(aa.altitude_deg, aa.azimuth_deg);
}
// The inverse; azimuth in [0, 360), 0 at the zenith and nadir. `direction` need not be unit.
AltitudeAzimuth altitude_azimuth(const Vec3& direction);

// "ALT,AZ" in degrees (e.g. "30,180" or "-5.5, 270"); altitude in [-90, 90], azimuth any
// finite value. Throws InputError: "<what>: ..." naming the text and what is wrong.
AltitudeAzimuth parse_altitude_azimuth(std::string_view text, std::string_view what);

// ---- A sky state ---------------------------------------------------------------------

// The diffuse horizontal illuminance a sky gets when none is given. 10 klx is a bright
// overcast day and makes a daylight factor read directly: DF [%] = E [lx] / 100.
inline constexpr double kDefaultDiffuseHorizontalIlluminance = 10000.0;

// How the absolute level of a sky is given; the other quantity follows from its shape.
struct SkyScale {
  enum class Kind { kDiffuseHorizontalIlluminance, kZenithLuminance };
  Kind kind = Kind::kDiffuseHorizontalIlluminance;
  double value = kDefaultDiffuseHorizontalIlluminance;  // lx, or cd/m² for kZenithLuminance

  static SkyScale diffuse_horizontal_illuminance(double lux) {
    return {Kind::kDiffuseHorizontalIlluminance, lux};
  }
  static SkyScale zenith_luminance(double cd_per_m2) { return {Kind::kZenithLuminance, cd_per_m2}; }
};

// A CIE sky for one sun position, with its absolute level and colour.
//
// The ratio E_dh / L_z = ∫ (L/L_z) cos Z dω over the upper hemisphere is integrated
// numerically when the sky is made (0.1–2 ms): in spherical coordinates centred on the sun,
// where the kinks of exp(d·χ) at the sun and the antisolar point are coordinate poles and
// the integrand is smooth, with globally adaptive Gauss–Kronrod (7/15) rules in both
// angles (tolerance 1e-12). Relative error ≈ 1e-15 against 1000× tighter tolerances, and
// 1e-12 against the closed form of the types without indicatrix (1, 3, 5).
class CieSky {
 public:
  // `sun_direction` need not be unit (non-zero). `scale.value` must be finite and > 0
  // (InputError otherwise). `tint`: the sky's colour as linear sRGB, rescaled here to
  // luminance 1 (so the photometric values stay those of the CIE model); it must have
  // positive luminance and no negative channel (InputError otherwise).
  CieSky(int type, const Vec3& sun_direction, const SkyScale& scale = {},
         const Rgb& tint = Rgb::gray(1));
  CieSky(int type, const AltitudeAzimuth& sun, const SkyScale& scale = {},
         const Rgb& tint = Rgb::gray(1))
      : CieSky(type, direction_from_altitude_azimuth(sun), scale, tint) {}

  const CieSkyType& type() const { return *type_; }
  const Vec3& sun_direction() const { return sun_; }  // unit
  const Rgb& tint() const { return tint_; }           // luminance 1

  // L/L_z towards `direction` (need not be unit, non-zero). Directions below the horizon
  // take the horizon's gradation (φ = 1), so the value is finite and continuous there too.
  double relative_luminance(const Vec3& direction) const;
  // The same with χ and cos Z given (χ in radians): the form the integrators use.
  double relative_luminance(double cos_zenith, double chi) const;
  double luminance(const Vec3& direction) const {  // cd/m²
    return zenith_luminance_ * relative_luminance(direction);
  }
  Rgb luminance_rgb(const Vec3& direction) const { return tint_ * luminance(direction); }

  double zenith_luminance() const { return zenith_luminance_; }  // cd/m²
  double diffuse_horizontal_illuminance() const {                // lx
    return zenith_luminance_ * horizontal_ratio_;
  }
  // E_dh / L_z in sr (π for the uniform sky).
  double horizontal_illuminance_ratio() const { return horizontal_ratio_; }

  // Illuminance (lx) on a plane with unit normal `normal` from the whole unobstructed sky
  // (upper hemisphere in front of the plane; no ground, no sun disc), integrated as above
  // (relative error ≈ 1e-13; 1–20 ms). A reference for node sums and daylight checks.
  double plane_illuminance(const Vec3& normal) const;

 private:
  double relative(double cos_zenith, double chi, double cos_chi) const;

  const CieSkyType* type_;
  Vec3 sun_;
  Rgb tint_;
  double exp_d_half_pi_ = 0;  // exp(d·π/2)
  double normalisation_ = 1;  // 1 / (f(Z_s)·φ(0))
  double horizontal_ratio_ = 0;
  double zenith_luminance_ = 0;
};

}  // namespace ca
