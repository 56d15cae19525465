#include "common/light/sun.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <span>
#include <string_view>

#include "common/base/error.h"

namespace ca {
namespace {

// ---- SPA periodic terms (Reda & Andreas, Table A4.2 and A4.3) ----------------------------
// Earth heliocentric longitude L, latitude B and radius R: sum of A·cos(B + C·JME) per
// power of JME, in 1e-8 rad (L, B) or 1e-8 AU (R).
struct PeriodicTerm {
  double a, b, c;
};

constexpr PeriodicTerm kL0[] = {
    {175347046, 0, 0},           {3341656, 4.6692568, 6283.07585},
    {34894, 4.6261, 12566.1517}, {3497, 2.7441, 5753.3849},
    {3418, 2.8289, 3.5231},      {3136, 3.6277, 77713.7715},
    {2676, 4.4181, 7860.4194},   {2343, 6.1352, 3930.2097},
    {1324, 0.7425, 11506.7698},  {1273, 2.0371, 529.691},
    {1199, 1.1096, 1577.3435},   {990, 5.233, 5884.927},
    {902, 2.045, 26.298},        {857, 3.508, 398.149},
    {780, 1.179, 5223.694},      {753, 2.533, 5507.553},
    {505, 4.583, 18849.228},     {492, 4.205, 775.523},
    {357, 2.92, 0.067},          {317, 5.849, 11790.629},
    {284, 1.899, 796.298},       {271, 0.315, 10977.079},
    {243, 0.345, 5486.778},      {206, 4.806, 2544.314},
    {205, 1.869, 5573.143},      {202, 2.458, 6069.777},
    {156, 0.833, 213.299},       {132, 3.411, 2942.463},
    {126, 1.083, 20.775},        {115, 0.645, 0.98},
    {103, 0.636, 4694.003},      {102, 0.976, 15720.839},
    {102, 4.267, 7.114},         {99, 6.21, 2146.17},
    {98, 0.68, 155.42},          {86, 5.98, 161000.69},
    {85, 1.3, 6275.96},          {85, 3.67, 71430.7},
    {80, 1.81, 17260.15},        {79, 3.04, 12036.46},
    {75, 1.76, 5088.63},         {74, 3.5, 3154.69},
    {74, 4.68, 801.82},          {70, 0.83, 9437.76},
    {62, 3.98, 8827.39},         {61, 1.82, 7084.9},
    {57, 2.78, 6286.6},          {56, 4.39, 14143.5},
    {56, 3.47, 6279.55},         {52, 0.19, 12139.55},
    {52, 1.33, 1748.02},         {51, 0.28, 5856.48},
    {49, 0.49, 1194.45},         {41, 5.37, 8429.24},
    {41, 2.4, 19651.05},         {39, 6.17, 10447.39},
    {37, 6.04, 10213.29},        {37, 2.57, 1059.38},
    {36, 1.71, 2352.87},         {36, 1.78, 6812.77},
    {33, 0.59, 17789.85},        {30, 0.44, 83996.85},
    {30, 2.74, 1349.87},         {25, 3.16, 4690.48},
};
constexpr PeriodicTerm kL1[] = {
    {628331966747, 0, 0},       {206059, 2.678235, 6283.07585},
    {4303, 2.6351, 12566.1517}, {425, 1.59, 3.523},
    {119, 5.796, 26.298},       {109, 2.966, 1577.344},
    {93, 2.59, 18849.23},       {72, 1.14, 529.69},
    {68, 1.87, 398.15},         {67, 4.41, 5507.55},
    {59, 2.89, 5223.69},        {56, 2.17, 155.42},
    {45, 0.4, 796.3},           {36, 0.47, 775.52},
    {29, 2.65, 7.11},           {21, 5.34, 0.98},
    {19, 1.85, 5486.78},        {19, 4.97, 213.3},
    {17, 2.99, 6275.96},        {16, 0.03, 2544.31},
    {16, 1.43, 2146.17},        {15, 1.21, 10977.08},
    {12, 2.83, 1748.02},        {12, 3.26, 5088.63},
    {12, 5.27, 1194.45},        {12, 2.08, 4694},
    {11, 0.77, 553.57},         {10, 1.3, 6286.6},
    {10, 4.24, 1349.87},        {9, 2.7, 242.73},
    {9, 5.64, 951.72},          {8, 5.3, 2352.87},
    {6, 2.65, 9437.76},         {6, 4.67, 4690.48},
};
constexpr PeriodicTerm kL2[] = {
    {52919, 0, 0},     {8720, 1.0721, 6283.0758}, {309, 0.867, 12566.152}, {27, 0.05, 3.52},
    {16, 5.19, 26.3},  {16, 3.68, 155.42},        {10, 0.76, 18849.23},    {9, 2.06, 77713.77},
    {7, 0.83, 775.52}, {5, 4.66, 1577.34},        {4, 1.03, 7.11},         {4, 3.44, 5573.14},
    {3, 5.14, 796.3},  {3, 6.05, 5507.55},        {3, 1.19, 242.73},       {3, 6.12, 529.69},
    {3, 0.31, 398.15}, {3, 2.28, 553.57},         {2, 4.38, 5223.69},      {2, 3.75, 0.98},
};
constexpr PeriodicTerm kL3[] = {
    {289, 5.844, 6283.076}, {35, 0, 0},         {17, 5.49, 12566.15}, {3, 5.2, 155.42},
    {1, 4.72, 3.52},        {1, 5.3, 18849.23}, {1, 5.97, 242.73},
};
constexpr PeriodicTerm kL4[] = {{114, 3.142, 0}, {8, 4.13, 6283.08}, {1, 3.84, 12566.15}};
constexpr PeriodicTerm kL5[] = {{1, 3.14, 0}};

constexpr PeriodicTerm kB0[] = {
    {280, 3.199, 84334.662}, {102, 5.422, 5507.553}, {80, 3.88, 5223.69},
    {44, 3.7, 2352.87},      {32, 4, 1577.34},
};
constexpr PeriodicTerm kB1[] = {{9, 3.9, 5507.55}, {6, 1.73, 5223.69}};

constexpr PeriodicTerm kR0[] = {
    {100013989, 0, 0},
    {1670700, 3.0984635, 6283.07585},
    {13956, 3.05525, 12566.1517},
    {3084, 5.1985, 77713.7715},
    {1628, 1.1739, 5753.3849},
    {1576, 2.8469, 7860.4194},
    {925, 5.453, 11506.77},
    {542, 4.564, 3930.21},
    {472, 3.661, 5884.927},
    {346, 0.964, 5507.553},
    {329, 5.9, 5223.694},
    {307, 0.299, 5573.143},
    {243, 4.273, 11790.629},
    {212, 5.847, 1577.344},
    {186, 5.022, 10977.079},
    {175, 3.012, 18849.228},
    {110, 5.055, 5486.778},
    {98, 0.89, 6069.78},
    {86, 5.69, 15720.84},
    {86, 1.27, 161000.69},
    {65, 0.27, 17260.15},
    {63, 0.92, 529.69},
    {57, 2.01, 83996.85},
    {56, 5.24, 71430.7},
    {49, 3.25, 2544.31},
    {47, 2.58, 775.52},
    {45, 5.54, 9437.76},
    {43, 6.01, 6275.96},
    {39, 5.36, 4694},
    {38, 2.39, 8827.39},
    {37, 0.83, 19651.05},
    {37, 4.9, 12139.55},
    {36, 1.67, 12036.46},
    {35, 1.84, 2942.46},
    {33, 0.24, 7084.9},
    {32, 0.18, 5088.63},
    {32, 1.78, 398.15},
    {28, 1.21, 6286.6},
    {28, 1.9, 6279.55},
    {26, 4.59, 10447.39},
};
constexpr PeriodicTerm kR1[] = {
    {103019, 1.10749, 6283.07585},
    {1721, 1.0644, 12566.1517},
    {702, 3.142, 0},
    {32, 1.02, 18849.23},
    {31, 2.84, 5507.55},
    {25, 1.32, 5223.69},
    {18, 1.42, 1577.34},
    {10, 5.91, 10977.08},
    {9, 1.42, 6275.96},
    {9, 0.27, 5486.78},
};
constexpr PeriodicTerm kR2[] = {
    {4359, 5.7846, 6283.0758}, {124, 5.579, 12566.152}, {12, 3.14, 0},
    {9, 3.63, 77713.77},       {6, 1.87, 5573.14},      {3, 5.47, 18849.23},
};
constexpr PeriodicTerm kR3[] = {{145, 4.273, 6283.076}, {7, 3.92, 12566.15}};
constexpr PeriodicTerm kR4[] = {{4, 2.56, 6283.08}};

// Nutation in longitude and obliquity: the argument is Σ Y_j·X_j over the five Delaunay-type
// arguments X (D, M, M', F, Ω); Δψ += (a + b·JCE)·sin(arg), Δε += (c + d·JCE)·cos(arg),
// in 0.0001″.
struct NutationTerm {
  std::array<int, 5> y;
  double a, b, c, d;
};

constexpr NutationTerm kNutation[] = {
    {{0, 0, 0, 0, 1}, -171996, -174.2, 92025, 8.9},
    {{-2, 0, 0, 2, 2}, -13187, -1.6, 5736, -3.1},
    {{0, 0, 0, 2, 2}, -2274, -0.2, 977, -0.5},
    {{0, 0, 0, 0, 2}, 2062, 0.2, -895, 0.5},
    {{0, 1, 0, 0, 0}, 1426, -3.4, 54, -0.1},
    {{0, 0, 1, 0, 0}, 712, 0.1, -7, 0},
    {{-2, 1, 0, 2, 2}, -517, 1.2, 224, -0.6},
    {{0, 0, 0, 2, 1}, -386, -0.4, 200, 0},
    {{0, 0, 1, 2, 2}, -301, 0, 129, -0.1},
    {{-2, -1, 0, 2, 2}, 217, -0.5, -95, 0.3},
    {{-2, 0, 1, 0, 0}, -158, 0, 0, 0},
    {{-2, 0, 0, 2, 1}, 129, 0.1, -70, 0},
    {{0, 0, -1, 2, 2}, 123, 0, -53, 0},
    {{2, 0, 0, 0, 0}, 63, 0, 0, 0},
    {{0, 0, 1, 0, 1}, 63, 0.1, -33, 0},
    {{2, 0, -1, 2, 2}, -59, 0, 26, 0},
    {{0, 0, -1, 0, 1}, -58, -0.1, 32, 0},
    {{0, 0, 1, 2, 1}, -51, 0, 27, 0},
    {{-2, 0, 2, 0, 0}, 48, 0, 0, 0},
    {{0, 0, -2, 2, 1}, 46, 0, -24, 0},
    {{2, 0, 0, 2, 2}, -38, 0, 16, 0},
    {{0, 0, 2, 2, 2}, -31, 0, 13, 0},
    {{0, 0, 2, 0, 0}, 29, 0, 0, 0},
    {{-2, 0, 1, 2, 2}, 29, 0, -12, 0},
    {{0, 0, 0, 2, 0}, 26, 0, 0, 0},
    {{-2, 0, 0, 2, 0}, -22, 0, 0, 0},
    {{0, 0, -1, 2, 1}, 21, 0, -10, 0},
    {{0, 2, 0, 0, 0}, 17, -0.1, 0, 0},
    {{2, 0, -1, 0, 1}, 16, 0, -8, 0},
    {{-2, 2, 0, 2, 2}, -16, 0.1, 7, 0},
    {{0, 1, 0, 0, 1}, -15, 0, 9, 0},
    {{-2, 0, 1, 0, 1}, -13, 0, 7, 0},
    {{0, -1, 0, 0, 1}, -12, 0, 6, 0},
    {{0, 0, 2, -2, 0}, 11, 0, 0, 0},
    {{2, 0, -1, 2, 1}, -10, 0, 5, 0},
    {{2, 0, 1, 2, 2}, -8, 0, 3, 0},
    {{0, 1, 0, 2, 2}, 7, 0, -3, 0},
    {{-2, 1, 1, 0, 0}, -7, 0, 0, 0},
    {{0, -1, 0, 2, 2}, -7, 0, 3, 0},
    {{2, 0, 0, 2, 1}, -7, 0, 3, 0},
    {{2, 0, 1, 0, 0}, 6, 0, 0, 0},
    {{-2, 0, 2, 2, 2}, 6, 0, -3, 0},
    {{-2, 0, 1, 2, 1}, 6, 0, -3, 0},
    {{2, 0, -2, 0, 1}, -6, 0, 3, 0},
    {{2, 0, 0, 0, 1}, -6, 0, 3, 0},
    {{0, -1, 1, 0, 0}, 5, 0, 0, 0},
    {{-2, -1, 0, 2, 1}, -5, 0, 3, 0},
    {{-2, 0, 0, 0, 1}, -5, 0, 3, 0},
    {{0, 0, 2, 2, 1}, -5, 0, 3, 0},
    {{-2, 0, 2, 0, 1}, 4, 0, 0, 0},
    {{-2, 1, 0, 2, 1}, 4, 0, 0, 0},
    {{0, 0, 1, -2, 0}, 4, 0, 0, 0},
    {{-1, 0, 1, 0, 0}, -4, 0, 0, 0},
    {{-2, 1, 0, 0, 0}, -4, 0, 0, 0},
    {{1, 0, 0, 0, 0}, -4, 0, 0, 0},
    {{0, 0, 1, 2, 0}, 3, 0, 0, 0},
    {{0, 0, -2, 2, 2}, -3, 0, 0, 0},
    {{-1, -1, 1, 0, 0}, -3, 0, 0, 0},
    {{0, 1, 1, 0, 0}, -3, 0, 0, 0},
    {{0, -1, 1, 2, 2}, -3, 0, 0, 0},
    {{2, -1, -1, 2, 2}, -3, 0, 0, 0},
    {{0, 0, 3, 2, 2}, -3, 0, 0, 0},
    {{2, -1, 0, 2, 2}, -3, 0, 0, 0},
};
static_assert(std::size(kNutation) == 63);

// Sun's apparent radius and the refraction at the horizon (SPA defaults): the refraction
// correction is skipped once the true altitude is below −(radius + refraction).
constexpr double kSunRadiusDeg = 0.26667;
constexpr double kHorizonRefractionDeg = 0.5667;
// Altitude of the sun's centre at apparent sunrise and sunset (A.2).
constexpr double kRiseSetAltitudeDeg = -0.8333;

double rad(double deg) { return deg * kDegree; }
double deg(double r) { return r / kDegree; }

// Into [0, 360).
double wrap_360(double d) {
  double w = std::fmod(d, 360.0);
  return w < 0 ? w + 360.0 : w;
}
// Into (−180, 180].
double wrap_180(double d) {
  double w = wrap_360(d);
  return w > 180.0 ? w - 360.0 : w;
}
// Into [0, 1).
double wrap_unit(double x) {
  double w = x - std::floor(x);
  return w >= 1.0 ? 0.0 : w;
}

// Σ_i (Σ_k A cos(B + C·τ)) τ^i for the series of one quantity.
double earth_series(std::span<const std::span<const PeriodicTerm>> series, double jme) {
  double total = 0;
  double power = 1;
  for (auto terms : series) {
    double sum = 0;
    for (const PeriodicTerm& t : terms) sum += t.a * std::cos(t.b + t.c * jme);
    total += sum * power;
    power *= jme;
  }
  return total / 1e8;
}

struct Heliocentric {
  double longitude_deg, latitude_deg, radius_au;
};

Heliocentric earth_heliocentric(double jme) {
  static constexpr std::span<const PeriodicTerm> kL[] = {kL0, kL1, kL2, kL3, kL4, kL5};
  static constexpr std::span<const PeriodicTerm> kB[] = {kB0, kB1};
  static constexpr std::span<const PeriodicTerm> kR[] = {kR0, kR1, kR2, kR3, kR4};
  return {wrap_360(deg(earth_series(kL, jme))), deg(earth_series(kB, jme)), earth_series(kR, jme)};
}

double cubic(double a0, double a1, double a2, double a3, double x) {
  return ((a3 * x + a2) * x + a1) * x + a0;
}

struct Nutation {
  double longitude_deg, obliquity_deg;  // Δψ, Δε
};

Nutation nutation(double jce) {
  const std::array<double, 5> x = {
      cubic(297.85036, 445267.111480, -0.0019142, 1.0 / 189474, jce),  // D, Moon elongation
      cubic(357.52772, 35999.050340, -0.0001603, -1.0 / 300000, jce),  // M, Sun anomaly
      cubic(134.96298, 477198.867398, 0.0086972, 1.0 / 56250, jce),    // M', Moon anomaly
      cubic(93.27191, 483202.017538, -0.0036825, 1.0 / 327270, jce),   // F, Moon latitude arg.
      cubic(125.04452, -1934.136261, 0.0020708, 1.0 / 450000, jce),    // Ω, ascending node
  };
  double psi = 0, eps = 0;
  for (const NutationTerm& t : kNutation) {
    double arg = 0;
    for (int j = 0; j < 5; ++j) arg += x[j] * t.y[j];
    psi += (t.a + t.b * jce) * std::sin(rad(arg));
    eps += (t.c + t.d * jce) * std::cos(rad(arg));
  }
  return {psi / 36e6, eps / 36e6};
}

// Mean obliquity of the ecliptic, arc seconds (Laskar's polynomial in U = JME/10).
double mean_obliquity_arcsec(double jme) {
  static constexpr double kC[] = {84381.448, -4680.93, -1.55, 1999.25, -51.38, -249.67,
                                  -39.05,    7.12,     27.87, 5.79,    2.45};
  const double u = jme / 10;
  double sum = 0;
  for (int i = 10; i >= 0; --i) sum = sum * u + kC[i];
  return sum;
}

// Julian day (UT) of a calendar day with a fractional day part, SPA eq. 4: the Gregorian
// correction applies from 1582-10-15; INT truncates towards zero.
double julian_day(int year, int month, double day_fraction) {
  if (month < 3) {
    month += 12;
    year -= 1;
  }
  double jd = std::trunc(365.25 * (year + 4716.0)) + std::trunc(30.6001 * (month + 1)) +
              day_fraction - 1524.5;
  if (jd > 2299160.0) {
    const double a = std::trunc(year / 100.0);
    jd += 2 - a + std::trunc(a / 4);
  }
  return jd;
}

// The geocentric part of the SPA for one instant: what does not depend on the observer.
struct Geocentric {
  double jd, jme;
  double radius_au;
  double nutation_longitude_deg;  // Δψ
  double obliquity_deg;           // ε
  double sidereal_time_deg;       // ν, apparent at Greenwich
  double right_ascension_deg;     // α
  double declination_deg;         // δ
};

Geocentric geocentric(double jd, double delta_t_s) {
  const double jde = jd + delta_t_s / 86400;
  const double jc = (jd - 2451545) / 36525;
  const double jce = (jde - 2451545) / 36525;
  const double jme = jce / 10;

  const Heliocentric earth = earth_heliocentric(jme);
  const double theta = wrap_360(earth.longitude_deg + 180);  // geocentric longitude Θ
  const double beta = -earth.latitude_deg;
  const Nutation n = nutation(jce);
  const double eps = mean_obliquity_arcsec(jme) / 3600 + n.obliquity_deg;
  const double aberration = -20.4898 / (3600 * earth.radius_au);
  const double lambda = theta + n.longitude_deg + aberration;  // apparent longitude

  const double nu0 = wrap_360(280.46061837 + 360.98564736629 * (jd - 2451545) +
                              jc * jc * (0.000387933 - jc / 38710000));
  const double nu = nu0 + n.longitude_deg * std::cos(rad(eps));

  const double l = rad(lambda), e = rad(eps), b = rad(beta);
  const double alpha =
      wrap_360(deg(std::atan2(std::sin(l) * std::cos(e) - std::tan(b) * std::sin(e), std::cos(l))));
  const double delta =
      deg(std::asin(std::sin(b) * std::cos(e) + std::cos(b) * std::sin(e) * std::sin(l)));
  return {jd, jme, earth.radius_au, n.longitude_deg, eps, nu, alpha, delta};
}

// Equation of time, minutes (SPA appendix A.1).
double equation_of_time_min(const Geocentric& g) {
  const double t = g.jme;
  const double m =
      wrap_360(280.4664567 +
               t * (360007.6982779 +
                    t * (0.03032028 + t * (1.0 / 49931 + t * (-1.0 / 15300 + t * (-1.0 / 2e6))))));
  double e = 4 * (m - 0.0057183 - g.right_ascension_deg +
                  g.nutation_longitude_deg * std::cos(rad(g.obliquity_deg)));
  // E is a small angle; the sum can land a whole turn (1440 min) off.
  if (e > 20) e -= 1440;
  if (e < -20) e += 1440;
  return e;
}

SolarPosition topocentric(const Geocentric& g, const SolarObserver& o) {
  const double phi = rad(o.latitude_deg);
  const double h = rad(wrap_360(g.sidereal_time_deg + o.longitude_deg - g.right_ascension_deg));
  const double delta = rad(g.declination_deg);

  // Parallax: the observer sits on the WGS-like ellipsoid (flattening 0.99664719) at E.
  const double xi = rad(8.794 / (3600 * g.radius_au));
  const double u = std::atan(0.99664719 * std::tan(phi));
  const double x = std::cos(u) + o.elevation_m / 6378140 * std::cos(phi);
  const double y = 0.99664719 * std::sin(u) + o.elevation_m / 6378140 * std::sin(phi);
  const double d_alpha =
      std::atan2(-x * std::sin(xi) * std::sin(h), std::cos(delta) - x * std::sin(xi) * std::cos(h));
  const double delta_p = std::atan2((std::sin(delta) - y * std::sin(xi)) * std::cos(d_alpha),
                                    std::cos(delta) - x * std::sin(xi) * std::cos(h));
  const double h_p = h - d_alpha;

  const double e0 = deg(std::asin(std::sin(phi) * std::sin(delta_p) +
                                  std::cos(phi) * std::cos(delta_p) * std::cos(h_p)));
  double refraction = 0;
  if (e0 >= -(kSunRadiusDeg + kHorizonRefractionDeg)) {
    refraction = o.pressure_mbar / 1010 * 283 / (273 + o.temperature_c) * 1.02 /
                 (60 * std::tan(rad(e0 + 10.3 / (e0 + 5.11))));
  }
  const double altitude = e0 + refraction;
  const double gamma = deg(
      std::atan2(std::sin(h_p), std::cos(h_p) * std::sin(phi) - std::tan(delta_p) * std::cos(phi)));

  SolarPosition p;
  p.altitude_deg = altitude;
  p.zenith_deg = 90 - altitude;
  p.true_altitude_deg = e0;
  p.azimuth_deg = wrap_360(gamma + 180);
  p.declination_deg = deg(delta_p);
  p.right_ascension_deg = wrap_360(g.right_ascension_deg + deg(d_alpha));
  p.hour_angle_deg = wrap_180(deg(h_p));
  p.equation_of_time_min = equation_of_time_min(g);
  p.earth_sun_distance_au = g.radius_au;
  return p;
}

void check_range(const char* what, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s %g is outside %g..%g", what, v, lo, hi);
    throw InputError(buf);
  }
}

void check_observer(const SolarObserver& o) {
  check_range("latitude", o.latitude_deg, -90, 90);
  check_range("longitude", o.longitude_deg, -180, 180);
  check_range("timezone", o.timezone_h, -18, 18);
  check_range("elevation (m)", o.elevation_m, -6500000, 1e7);
  check_range("pressure (mbar)", o.pressure_mbar, 0, 5000);
  check_range("temperature (°C)", o.temperature_c, -273, 6000);
  if (o.temperature_c == -273) throw InputError("temperature -273 °C is absolute zero");
  check_range("delta T (s)", o.delta_t_s, -8000, 8000);
}

void check_date(const LocalDate& d) {
  check_range("year", d.year, -2000, 6000);
  check_range("month", d.month, 1, 12);
  check_range("day", d.day, 1, days_in_month(d.year, d.month));
}

const char* month_name(int month) {
  static constexpr const char* kNames[] = {"January",   "February", "March",    "April",
                                           "May",       "June",     "July",     "August",
                                           "September", "October",  "November", "December"};
  return kNames[month - 1];
}

// Parses the whole of `text` as a non-negative integer; false if anything else is there.
bool parse_uint(std::string_view text, int& out) {
  if (text.empty()) return false;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && text.front() != '-' &&
         text.front() != '+';
}

// Interpolates α or δ at 0 TT of three days (A.2 step 8): day-to-day differences above 2°
// are a wrap through 360°, brought back into [0, 1).
double interpolate_three(double before, double on, double after, double n) {
  double a = on - before;
  double b = after - on;
  if (std::abs(a) >= 2) a = wrap_unit(a);
  if (std::abs(b) >= 2) b = wrap_unit(b);
  return on + n * (a + b + (b - a) * n) / 2;
}

}  // namespace

// ---- Calendar ----------------------------------------------------------------------------

bool is_leap_year(int year) { return (year % 4 == 0 && year % 100 != 0) || year % 400 == 0; }

int days_in_month(int year, int month) {
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  CA_CHECK(month >= 1 && month <= 12);
  return month == 2 && is_leap_year(year) ? 29 : kDays[month - 1];
}

int day_of_year(const LocalDate& date) {
  int n = date.day;
  for (int m = 1; m < date.month; ++m) n += days_in_month(date.year, m);
  return n;
}

LocalDate parse_date(const std::string& text) {
  const std::string where = "date \"" + text + "\": ";
  LocalDate d;
  if (text.size() != 10 || text[4] != '-' || text[7] != '-' ||
      !parse_uint(std::string_view(text).substr(0, 4), d.year) ||
      !parse_uint(std::string_view(text).substr(5, 2), d.month) ||
      !parse_uint(std::string_view(text).substr(8, 2), d.day)) {
    throw InputError(where + "expected YYYY-MM-DD");
  }
  if (d.month < 1 || d.month > 12) {
    throw InputError(where + "month " + std::to_string(d.month) + " is outside 1..12");
  }
  const int last = days_in_month(d.year, d.month);
  if (d.day < 1 || d.day > last) {
    throw InputError(where + "day " + std::to_string(d.day) + " is outside 1.." +
                     std::to_string(last) + " for " + month_name(d.month) + " " +
                     std::to_string(d.year));
  }
  return d;
}

LocalTime parse_time(const std::string& text) {
  const std::string where = "time \"" + text + "\": ";
  const std::string_view s(text);
  LocalTime t;
  const bool shape = (s.size() == 5 || (s.size() >= 8 && s[5] == ':')) && s[2] == ':';
  if (!shape || !parse_uint(s.substr(0, 2), t.hour) || !parse_uint(s.substr(3, 2), t.minute)) {
    throw InputError(where + "expected HH:MM or HH:MM:SS");
  }
  if (s.size() > 5) {
    const std::string_view sec = s.substr(6);
    const bool digits = sec.size() >= 2 && std::isdigit(static_cast<unsigned char>(sec[0])) &&
                        std::isdigit(static_cast<unsigned char>(sec[1])) &&
                        (sec.size() == 2 || (sec[2] == '.' && sec.size() > 3));
    auto [end, ec] = std::from_chars(sec.data(), sec.data() + sec.size(), t.second);
    if (!digits || ec != std::errc() || end != sec.data() + sec.size()) {
      throw InputError(where + "expected HH:MM or HH:MM:SS");
    }
  }
  if (t.hour > 23) throw InputError(where + "hour " + std::to_string(t.hour) + " is outside 0..23");
  if (t.minute > 59) {
    throw InputError(where + "minute " + std::to_string(t.minute) + " is outside 0..59");
  }
  if (t.second >= 60) throw InputError(where + "second must be below 60");
  return t;
}

std::string format_time_of_day(double local_hours) {
  long s = std::lround(local_hours * 3600);
  s = ((s % 86400) + 86400) % 86400;
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return buf;
}

// ---- Observer ----------------------------------------------------------------------------

double standard_pressure_mbar(double elevation_m) {
  const double base = 1 - 2.25577e-5 * elevation_m;
  return base > 0 ? 1013.25 * std::pow(base, 5.25588) : 0.0;
}

SolarObserver solar_observer(const Site& site) {
  SolarObserver o;
  o.latitude_deg = site.latitude;
  o.longitude_deg = site.longitude;
  o.timezone_h = site.timezone;
  o.elevation_m = site.elevation;
  o.pressure_mbar = standard_pressure_mbar(site.elevation);
  return o;
}

// ---- Position ----------------------------------------------------------------------------

Vec3 SolarPosition::direction() const {
  const double a = rad(altitude_deg), z = rad(azimuth_deg);
  return {std::cos(a) * std::sin(z), std::cos(a) * std::cos(z), std::sin(a)};
}

SolarPosition solar_position(const SolarObserver& observer, const LocalDate& date,
                             double local_hours) {
  check_observer(observer);
  check_date(date);
  if (!std::isfinite(local_hours)) throw InputError("time of day is not a number");
  const double ut_day = date.day + (local_hours - observer.timezone_h) / 24;
  const double jd = julian_day(date.year, date.month, ut_day);
  return topocentric(geocentric(jd, observer.delta_t_s), observer);
}

SolarPosition solar_position(const SolarObserver& observer, const LocalDate& date,
                             const LocalTime& time) {
  check_range("hour", time.hour, 0, 23);
  check_range("minute", time.minute, 0, 59);
  if (!(time.second >= 0 && time.second < 60)) throw InputError("second must be in [0, 60)");
  return solar_position(observer, date, time.hours());
}

SolarPosition solar_position(const Site& site, const LocalDate& date, const LocalTime& time) {
  return solar_position(solar_observer(site), date, time);
}

// ---- Rise, transit, set ------------------------------------------------------------------

const char* to_string(DayKind kind) {
  switch (kind) {
    case DayKind::Normal:
      return "normal";
    case DayKind::PolarDay:
      return "polar day";
    case DayKind::PolarNight:
      return "polar night";
  }
  return "?";
}

namespace {

// SPA appendix A.2 around a reference instant `jd_ref` (UT for the sidereal time, TT for α
// and δ). The three events are found as fractions m of the day from jd_ref: the paper takes
// jd_ref = 0 UT and wraps every m into [0, 1); the local variant takes jd_ref = local
// midnight, wraps only the transit and keeps rise and set on either side of it.
enum class DayConvention { LocalDay, SpaUtcDay };

SunTimes rise_transit_set(const SolarObserver& observer, const LocalDate& date,
                          DayConvention convention) {
  check_observer(observer);
  check_date(date);
  const bool spa = convention == DayConvention::SpaUtcDay;
  const double jd_ref =
      julian_day(date.year, date.month, date.day) - (spa ? 0.0 : observer.timezone_h / 24);
  const double nu = geocentric(jd_ref, 0).sidereal_time_deg;
  const std::array<Geocentric, 3> g = {geocentric(jd_ref - 1, 0), geocentric(jd_ref, 0),
                                       geocentric(jd_ref + 1, 0)};
  const double sigma = observer.longitude_deg;
  const double phi = rad(observer.latitude_deg);
  const double h0 = rad(kRiseSetAltitudeDeg);

  const double m0 = wrap_unit((g[1].right_ascension_deg - sigma - nu) / 360);
  const double cos_h0 = (std::sin(h0) - std::sin(phi) * std::sin(rad(g[1].declination_deg))) /
                        (std::cos(phi) * std::cos(rad(g[1].declination_deg)));

  SunTimes out;
  std::array<double, 3> m = {m0, m0, m0};
  const bool rises = std::abs(cos_h0) <= 1;
  if (!rises) out.kind = cos_h0 > 1 ? DayKind::PolarNight : DayKind::PolarDay;
  if (rises) {
    const double half_day = deg(std::acos(cos_h0)) / 360;
    m[1] = m0 - half_day;
    m[2] = m0 + half_day;
    if (spa) {
      m[1] = wrap_unit(m[1]);
      m[2] = wrap_unit(m[2]);
    }
  }

  std::array<double, 3> h_p{}, alt{}, dec{};
  for (int i = 0; i < 3; ++i) {
    const double nu_i = nu + 360.985647 * m[i];
    const double n = m[i] + observer.delta_t_s / 86400;
    const double alpha = interpolate_three(g[0].right_ascension_deg, g[1].right_ascension_deg,
                                           g[2].right_ascension_deg, n);
    dec[i] =
        rad(interpolate_three(g[0].declination_deg, g[1].declination_deg, g[2].declination_deg, n));
    h_p[i] = rad(wrap_180(nu_i + sigma - alpha));
    alt[i] = std::asin(std::sin(phi) * std::sin(dec[i]) +
                       std::cos(phi) * std::cos(dec[i]) * std::cos(h_p[i]));
  }
  // Fraction of the reference day to local clock hours.
  auto local_hours = [&](double fraction) {
    return spa ? 24 * wrap_unit(fraction + observer.timezone_h / 24) : 24 * fraction;
  };
  out.transit_h = local_hours(m[0] - deg(h_p[0]) / 360);
  if (rises) {
    auto event = [&](int i) {
      const double correction =
          deg(alt[i] - h0) / (360 * std::cos(dec[i]) * std::cos(phi) * std::sin(h_p[i]));
      return local_hours(m[i] + correction);
    };
    out.sunrise_h = event(1);
    out.sunset_h = event(2);
  }
  return out;
}

}  // namespace

SunTimes sun_times(const SolarObserver& observer, const LocalDate& date) {
  return rise_transit_set(observer, date, DayConvention::LocalDay);
}

SunTimes sun_times_spa_utc_day(const SolarObserver& observer, const LocalDate& date) {
  return rise_transit_set(observer, date, DayConvention::SpaUtcDay);
}

// ---- Path --------------------------------------------------------------------------------

std::vector<SunPathPoint> sun_path(const SolarObserver& observer, const LocalDate& date,
                                   double step_minutes) {
  if (!(step_minutes > 0 && step_minutes <= 1440)) {
    throw InputError("sun path step " + std::to_string(step_minutes) + " min is outside (0, 1440]");
  }
  const SunTimes times = sun_times(observer, date);
  if (times.kind == DayKind::PolarNight) return {};
  double begin = 0, end = 24;
  if (times.kind == DayKind::Normal) {
    begin = *times.sunrise_h;
    end = *times.sunset_h;
  }
  const double step_h = step_minutes / 60;
  std::vector<SunPathPoint> path;
  auto add = [&](double t) { path.push_back({t, solar_position(observer, date, t)}); };
  add(begin);
  // Grid times strictly inside (begin, end), with a margin so no point duplicates an end.
  const double margin = 1e-6;
  for (double k = std::floor(begin / step_h + margin) + 1; k * step_h < end - margin; k += 1) {
    add(k * step_h);
  }
  add(end);
  return path;
}

// ---- Light -------------------------------------------------------------------------------

namespace {

// Kasten & Young (1989) relative optical air mass for the apparent altitude (degrees > 0).
double relative_air_mass(double altitude_deg) {
  return 1 / (std::sin(rad(altitude_deg)) + 0.50572 * std::pow(altitude_deg + 6.07995, -1.6364));
}

// Navvab et al. (1984): mean luminous extinction coefficient of the clean dry atmosphere.
double luminous_extinction(double air_mass) { return 1 / (9.9 + 0.043 * air_mass); }

void check_light_inputs(double turbidity, double pressure_mbar) {
  check_range("luminous turbidity", turbidity, 1, 20);
  check_range("pressure (mbar)", pressure_mbar, 0, 5000);
}

}  // namespace

double earth_orbit_factor(int day) {
  constexpr double kEccentricity = 0.0167;
  return 1 + 2 * kEccentricity * std::cos(2 * kPi * (day - 3) / 365.25);
}

double sun_normal_illuminance_lx(double apparent_altitude_deg, double turbidity, double earth_orbit,
                                 double pressure_mbar) {
  check_light_inputs(turbidity, pressure_mbar);
  if (!(apparent_altitude_deg > 0)) return 0;
  const double m =
      relative_air_mass(std::min(apparent_altitude_deg, 90.0)) * pressure_mbar / 1013.25;
  return kSolarIlluminanceConstantLx * earth_orbit *
         std::exp(-luminous_extinction(m) * turbidity * m);
}

double sun_normal_illuminance_lx(const SolarPosition& position, const SolarObserver& observer,
                                 double turbidity) {
  const double r = position.earth_sun_distance_au;
  return sun_normal_illuminance_lx(position.altitude_deg, turbidity, 1 / (r * r),
                                   observer.pressure_mbar);
}

double sun_cct_k(double apparent_altitude_deg, double turbidity, double pressure_mbar) {
  check_light_inputs(turbidity, pressure_mbar);
  constexpr double kExtraterrestrialK = 5800;
  constexpr double kLambda0 = 555e-9;  // m
  constexpr double kC2 = 1.4388e-2;    // m·K
  constexpr double kRayleighExponent = 4;
  constexpr double kAerosolExponent = 1.3;
  const double altitude = std::clamp(apparent_altitude_deg, 0.0, 90.0);
  const double m = relative_air_mass(altitude) * pressure_mbar / 1013.25;
  const double av = luminous_extinction(m);
  const double slope = kRayleighExponent * av + kAerosolExponent * av * (turbidity - 1);
  const double inv_t = 1 / kExtraterrestrialK + m * kLambda0 / kC2 * slope;
  return std::max(1 / inv_t, 1000.0);
}

}  // namespace ca
