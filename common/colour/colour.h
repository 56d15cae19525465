// Colour maths around the working space, linear sRGB (D65): the sRGB transfer function,
// 8-bit and hex sRGB, CIE XYZ and CIELab (D65), light reflectance value, correlated colour
// temperature, the CIEDE2000 colour difference and CAT16 chromatic adaptation.
//
// Conventions:
// - Rgb is linear sRGB. "Encoded" means the sRGB transfer function has been applied.
// - XYZ is scaled so that the sRGB white Rgb(1, 1, 1) has Y = 1 (not 100); Lab's L is 0-100.
// - The sRGB/XYZ matrices are derived in double precision from the sRGB primaries and white
//   (IEC 61966-2-1: R 0.64,0.33  G 0.30,0.60  B 0.15,0.06, white D65 0.3127,0.3290). They
//   agree with the standard's 4-decimal matrix to half a unit in the last place, and make
//   Rgb(1,1,1) map to the white point exactly, so white is Lab (100, 0, 0) without
//   round-off. Rgb::luminance() uses the 4-decimal BT.709 weights; it differs from
//   linear_to_xyz().y by at most 5e-5 of the value.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/base/error.h"
#include "common/base/types.h"

namespace ca {

// CIE 1931 XYZ tristimulus values, Y of the sRGB white = 1.
struct Xyz {
  double x = 0, y = 0, z = 0;
  constexpr bool operator==(const Xyz&) const = default;
};

// CIE 1976 L*a*b*; L in 0-100.
struct Lab {
  double l = 0, a = 0, b = 0;
  constexpr bool operator==(const Lab&) const = default;
};

// CIE 1931 xy chromaticity.
struct Chromaticity {
  double x = 0, y = 0;
  constexpr bool operator==(const Chromaticity&) const = default;
};

// Encoded 8-bit sRGB, as in "#rrggbb" or 0-255 triples.
struct Srgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  constexpr bool operator==(const Srgb8&) const = default;
};

// The sRGB white (D65 as the sRGB standard rounds it) and its XYZ with Y = 1.
inline constexpr Chromaticity kD65Chromaticity{0.3127, 0.3290};
inline constexpr Xyz kD65White{0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290};

// --- sRGB transfer function (IEC 61966-2-1) ---
// Piecewise: linear segment below 0.0031308 (encoded 0.04045), 2.4 power above. Values
// outside [0, 1] are not clamped: negatives are mirrored (odd extension), values above 1
// follow the power curve, so wide-range intermediate results survive a round trip.
double srgb_encode(double linear);
double srgb_decode(double encoded);
Rgb srgb_encode(const Rgb& linear);
Rgb srgb_decode(const Rgb& encoded);

// 8-bit sRGB <-> linear. The linear -> 8-bit direction clamps to [0, 1] and rounds to nearest,
// so srgb8_from_linear(linear_from_srgb8(c)) == c for every c.
Rgb linear_from_srgb8(const Srgb8& c);
Srgb8 srgb8_from_linear(const Rgb& linear);

// "#rrggbb" or "rrggbb", either case -> linear Rgb. Malformed input throws InputError saying
// what is wrong (length, which character is not a hex digit); the message starts with `loc`
// when loc.file is set.
Rgb parse_hex_colour(std::string_view text, const FileLoc& loc = {});
// Linear Rgb -> "#rrggbb" (lower case), clamped to [0, 1] and rounded; inverse of the above
// for every 8-bit colour.
std::string format_hex_colour(const Rgb& linear);

// --- CIE XYZ and CIELab (D65) ---
Xyz linear_to_xyz(const Rgb& linear);
Rgb xyz_to_linear(const Xyz& xyz);

Chromaticity xyz_to_xy(const Xyz& xyz);                           // CA_CHECKs that X+Y+Z > 0
Xyz xy_to_xyz(const Chromaticity& xy, double luminance_y = 1.0);  // CA_CHECKs that y > 0

// CIE 15 L*a*b* with the exact constants epsilon = 216/24389 and kappa = 24389/27.
Lab xyz_to_lab(const Xyz& xyz, const Xyz& white = kD65White);
Xyz lab_to_xyz(const Lab& lab, const Xyz& white = kD65White);

Lab linear_to_lab(const Rgb& linear);
// Unclamped: a Lab colour outside the sRGB gamut gives components outside [0, 1].
Rgb lab_to_linear(const Lab& lab);

// Whether every component lies in [-tolerance, 1 + tolerance]. The default tolerance absorbs
// the round-off of a Lab/XYZ round trip (e.g. Lab 100,0,0 -> 1 + 1e-15).
bool in_unit_cube(const Rgb& c, double tolerance = 1e-9);
Rgb clamp_unit(const Rgb& c);

// A Lab colour as a reflectance: the linear Rgb clamped to [0, 1] when it is inside the unit
// cube within `tolerance`, nullopt when it is out of gamut (the scene reader reports that).
std::optional<Rgb> lab_to_reflectance(const Lab& lab, double tolerance = 1e-9);

// --- Light reflectance value ---
// LRV = 100 Y of a linear reflectance: white 100, black 0.
double lrv(const Rgb& reflectance);
// The colour scaled to the given LRV (0-100), keeping its chromaticity; black becomes the
// neutral grey of that LRV. The result can leave [0, 1] (a saturated blue at LRV 50): check
// it with in_unit_cube. Throws InputError when lrv_percent is outside [0, 100].
Rgb with_lrv(const Rgb& reflectance, double lrv_percent);

// --- Correlated colour temperature ---
// Temperatures use the second radiation constant c2 = 1.4388e-2 m K (ITS-90, as in CIE 15),
// on which D65 lies at 6504 K. Each function throws InputError outside its range.

// CIE daylight locus (CIE 15 formulas for x_D(T), y_D = -3 x^2 + 2.87 x - 0.275), 4000-25000 K.
Chromaticity daylight_locus_xy(double cct_kelvin);
// Planckian (black-body) locus by numerical integration of Planck's law against the CIE 1931
// 2-degree colour-matching functions (5 nm table, 360-830 nm), 1000-100000 K. Exact to the
// table, not a fit: illuminant A, which CIE 15 defines as Planck's law with c2 = 1.435e-2 at
// 2848 K, is planckian_xy(2848 * 1.4388 / 1.435) = planckian_xy(2855.5).
Chromaticity planckian_xy(double cct_kelvin);
// The chromaticity of natural light of a colour temperature: the daylight locus from 4000 K
// up, the Planckian locus below (sunrise/sunset sun, warm lamps). 1000-25000 K. At 4000 K
// the daylight locus lies (0.0019, 0.0070) above the Planckian in xy, so the tint steps
// there (about 2.2 CIEDE2000 units at mid grey).
Chromaticity daylight_xy(double cct_kelvin);
// A chromaticity as linear sRGB with luminance Y = 1. Unclamped: outside the sRGB gamut a
// component is negative (blue, for the Planckian locus below about 1910 K).
Rgb chromaticity_to_linear(const Chromaticity& xy);
// The tint of sky and sun light: chromaticity_to_linear(daylight_xy(cct)), Y = 1.
Rgb daylight_rgb(double cct_kelvin);

// --- Colour difference ---
// Parametric weights of CIEDE2000 (1, 1, 1 for reference conditions).
struct Ciede2000Weights {
  double kl = 1, kc = 1, kh = 1;
};
// CIEDE2000 as given by Sharma, Wu & Dalal (2005), including their notes: hue angle 0 for a
// colour of zero chroma, the mean hue and the hue difference taken across the 0/360 seam
// when the hues are more than 180 degrees apart, and no hue term when either chroma is zero.
double ciede2000(const Lab& lab1, const Lab& lab2, const Ciede2000Weights& weights = {});
// CIEDE2000 between two linear sRGB colours (via Lab, D65).
double delta_e00(const Rgb& linear1, const Rgb& linear2);

// --- Chromatic adaptation (CAT16, Li et al. 2017, as in CAM16) ---
// Von Kries adaptation in the CAT16 cone-like space (matrix M16), one step from the adapting
// white to the reference white.
// Degree of adaptation D = F · (1 − (1/3.6) · exp((−La − 42) / 92)), clamped to [0, 1]; La
// is the adapting field's luminance in cd/m², F = 1 for an average surround (0.9 dim, 0.8
// dark).
double cat16_degree_of_adaptation(double adapting_luminance_cdm2, double surround_f = 1.0);
// The colour `xyz` seen under `source_white` as it looks under `target_white`, with degree of
// adaptation `degree` (0: none; 1: complete, the source white itself then maps to the target
// white scaled by source_white.y / target_white.y). CA_CHECKs that the source white's cone
// responses are positive.
Xyz cat16_adapt(const Xyz& xyz, const Xyz& source_white, const Xyz& target_white, double degree);

}  // namespace ca
