#include "common/light/cie_sky.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/base/error.h"

namespace ca {
namespace {

const double kSunAltitudes[] = {-10, 0, 5, 30, 60, 90};

// The table again, typed in separately from CIE S 011 Table 1, so a slip in either shows.
struct Coefficients {
  double a, b, c, d, e;
};
const Coefficients kTable[15] = {
    {4.0, -0.70, 0, -1.0, 0.00},   {4.0, -0.70, 2, -1.5, 0.15},   {1.1, -0.80, 0, -1.0, 0.00},
    {1.1, -0.80, 2, -1.5, 0.15},   {0.0, -1.00, 0, -1.0, 0.00},   {0.0, -1.00, 2, -1.5, 0.15},
    {0.0, -1.00, 5, -2.5, 0.30},   {0.0, -1.00, 10, -3.0, 0.45},  {-1.0, -0.55, 2, -1.5, 0.15},
    {-1.0, -0.55, 5, -2.5, 0.30},  {-1.0, -0.55, 10, -3.0, 0.45}, {-1.0, -0.32, 10, -3.0, 0.45},
    {-1.0, -0.32, 16, -3.0, 0.30}, {-1.0, -0.15, 16, -3.0, 0.30}, {-1.0, -0.15, 24, -2.8, 0.15}};

// L/L_z straight from the standard, in angles: χ by the spherical law of cosines.
double direct_relative_luminance(const Coefficients& k, double zenith, double azimuth,
                                 double sun_zenith, double sun_azimuth) {
  const double cos_chi = std::cos(sun_zenith) * std::cos(zenith) +
                         std::sin(sun_zenith) * std::sin(zenith) * std::cos(azimuth - sun_azimuth);
  const double chi = std::acos(std::clamp(cos_chi, -1.0, 1.0));
  auto f = [&](double x) {
    return 1 + k.c * (std::exp(k.d * x) - std::exp(k.d * kPi / 2)) +
           k.e * std::cos(x) * std::cos(x);
  };
  auto phi = [&](double z) { return 1 + k.a * std::exp(k.b / std::cos(z)); };
  return f(chi) * phi(zenith) / (f(sun_zenith) * phi(0));
}

TEST(CieSky, TableMatchesIndependentTranscription) {
  ASSERT_EQ(cie_sky_types().size(), 15u);
  for (int t = 1; t <= 15; ++t) {
    const CieSkyType& s = cie_sky_type(t);
    const Coefficients& k = kTable[t - 1];
    EXPECT_EQ(s.number, t);
    EXPECT_EQ(s.a, k.a) << t;
    EXPECT_EQ(s.b, k.b) << t;
    EXPECT_EQ(s.c, k.c) << t;
    EXPECT_EQ(s.d, k.d) << t;
    EXPECT_EQ(s.e, k.e) << t;
    EXPECT_GT(std::string(s.name).size(), 10u) << t;
  }
  EXPECT_NE(std::string(cie_sky_type(1).name).find("overcast"), std::string::npos);
  EXPECT_NE(std::string(cie_sky_type(12).name).find("clear"), std::string::npos);
}

TEST(CieSky, RejectsTypesOutsideOneToFifteen) {
  EXPECT_THROW(cie_sky_type(0), InputError);
  EXPECT_THROW(cie_sky_type(16), InputError);
  EXPECT_THROW(CieSky(0, Vec3(0, 0, 1)), InputError);
}

TEST(CieSky, ZenithRelativeLuminanceIsOneForAllTypes) {
  for (int t = 1; t <= 15; ++t)
    for (double altitude : kSunAltitudes) {
      const CieSky sky(t, AltitudeAzimuth{altitude, 137});
      EXPECT_NEAR(sky.relative_luminance(Vec3(0, 0, 1)), 1.0, 1e-15) << t << " " << altitude;
      EXPECT_NEAR(sky.luminance(Vec3(0, 0, 1)), sky.zenith_luminance(),
                  1e-12 * sky.zenith_luminance());
    }
}

// The overcast sky's horizon is 1/φ(0) = 1/(1 + 4e^-0.7) of its zenith, whatever the sun,
// within 0.5% of the 1/3 of Moon & Spencer's overcast sky (1 + 2 sin h)/3.
TEST(CieSky, OvercastHorizonRatioMatchesGradation) {
  const double expected = 1 / (1 + 4 * std::exp(-0.7));
  for (double altitude : kSunAltitudes)
    for (double azimuth : {0.0, 90.0, 200.0}) {
      const CieSky sky(1, AltitudeAzimuth{altitude, 0});
      const double horizon = sky.relative_luminance(direction_from_altitude_azimuth(0, azimuth));
      EXPECT_NEAR(horizon, expected, 1e-15);
    }
  EXPECT_NEAR(expected, 1.0 / 3, 0.005 / 3);
}

TEST(CieSky, RelativeLuminanceMatchesDirectFormula) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> zenith(0, 89.9 * kDegree), azimuth(0, 2 * kPi);
  for (int t = 1; t <= 15; ++t)
    for (double altitude : kSunAltitudes) {
      const double sun_azimuth = 1.234;
      const CieSky sky(t, AltitudeAzimuth{altitude, sun_azimuth / kDegree});
      const double sun_zenith = (90 - altitude) * kDegree;
      for (int i = 0; i < 50; ++i) {
        const double z = zenith(rng), a = azimuth(rng);
        const double expected =
            direct_relative_luminance(kTable[t - 1], z, a, sun_zenith, sun_azimuth);
        const Vec3 w = direction_from_altitude_azimuth(90 - z / kDegree, a / kDegree);
        EXPECT_NEAR(sky.relative_luminance(w), expected, 1e-12 * expected)
            << "type " << t << " sun " << altitude << " Z " << z / kDegree;
      }
    }
}

TEST(CieSky, UniformSkyGivesPiTimesLuminanceOnHorizontalPlane) {
  const CieSky sky(5, AltitudeAzimuth{40, 100}, SkyScale::zenith_luminance(1000));
  EXPECT_NEAR(sky.relative_luminance(direction_from_altitude_azimuth(3, 250)), 1.0, 1e-15);
  EXPECT_NEAR(sky.diffuse_horizontal_illuminance(), kPi * 1000, 1e-12 * kPi * 1000);
  // A vertical plane sees a quarter sphere: π/2·L.
  EXPECT_NEAR(sky.plane_illuminance(Vec3(0, -1, 0)), kPi / 2 * 1000, 1e-10 * 1000);
}

// E_3(x) = ∫_0^1 μ e^{-x/μ} dμ (exponential integral), E_1(x) = −Ei(−x).
double exponential_integral_e3(double x) {
  const double e1 = -std::expint(-x);
  return 0.5 * (std::exp(-x) * (1 - x) + x * x * e1);
}

// Without an indicatrix (types 1, 3, 5) E_dh/L_z = 2π·(1/2 + a·E_3(−b)) / φ(0) in closed
// form: the integrator's accuracy without any help from symmetry.
TEST(CieSky, GradationOnlySkiesMatchClosedFormHorizontalRatio) {
  for (int t : {1, 3, 5}) {
    const Coefficients& k = kTable[t - 1];
    const double expected =
        2 * kPi * (0.5 + k.a * exponential_integral_e3(-k.b)) / (1 + k.a * std::exp(k.b));
    for (double altitude : {-10.0, 0.0, 33.0, 90.0}) {
      const CieSky sky(t, AltitudeAzimuth{altitude, 75});
      EXPECT_NEAR(sky.horizontal_illuminance_ratio(), expected, 1e-12 * expected) << t;
    }
  }
}

TEST(CieSky, ScaleByIlluminanceOrZenithLuminance) {
  const CieSky by_lux(12, AltitudeAzimuth{35, 180},
                      SkyScale::diffuse_horizontal_illuminance(20000));
  EXPECT_NEAR(by_lux.diffuse_horizontal_illuminance(), 20000, 1e-9);
  const CieSky by_lz(12, AltitudeAzimuth{35, 180},
                     SkyScale::zenith_luminance(by_lux.zenith_luminance()));
  EXPECT_NEAR(by_lz.diffuse_horizontal_illuminance(), 20000, 1e-9);
  const CieSky by_default(12, AltitudeAzimuth{35, 180});
  EXPECT_NEAR(by_default.diffuse_horizontal_illuminance(), kDefaultDiffuseHorizontalIlluminance,
              1e-9);
  EXPECT_NEAR(by_lux.plane_illuminance(Vec3(0, 0, 1)), 20000, 20000 * 1e-12);
  EXPECT_THROW(CieSky(12, Vec3(0, 0, 1), SkyScale::zenith_luminance(0)), InputError);
  EXPECT_THROW(CieSky(12, Vec3(0, 0, 1), SkyScale::diffuse_horizontal_illuminance(-5)), InputError);
  EXPECT_THROW(CieSky(12, Vec3(0, 0, 1), SkyScale::diffuse_horizontal_illuminance(NAN)),
               InputError);
}

TEST(CieSky, TintIsScaledToUnitLuminance) {
  const CieSky sky(8, AltitudeAzimuth{20, 90}, {}, Rgb(2, 2, 4));
  EXPECT_NEAR(sky.tint().luminance(), 1.0, 1e-15);
  EXPECT_NEAR(sky.tint().b / sky.tint().r, 2.0, 1e-15);
  const Vec3 w = direction_from_altitude_azimuth(40, 10);
  EXPECT_NEAR(sky.luminance_rgb(w).luminance(), sky.luminance(w), 1e-12 * sky.luminance(w));
  EXPECT_THROW(CieSky(8, Vec3(0, 0, 1), {}, Rgb(0, 0, 0)), InputError);
  EXPECT_THROW(CieSky(8, Vec3(0, 0, 1), {}, Rgb(1, -0.1, 1)), InputError);
}

TEST(CieSky, SunBelowHorizonGivesFinitePositiveLuminance) {
  for (int t = 1; t <= 15; ++t) {
    const CieSky sky(t, AltitudeAzimuth{-10, 250});
    EXPECT_TRUE(std::isfinite(sky.zenith_luminance()) && sky.zenith_luminance() > 0);
    for (double altitude = 0; altitude <= 90; altitude += 7.5)
      for (double azimuth = 0; azimuth < 360; azimuth += 15) {
        const double l = sky.luminance(direction_from_altitude_azimuth(altitude, azimuth));
        EXPECT_TRUE(std::isfinite(l) && l > 0) << t << " " << altitude << " " << azimuth;
      }
  }
}

TEST(CieSky, FiniteAndContinuousAtTheHorizon) {
  for (int t = 1; t <= 15; ++t) {
    const CieSky sky(t, AltitudeAzimuth{20, 0});
    const double at_horizon = sky.relative_luminance(Vec3(1, 0, 0));
    for (double z : {1e-300, 1e-17, 1e-9, -1e-9}) {
      const double l = sky.relative_luminance(Vec3(1, 0, z));
      EXPECT_TRUE(std::isfinite(l)) << t << " " << z;
      EXPECT_NEAR(l, at_horizon, 1e-8 * at_horizon) << t << " " << z;
    }
    EXPECT_EQ(cie_sky_type(t).gradation(0), 1.0);
    EXPECT_EQ(cie_sky_type(t).gradation(1e-320), 1.0);
  }
}

TEST(CieSky, SunAtZenithIsAzimuthallySymmetric) {
  for (int t = 1; t <= 15; ++t) {
    const CieSky sky(t, AltitudeAzimuth{90, 0});
    const double l0 = sky.relative_luminance(direction_from_altitude_azimuth(25, 0));
    for (double azimuth : {45.0, 170.0, 300.0})
      EXPECT_NEAR(sky.relative_luminance(direction_from_altitude_azimuth(25, azimuth)), l0,
                  1e-13 * l0);
  }
}

TEST(CieSky, AltitudeAzimuthRoundTrips) {
  const Vec3 w = direction_from_altitude_azimuth(30, 135);
  EXPECT_NEAR(w.x, std::cos(30 * kDegree) * std::sin(135 * kDegree), 1e-15);  // east
  EXPECT_NEAR(w.y, std::cos(30 * kDegree) * std::cos(135 * kDegree), 1e-15);  // north
  const AltitudeAzimuth aa = altitude_azimuth(w * 3.0);
  EXPECT_NEAR(aa.altitude_deg, 30, 1e-12);
  EXPECT_NEAR(aa.azimuth_deg, 135, 1e-12);
  EXPECT_NEAR(altitude_azimuth(direction_from_altitude_azimuth(-5, -90)).azimuth_deg, 270, 1e-12);
}

TEST(CieSky, ParsesAltitudeAzimuth) {
  const AltitudeAzimuth aa = parse_altitude_azimuth("-5.5, 270", "--sun");
  EXPECT_EQ(aa.altitude_deg, -5.5);
  EXPECT_EQ(aa.azimuth_deg, 270);
  for (const char* bad :
       {"30", "30,", ",180", "a,b", "30,180,5", "91,0", "-90.5,0", "nan,0", "30;180"})
    EXPECT_THROW(parse_altitude_azimuth(bad, "--sun"), InputError) << bad;
  try {
    parse_altitude_azimuth("91,0", "--sun");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--sun"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("altitude"), std::string::npos);
  }
}

}  // namespace
}  // namespace ca
