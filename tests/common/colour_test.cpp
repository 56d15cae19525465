#include "common/colour/colour.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

namespace ca {
namespace {

// --- CIEDE2000 ---

struct SharmaPair {
  Lab lab1, lab2;
  double delta_e;
};

// Sharma, Wu & Dalal (2005), Color Res. Appl. 30(1), Table 1: all 34 test pairs.
constexpr std::array<SharmaPair, 34> kSharmaPairs{{
    {{50.0000, 2.6772, -79.7751}, {50.0000, 0.0000, -82.7485}, 2.0425},
    {{50.0000, 3.1571, -77.2803}, {50.0000, 0.0000, -82.7485}, 2.8615},
    {{50.0000, 2.8361, -74.0200}, {50.0000, 0.0000, -82.7485}, 3.4412},
    {{50.0000, -1.3802, -84.2814}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, -1.1848, -84.8006}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, -0.9009, -85.5211}, {50.0000, 0.0000, -82.7485}, 1.0000},
    {{50.0000, 0.0000, 0.0000}, {50.0000, -1.0000, 2.0000}, 2.3669},
    {{50.0000, -1.0000, 2.0000}, {50.0000, 0.0000, 0.0000}, 2.3669},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0009}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0010}, 7.1792},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0011}, 7.2195},
    {{50.0000, 2.4900, -0.0010}, {50.0000, -2.4900, 0.0012}, 7.2195},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0009, -2.4900}, 4.8045},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0010, -2.4900}, 4.8045},
    {{50.0000, -0.0010, 2.4900}, {50.0000, 0.0011, -2.4900}, 4.7461},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 0.0000, -2.5000}, 4.3065},
    {{50.0000, 2.5000, 0.0000}, {73.0000, 25.0000, -18.0000}, 27.1492},
    {{50.0000, 2.5000, 0.0000}, {61.0000, -5.0000, 29.0000}, 22.8977},
    {{50.0000, 2.5000, 0.0000}, {56.0000, -27.0000, -3.0000}, 31.9030},
    {{50.0000, 2.5000, 0.0000}, {58.0000, 24.0000, 15.0000}, 19.4535},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.1736, 0.5854}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.2972, 0.0000}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 1.8634, 0.5757}, 1.0000},
    {{50.0000, 2.5000, 0.0000}, {50.0000, 3.2592, 0.3350}, 1.0000},
    {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
    {{63.0109, -31.0961, -5.8663}, {62.8187, -29.7946, -4.0864}, 1.2630},
    {{61.2901, 3.7196, -5.3901}, {61.4292, 2.2480, -4.9620}, 1.8731},
    {{35.0831, -44.1164, 3.7933}, {35.0232, -40.0716, 1.5901}, 1.8645},
    {{22.7233, 20.0904, -46.6940}, {23.0331, 14.9730, -42.5619}, 2.0373},
    {{36.4612, 47.8580, 18.3852}, {36.2715, 50.5065, 21.2231}, 1.4146},
    {{90.8027, -2.0831, 1.4410}, {91.1528, -1.6435, 0.0447}, 1.4441},
    {{90.9257, -0.5406, -0.9208}, {88.6381, -0.8985, -0.7239}, 1.5381},
    {{6.7747, -0.2908, -2.4247}, {5.8714, -0.0985, -2.2286}, 0.6377},
    {{2.0776, 0.0795, -1.1350}, {0.9033, -0.0636, -0.5514}, 0.9082},
}};

TEST(Ciede2000, MatchesAllSharmaWuDalalPairs) {
  for (std::size_t i = 0; i < kSharmaPairs.size(); ++i) {
    const SharmaPair& p = kSharmaPairs[i];
    // The table is rounded to 4 decimals: half a unit of the last place.
    EXPECT_NEAR(ciede2000(p.lab1, p.lab2), p.delta_e, 5e-5) << "pair " << i + 1;
  }
}

TEST(Ciede2000, IsSymmetric) {
  for (const SharmaPair& p : kSharmaPairs) {
    EXPECT_NEAR(ciede2000(p.lab1, p.lab2), ciede2000(p.lab2, p.lab1), 1e-12);
  }
}

TEST(Ciede2000, IdenticalColoursAreZero) {
  EXPECT_EQ(ciede2000(Lab{40, 20, -30}, Lab{40, 20, -30}), 0.0);
  EXPECT_EQ(ciede2000(Lab{50, 0, 0}, Lab{50, 0, 0}), 0.0);
}

TEST(Ciede2000, LightnessWeightDividesLightnessOnlyDifference) {
  const Lab a{30, 10, 10}, b{34, 10, 10};
  EXPECT_NEAR(ciede2000(a, b, {.kl = 2}), 0.5 * ciede2000(a, b), 1e-12);
}

TEST(DeltaE00, BlackToWhiteIs100) {
  // Pure lightness difference with mean L 50, where S_L = 1.
  EXPECT_NEAR(delta_e00(Rgb(0, 0, 0), Rgb(1, 1, 1)), 100.0, 1e-9);
}

TEST(DeltaE00, OneStepOfEightBitGreyIsSmall) {
  const double d =
      delta_e00(linear_from_srgb8({128, 128, 128}), linear_from_srgb8({129, 129, 129}));
  EXPECT_GT(d, 0.2);
  EXPECT_LT(d, 0.6);
}

// --- sRGB transfer ---

TEST(SrgbTransfer, GreyHalfDecodesToKnownLinear) {
  EXPECT_NEAR(linear_from_srgb8({128, 128, 128}).r, 0.2159, 5e-5);
  EXPECT_NEAR(srgb_encode(0.5), 0.735357, 1e-6);
  EXPECT_NEAR(srgb_decode(0.04045), 0.04045 / 12.92, 1e-15);
}

TEST(SrgbTransfer, RoundTripsAcrossKneeAndOutsideUnitRange) {
  for (double v = -0.5; v <= 2.0; v += 0.00037) {
    EXPECT_NEAR(srgb_decode(srgb_encode(v)), v, 1e-12) << v;
  }
}

TEST(SrgbTransfer, PiecesMeetAtKnee) {
  // The standard's two segments agree to ~1e-7 at the break point; a wrong constant shows.
  const double below = 12.92 * 0.0031308;
  EXPECT_NEAR(srgb_encode(0.0031308 * (1 + 1e-9)), below, 1e-6);
}

TEST(Srgb8, EveryByteRoundTrips) {
  for (int v = 0; v < 256; ++v) {
    const auto b = static_cast<std::uint8_t>(v);
    const Srgb8 c{b, static_cast<std::uint8_t>(255 - v), b};
    EXPECT_EQ(srgb8_from_linear(linear_from_srgb8(c)), c) << v;
  }
}

// --- Hex ---

TEST(HexColour, AcceptsWithOrWithoutHashInEitherCase) {
  const Rgb a = parse_hex_colour("#FF8000");
  EXPECT_EQ(parse_hex_colour("ff8000"), a);
  EXPECT_EQ(parse_hex_colour("#fF8000"), a);
  EXPECT_DOUBLE_EQ(a.r, 1.0);
  EXPECT_DOUBLE_EQ(a.b, 0.0);
  EXPECT_NEAR(a.g, srgb_decode(128.0 / 255.0), 1e-15);
}

TEST(HexColour, FormatParseRoundTripsEveryChannelValue) {
  static constexpr char kDigits[] = "0123456789abcdef";
  for (int v = 0; v < 256; ++v) {
    const std::string byte{kDigits[v >> 4], kDigits[v & 15]};
    for (const std::string& hex : {"#" + byte + "0000", "#00" + byte + "00", "#7f7f" + byte}) {
      EXPECT_EQ(format_hex_colour(parse_hex_colour(hex)), hex);
    }
  }
}

TEST(HexColour, FormatClampsAndRounds) {
  // encode(0.5) * 255 = 187.52 -> 188 = 0xbc.
  EXPECT_EQ(format_hex_colour(Rgb(2.0, -1.0, 0.5)), "#ff00bc");
}

TEST(HexColour, WrongLengthIsReported) {
  try {
    parse_hex_colour("#12345");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected 6 hex digits"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("got 5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_hex_colour(""), InputError);
  EXPECT_THROW(parse_hex_colour("#1234567"), InputError);
}

TEST(HexColour, BadDigitIsNamedWithLocation) {
  try {
    parse_hex_colour("#12g456", FileLoc{"scene.json", 7});
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("scene.json:7: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("'g' is not a hex digit"), std::string::npos) << msg;
  }
}

// --- XYZ and Lab ---

TEST(Xyz, PrimariesAreTheStandardsColumns) {
  // IEC 61966-2-1 matrix, 4 decimals: ours is derived from the primaries, so half a unit.
  const Xyz r = linear_to_xyz({1, 0, 0}), g = linear_to_xyz({0, 1, 0}),
            b = linear_to_xyz({0, 0, 1});
  EXPECT_NEAR(r.x, 0.4124, 5e-5);
  EXPECT_NEAR(r.y, 0.2126, 5e-5);
  EXPECT_NEAR(r.z, 0.0193, 5e-5);
  EXPECT_NEAR(g.x, 0.3576, 5e-5);
  EXPECT_NEAR(g.y, 0.7152, 5e-5);
  EXPECT_NEAR(g.z, 0.1192, 5e-5);
  EXPECT_NEAR(b.x, 0.1805, 5e-5);
  EXPECT_NEAR(b.y, 0.0722, 5e-5);
  EXPECT_NEAR(b.z, 0.9505, 5e-5);
}

TEST(Xyz, WhiteHasD65Chromaticity) {
  const Xyz w = linear_to_xyz({1, 1, 1});
  EXPECT_NEAR(w.y, 1.0, 1e-15);
  const Chromaticity xy = xyz_to_xy(w);
  EXPECT_NEAR(xy.x, 0.3127, 1e-14);
  EXPECT_NEAR(xy.y, 0.3290, 1e-14);
}

TEST(Xyz, LinearRoundTrips) {
  const Rgb c{0.7, 0.05, 0.31};
  const Rgb back = xyz_to_linear(linear_to_xyz(c));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], c[i], 1e-14);
}

TEST(Lab, WhiteIs100AndNeutral) {
  const Lab w = linear_to_lab({1, 1, 1});
  EXPECT_NEAR(w.l, 100.0, 1e-12);
  EXPECT_NEAR(w.a, 0.0, 1e-12);
  EXPECT_NEAR(w.b, 0.0, 1e-12);
}

TEST(Lab, SrgbRedHasKnownLab) {
  // Widely tabulated: sRGB red = Lab (53.24, 80.09, 67.20) under D65.
  const Lab r = linear_to_lab({1, 0, 0});
  EXPECT_NEAR(r.l, 53.24, 0.01);
  EXPECT_NEAR(r.a, 80.09, 0.01);
  EXPECT_NEAR(r.b, 67.20, 0.01);
}

TEST(Lab, RoundTripsOnBothSidesOfTheKnee) {
  // L = 3 is below the cube-root knee (L <= 8), L = 70 above it.
  for (const Lab lab : {Lab{3, 2, -4}, Lab{7.9, -1, 1}, Lab{70, 30, -45}, Lab{95, -2, 8}}) {
    const Lab back = xyz_to_lab(lab_to_xyz(lab));
    EXPECT_NEAR(back.l, lab.l, 1e-10);
    EXPECT_NEAR(back.a, lab.a, 1e-10);
    EXPECT_NEAR(back.b, lab.b, 1e-10);
  }
}

TEST(Lab, DarkGreyIsContinuousAtKnee) {
  // Y = epsilon is where the linear and cube-root pieces join: L = 8 from both sides.
  const double eps = 216.0 / 24389.0;
  EXPECT_NEAR(xyz_to_lab(Xyz{kD65White.x * eps, eps, kD65White.z * eps}).l, 8.0, 1e-12);
  EXPECT_NEAR(lab_to_xyz(Lab{8, 0, 0}).y, eps, 1e-15);
}

TEST(Gamut, InGamutLabGivesReflectanceOutOfGamutGivesNone) {
  const std::optional<Rgb> grey = lab_to_reflectance(Lab{50, 0, 0});
  ASSERT_TRUE(grey.has_value());
  EXPECT_NEAR(grey->g, 0.18419, 1e-5);  // L 50 is 18.4 % reflectance
  EXPECT_FALSE(lab_to_reflectance(Lab{50, 100, 0}).has_value());
  EXPECT_FALSE(lab_to_reflectance(Lab{101, 0, 0}).has_value());
}

TEST(Gamut, WhiteIsClampedToExactlyOne) {
  const std::optional<Rgb> w = lab_to_reflectance(Lab{100, 0, 0});
  ASSERT_TRUE(w.has_value());
  EXPECT_LE(w->max_component(), 1.0);
  EXPECT_NEAR(w->r, 1.0, 1e-12);
}

TEST(Gamut, UnitCubeToleranceIsHonoured) {
  EXPECT_TRUE(in_unit_cube({1 + 1e-12, 0, -1e-12}));
  EXPECT_FALSE(in_unit_cube({1 + 1e-6, 0, 0}));
  EXPECT_TRUE(in_unit_cube({1 + 1e-6, 0, 0}, 1e-5));
  EXPECT_FALSE(in_unit_cube({std::nan(""), 0, 0}));
}

// --- LRV ---

TEST(Lrv, WhiteIs100BlackIs0) {
  EXPECT_NEAR(lrv({1, 1, 1}), 100.0, 1e-12);
  EXPECT_EQ(lrv({0, 0, 0}), 0.0);
  EXPECT_NEAR(lrv(parse_hex_colour("#808080")), 21.59, 0.005);
}

TEST(Lrv, WithLrvHitsTargetAndKeepsChromaticity) {
  const Rgb c{0.6, 0.3, 0.1};
  const Rgb s = with_lrv(c, 12.5);
  EXPECT_NEAR(lrv(s), 12.5, 1e-12);
  const Chromaticity a = xyz_to_xy(linear_to_xyz(c)), b = xyz_to_xy(linear_to_xyz(s));
  EXPECT_NEAR(a.x, b.x, 1e-14);
  EXPECT_NEAR(a.y, b.y, 1e-14);
}

TEST(Lrv, WithLrvOfBlackIsNeutralGrey) { EXPECT_EQ(with_lrv({0, 0, 0}, 40), Rgb::gray(0.4)); }

TEST(Lrv, WithLrvRejectsOutOfRange) {
  EXPECT_THROW(with_lrv({0.5, 0.5, 0.5}, 100.5), InputError);
  EXPECT_THROW(with_lrv({0.5, 0.5, 0.5}, -1), InputError);
}

// --- Colour temperature ---

TEST(Cct, Daylight6504KIsD65) {
  const Chromaticity xy = daylight_locus_xy(6504);
  EXPECT_NEAR(xy.x, 0.3127, 1e-3);
  EXPECT_NEAR(xy.y, 0.3290, 1e-3);
  // CIE 15 tabulates D65 as (0.31271, 0.32902), from its smoothed spectrum; the locus
  // formula gives y = 0.32911 there.
  EXPECT_NEAR(xy.x, 0.31271, 2e-5);
  EXPECT_NEAR(xy.y, 0.32902, 1.5e-4);
}

TEST(Cct, Daylight6504KRgbIsWhiteWithUnitLuminance) {
  const Rgb c = daylight_rgb(6504);
  EXPECT_NEAR(linear_to_xyz(c).y, 1.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c[i], 1.0, 2e-3) << i;
}

TEST(Cct, Planckian2856KIsIlluminantA) {
  const Chromaticity xy = planckian_xy(2856);
  EXPECT_NEAR(xy.x, 0.4476, 1e-3);
  EXPECT_NEAR(xy.y, 0.4074, 1e-3);
  // CIE 15 defines A's spectrum as Planck's law with c2 = 1.435e-2 and T = 2848 K (2856 K on
  // the ITS-90 c2); at that c2/T the integral reproduces A's tabulated (0.44757, 0.40745).
  const Chromaticity a = planckian_xy(2848 * 1.4388 / 1.435);
  EXPECT_NEAR(a.x, 0.44757, 2e-5);
  EXPECT_NEAR(a.y, 0.40745, 2e-5);
}

TEST(Cct, PlanckianAgreesWithKimSpline) {
  // Kim et al. (2002) cubic-spline fit of the Planckian locus, an independent formula.
  for (double t : {1700.0, 2000.0, 2500.0, 3000.0, 3500.0, 3999.0}) {
    const double t2 = t * t, t3 = t2 * t;
    const double x = -0.2661239e9 / t3 - 0.2343589e6 / t2 + 0.8776956e3 / t + 0.179910;
    const double x2 = x * x, x3 = x2 * x;
    const double y = t < 2222 ? -1.1063814 * x3 - 1.34811020 * x2 + 2.18555832 * x - 0.20219683
                              : -0.9549476 * x3 - 1.37418593 * x2 + 2.09137015 * x - 0.16748867;
    const Chromaticity p = planckian_xy(t);
    EXPECT_NEAR(p.x, x, 1e-3) << t;
    EXPECT_NEAR(p.y, y, 1e-3) << t;
  }
}

TEST(Cct, DaylightUsesPlanckianBelow4000K) {
  EXPECT_EQ(daylight_xy(3999), planckian_xy(3999));
  EXPECT_EQ(daylight_xy(4000), daylight_locus_xy(4000));
  EXPECT_EQ(daylight_xy(9000), daylight_locus_xy(9000));
}

TEST(Cct, LowTemperatureIsWarm) {
  const Rgb c = daylight_rgb(2700);
  EXPECT_GT(c.r, c.g);
  EXPECT_GT(c.g, c.b);
  EXPECT_NEAR(linear_to_xyz(c).y, 1.0, 1e-12);
}

TEST(Cct, OutOfRangeTemperaturesThrow) {
  EXPECT_THROW(daylight_locus_xy(3999), InputError);
  EXPECT_THROW(daylight_locus_xy(25001), InputError);
  EXPECT_THROW(planckian_xy(999), InputError);
  EXPECT_THROW(daylight_rgb(30000), InputError);
  EXPECT_THROW(daylight_rgb(std::nan("")), InputError);
}

// --- CAT16 ---

TEST(Cat16, DegreeOfAdaptationFollowsCam16) {
  // D = F (1 - exp((-La - 42) / 92) / 3.6): 1 - exp(-42/92)/3.6 in the dark, towards 1 in
  // bright light, lower for a dim surround.
  EXPECT_NEAR(cat16_degree_of_adaptation(0), 1 - std::exp(-42.0 / 92) / 3.6, 1e-12);
  EXPECT_NEAR(cat16_degree_of_adaptation(1e4), 1.0, 1e-12);
  for (double la : {1.0, 20.0, 63.7, 318.3, 2000.0}) {
    EXPECT_GT(cat16_degree_of_adaptation(la * 2), cat16_degree_of_adaptation(la)) << la;
    EXPECT_NEAR(cat16_degree_of_adaptation(la, 0.9), 0.9 * cat16_degree_of_adaptation(la), 1e-12)
        << la;
  }
}

TEST(Cat16, NoAdaptationIsIdentity) {
  // Through M16 and its inverse and back, for colours and whites of any kind.
  const Xyz warm = xy_to_xyz(planckian_xy(2856), 1.0);
  for (const Rgb& c : {Rgb(0.2, 0.5, 0.9), Rgb(0.8, 0.1, 0.05), Rgb(0.01, 0.02, 0.03)}) {
    const Xyz x = linear_to_xyz(c);
    const Xyz y = cat16_adapt(x, warm, kD65White, 0.0);
    EXPECT_NEAR(y.x, x.x, 1e-12);
    EXPECT_NEAR(y.y, x.y, 1e-12);
    EXPECT_NEAR(y.z, x.z, 1e-12);
  }
}

TEST(Cat16, CompleteAdaptationMakesTheAdaptingWhiteNeutral) {
  // A grey surface under a coloured light (white of CCT T) looks neutral once adapted to it,
  // at the same lightness; half adapted it keeps part of the cast.
  for (double cct : {2000.0, 2856.0, 4000.0, 10000.0}) {
    const Xyz white = xy_to_xyz(daylight_xy(cct), 1.0);
    for (double grey : {0.2, 0.5, 0.8}) {
      const Xyz surface{white.x * grey, white.y * grey, white.z * grey};
      const Lab full = xyz_to_lab(cat16_adapt(surface, white, kD65White, 1.0));
      EXPECT_NEAR(full.l, 100 * std::cbrt(grey) * 1.16 - 16, 1.0) << cct;
      EXPECT_NEAR(full.a, 0, 1e-9) << cct;
      EXPECT_NEAR(full.b, 0, 1e-9) << cct;
      const Lab none = xyz_to_lab(surface);
      const Lab half = xyz_to_lab(cat16_adapt(surface, white, kD65White, 0.5));
      const double c_none = std::hypot(none.a, none.b), c_half = std::hypot(half.a, half.b);
      EXPECT_GT(c_none, 3) << cct;
      EXPECT_LT(c_half, 0.75 * c_none) << cct;
      EXPECT_GT(c_half, 0.25 * c_none) << cct;
    }
  }
}

TEST(Cat16, AdaptingThereAndBackIsIdentity) {
  const Xyz a = xy_to_xyz(planckian_xy(2500), 1.0), b = xy_to_xyz(daylight_locus_xy(7500), 1.0);
  const Xyz x = linear_to_xyz(Rgb(0.3, 0.6, 0.1));
  const Xyz back = cat16_adapt(cat16_adapt(x, a, b, 1.0), b, a, 1.0);
  EXPECT_NEAR(back.x, x.x, 1e-12);
  EXPECT_NEAR(back.y, x.y, 1e-12);
  EXPECT_NEAR(back.z, x.z, 1e-12);
}

}  // namespace
}  // namespace ca
