#include "common/colour/colour.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace ca {
namespace {

// --- sRGB <-> XYZ matrices, derived from the primaries and the white point ---

struct Mat3 {
  std::array<std::array<double, 3>, 3> m{};

  constexpr Xyz apply(double a, double b, double c) const {
    return {m[0][0] * a + m[0][1] * b + m[0][2] * c, m[1][0] * a + m[1][1] * b + m[1][2] * c,
            m[2][0] * a + m[2][1] * b + m[2][2] * c};
  }
};

constexpr double det(const Mat3& a) {
  const auto& m = a.m;
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

constexpr Mat3 inverse(const Mat3& a) {
  const auto& m = a.m;
  const double d = det(a);
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      // Cofactor of (j, i): the transpose of the cofactor matrix, over the determinant.
      const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
      r.m[i][j] = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / d;
    }
  }
  return r;
}

// Columns are the XYZ of the primaries, each scaled so that R + G + B = white.
constexpr Mat3 rgb_to_xyz_from_primaries(Chromaticity r, Chromaticity g, Chromaticity b,
                                         Xyz white) {
  Mat3 p;
  const std::array<Chromaticity, 3> prim{r, g, b};
  for (int c = 0; c < 3; ++c) {
    p.m[0][c] = prim[c].x / prim[c].y;
    p.m[1][c] = 1.0;
    p.m[2][c] = (1.0 - prim[c].x - prim[c].y) / prim[c].y;
  }
  const Mat3 inv = inverse(p);
  const Xyz s = inv.apply(white.x, white.y, white.z);
  const std::array<double, 3> scale{s.x, s.y, s.z};
  for (int row = 0; row < 3; ++row) {
    for (int c = 0; c < 3; ++c) p.m[row][c] *= scale[c];
  }
  return p;
}

constexpr Mat3 kRgbToXyz =
    rgb_to_xyz_from_primaries({0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}, kD65White);
constexpr Mat3 kXyzToRgb = inverse(kRgbToXyz);

// --- CIELab ---

constexpr double kLabEpsilon = 216.0 / 24389.0;
constexpr double kLabKappa = 24389.0 / 27.0;

double lab_f(double t) { return t > kLabEpsilon ? std::cbrt(t) : (kLabKappa * t + 16.0) / 116.0; }

double lab_f_inverse(double f) {
  const double f3 = f * f * f;
  return f3 > kLabEpsilon ? f3 : (116.0 * f - 16.0) / kLabKappa;
}

// --- Hex ---

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

[[noreturn]] void throw_input(const FileLoc& loc, const std::string& message) {
  if (loc.file.empty()) throw InputError(message);
  throw InputError(loc, message);
}

std::uint8_t to_byte(double linear) {
  const double v = std::round(std::clamp(srgb_encode(linear), 0.0, 1.0) * 255.0);
  return static_cast<std::uint8_t>(v);
}

// --- Colour temperature ---

// The second radiation constant, m K, on the ITS-90 scale used by CIE 15.
constexpr double kC2 = 1.4388e-2;

// CIE 1931 2-degree colour-matching functions x̄, ȳ, z̄ at 5 nm from 360 to 830 nm (the
// CIE's tabulated values).
constexpr double kCmfFirstNm = 360.0;
constexpr double kCmfStepNm = 5.0;
constexpr std::array<std::array<double, 3>, 95> kCie1931Cmf{{
    {0.0001299, 3.917e-6, 0.0006061},  // 360
    {0.0002321, 6.965e-6, 0.001086},
    {0.0004149, 1.239e-5, 0.001946},  // 370
    {0.0007416, 2.202e-5, 0.003486},
    {0.001368, 3.9e-5, 0.006450001},  // 380
    {0.002236, 6.4e-5, 0.01054999},
    {0.004243, 0.00012, 0.02005001},  // 390
    {0.00765, 0.000217, 0.03621},
    {0.01431, 0.000396, 0.06785001},  // 400
    {0.02319, 0.00064, 0.1102},
    {0.04351, 0.00121, 0.2074},  // 410
    {0.07763, 0.00218, 0.3713},
    {0.13438, 0.004, 0.6456},  // 420
    {0.21477, 0.0073, 1.0390501},
    {0.2839, 0.0116, 1.3856},  // 430
    {0.3285, 0.01684, 1.62296},
    {0.34828, 0.023, 1.74706},  // 440
    {0.34806, 0.0298, 1.7826},
    {0.3362, 0.038, 1.77211},  // 450
    {0.3187, 0.048, 1.7441},
    {0.2908, 0.06, 1.6692},  // 460
    {0.2511, 0.0739, 1.5281},
    {0.19536, 0.09098, 1.28764},  // 470
    {0.1421, 0.1126, 1.0419},
    {0.09564, 0.13902, 0.8129501},  // 480
    {0.05795001, 0.1693, 0.6162},
    {0.03201, 0.20802, 0.46518},  // 490
    {0.0147, 0.2586, 0.3533},
    {0.0049, 0.323, 0.272},  // 500
    {0.0024, 0.4073, 0.2123},
    {0.0093, 0.503, 0.1582},  // 510
    {0.0291, 0.6082, 0.1117},
    {0.06327, 0.71, 0.07824999},  // 520
    {0.1096, 0.7932, 0.05725001},
    {0.1655, 0.862, 0.04216},  // 530
    {0.2257499, 0.9148501, 0.02984},
    {0.2904, 0.954, 0.0203},  // 540
    {0.3597, 0.9803, 0.0134},
    {0.4334499, 0.9949501, 0.008749999},  // 550
    {0.5120501, 1.0, 0.005749999},
    {0.5945, 0.995, 0.0039},  // 560
    {0.6784, 0.9786, 0.002749999},
    {0.7621, 0.952, 0.0021},  // 570
    {0.8425, 0.9154, 0.0018},
    {0.9163, 0.87, 0.001650001},  // 580
    {0.9786, 0.8163, 0.0014},
    {1.0263, 0.757, 0.0011},  // 590
    {1.0567, 0.6949, 0.001},
    {1.0622, 0.631, 0.0008},  // 600
    {1.0456, 0.5668, 0.0006},
    {1.0026, 0.503, 0.00034},  // 610
    {0.9384, 0.4412, 0.00024},
    {0.8544499, 0.381, 0.00019},  // 620
    {0.7514, 0.321, 0.0001},
    {0.6424, 0.265, 4.999999e-5},  // 630
    {0.5419, 0.217, 3e-5},
    {0.4479, 0.175, 2e-5},  // 640
    {0.3608, 0.1382, 1e-5},
    {0.2835, 0.107, 0.0},  // 650
    {0.2187, 0.0816, 0.0},
    {0.1649, 0.061, 0.0},  // 660
    {0.1212, 0.04458, 0.0},
    {0.0874, 0.032, 0.0},  // 670
    {0.0636, 0.0232, 0.0},
    {0.04677, 0.017, 0.0},  // 680
    {0.0329, 0.01192, 0.0},
    {0.0227, 0.00821, 0.0},  // 690
    {0.01584, 0.005723, 0.0},
    {0.01135916, 0.004102, 0.0},  // 700
    {0.008110916, 0.002929, 0.0},
    {0.005790346, 0.002091, 0.0},  // 710
    {0.004109457, 0.001484, 0.0},
    {0.002899327, 0.001047, 0.0},  // 720
    {0.00204919, 0.00074, 0.0},
    {0.001439971, 0.00052, 0.0},  // 730
    {0.0009999493, 0.0003611, 0.0},
    {0.0006900786, 0.0002492, 0.0},  // 740
    {0.0004760213, 0.0001719, 0.0},
    {0.0003323011, 0.00012, 0.0},  // 750
    {0.0002348261, 8.48e-5, 0.0},
    {0.0001661505, 6e-5, 0.0},  // 760
    {0.000117413, 4.24e-5, 0.0},
    {8.307527e-5, 3e-5, 0.0},  // 770
    {5.870652e-5, 2.12e-5, 0.0},
    {4.150994e-5, 1.499e-5, 0.0},  // 780
    {2.935326e-5, 1.06e-5, 0.0},
    {2.067383e-5, 7.4657e-6, 0.0},  // 790
    {1.455977e-5, 5.2578e-6, 0.0},
    {1.025398e-5, 3.7029e-6, 0.0},  // 800
    {7.221456e-6, 2.6078e-6, 0.0},
    {5.085868e-6, 1.8366e-6, 0.0},  // 810
    {3.581652e-6, 1.2934e-6, 0.0},
    {2.522525e-6, 9.1093e-7, 0.0},  // 820
    {1.776509e-6, 6.4153e-7, 0.0},
    {1.251141e-6, 4.5181e-7, 0.0},  // 830
}};

void check_range(double cct, double lo, double hi, const char* what) {
  if (!(cct >= lo && cct <= hi)) {
    throw InputError(std::string(what) + ": colour temperature " + std::to_string(cct) +
                     " K is outside " + std::to_string(static_cast<int>(lo)) + "-" +
                     std::to_string(static_cast<int>(hi)) + " K");
  }
}

// --- CIEDE2000 helpers ---

double degrees(double radians) { return radians / kDegree; }
double radians(double deg) { return deg * kDegree; }

// Hue angle in [0, 360); 0 for a neutral colour, where atan2 is undefined.
double hue_degrees(double b, double a_prime) {
  if (b == 0 && a_prime == 0) return 0;
  const double h = degrees(std::atan2(b, a_prime));
  return h < 0 ? h + 360.0 : h;
}

double pow7(double x) {
  const double x2 = x * x;
  return x2 * x2 * x2 * x;
}

}  // namespace

// --- sRGB transfer ---

double srgb_encode(double linear) {
  const double v = std::abs(linear);
  const double e = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return std::copysign(e, linear);
}

double srgb_decode(double encoded) {
  const double v = std::abs(encoded);
  const double l = v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  return std::copysign(l, encoded);
}

Rgb srgb_encode(const Rgb& linear) {
  return {srgb_encode(linear.r), srgb_encode(linear.g), srgb_encode(linear.b)};
}

Rgb srgb_decode(const Rgb& encoded) {
  return {srgb_decode(encoded.r), srgb_decode(encoded.g), srgb_decode(encoded.b)};
}

Rgb linear_from_srgb8(const Srgb8& c) {
  return srgb_decode(Rgb(c.r / 255.0, c.g / 255.0, c.b / 255.0));
}

Srgb8 srgb8_from_linear(const Rgb& linear) {
  return {to_byte(linear.r), to_byte(linear.g), to_byte(linear.b)};
}

Rgb parse_hex_colour(std::string_view text, const FileLoc& loc) {
  const std::string quoted = "colour \"" + std::string(text) + "\"";
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '#') digits.remove_prefix(1);
  if (digits.size() != 6) {
    throw_input(loc,
                quoted + ": expected 6 hex digits (#rrggbb), got " + std::to_string(digits.size()));
  }
  std::array<std::uint8_t, 3> bytes{};
  for (std::size_t i = 0; i < 6; ++i) {
    const int d = hex_digit(digits[i]);
    if (d < 0) {
      throw_input(loc, quoted + ": '" + std::string(1, digits[i]) + "' is not a hex digit");
    }
    bytes[i / 2] = static_cast<std::uint8_t>(bytes[i / 2] * 16 + d);
  }
  return linear_from_srgb8({bytes[0], bytes[1], bytes[2]});
}

std::string format_hex_colour(const Rgb& linear) {
  static constexpr char kDigits[] = "0123456789abcdef";
  const Srgb8 c = srgb8_from_linear(linear);
  std::string s = "#";
  for (std::uint8_t v : {c.r, c.g, c.b}) {
    s += kDigits[v >> 4];
    s += kDigits[v & 0xf];
  }
  return s;
}

// --- XYZ and Lab ---

Xyz linear_to_xyz(const Rgb& linear) { return kRgbToXyz.apply(linear.r, linear.g, linear.b); }

Rgb xyz_to_linear(const Xyz& xyz) {
  const Xyz v = kXyzToRgb.apply(xyz.x, xyz.y, xyz.z);
  return {v.x, v.y, v.z};
}

Chromaticity xyz_to_xy(const Xyz& xyz) {
  const double sum = xyz.x + xyz.y + xyz.z;
  CA_CHECK_GT(sum, 0.0);
  return {xyz.x / sum, xyz.y / sum};
}

Xyz xy_to_xyz(const Chromaticity& xy, double luminance_y) {
  CA_CHECK_GT(xy.y, 0.0);
  const double s = luminance_y / xy.y;
  return {xy.x * s, luminance_y, (1.0 - xy.x - xy.y) * s};
}

Lab xyz_to_lab(const Xyz& xyz, const Xyz& white) {
  const double fx = lab_f(xyz.x / white.x);
  const double fy = lab_f(xyz.y / white.y);
  const double fz = lab_f(xyz.z / white.z);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

Xyz lab_to_xyz(const Lab& lab, const Xyz& white) {
  const double fy = (lab.l + 16.0) / 116.0;
  const double fx = fy + lab.a / 500.0;
  const double fz = fy - lab.b / 200.0;
  // Y from L directly below the knee (L <= kappa*epsilon = 8), as CIE 15 does.
  const double yr = lab.l > kLabKappa * kLabEpsilon ? fy * fy * fy : lab.l / kLabKappa;
  return {lab_f_inverse(fx) * white.x, yr * white.y, lab_f_inverse(fz) * white.z};
}

Lab linear_to_lab(const Rgb& linear) { return xyz_to_lab(linear_to_xyz(linear)); }

Rgb lab_to_linear(const Lab& lab) { return xyz_to_linear(lab_to_xyz(lab)); }

bool in_unit_cube(const Rgb& c, double tolerance) {
  for (int i = 0; i < 3; ++i) {
    if (!(c[i] >= -tolerance && c[i] <= 1.0 + tolerance)) return false;
  }
  return true;
}

Rgb clamp_unit(const Rgb& c) {
  return {std::clamp(c.r, 0.0, 1.0), std::clamp(c.g, 0.0, 1.0), std::clamp(c.b, 0.0, 1.0)};
}

std::optional<Rgb> lab_to_reflectance(const Lab& lab, double tolerance) {
  const Rgb c = lab_to_linear(lab);
  if (!in_unit_cube(c, tolerance)) return std::nullopt;
  return clamp_unit(c);
}

// --- LRV ---

double lrv(const Rgb& reflectance) { return 100.0 * linear_to_xyz(reflectance).y; }

Rgb with_lrv(const Rgb& reflectance, double lrv_percent) {
  if (!(lrv_percent >= 0 && lrv_percent <= 100)) {
    throw InputError("LRV " + std::to_string(lrv_percent) + " is outside 0-100");
  }
  const double current = lrv(reflectance);
  if (current <= 0) return Rgb::gray(lrv_percent / 100.0);
  return reflectance * (lrv_percent / current);
}

// --- Colour temperature ---

Chromaticity daylight_locus_xy(double cct_kelvin) {
  check_range(cct_kelvin, 4000, 25000, "daylight locus");
  const double t = cct_kelvin, t2 = t * t, t3 = t2 * t;
  const double x = t <= 7000 ? -4.6070e9 / t3 + 2.9678e6 / t2 + 0.09911e3 / t + 0.244063
                             : -2.0064e9 / t3 + 1.9018e6 / t2 + 0.24748e3 / t + 0.237040;
  return {x, -3.000 * x * x + 2.870 * x - 0.275};
}

Chromaticity planckian_xy(double cct_kelvin) {
  check_range(cct_kelvin, 1000, 100000, "Planckian locus");
  // Relative spectral radiance: the first radiation constant cancels in the chromaticity.
  Xyz sum;
  for (std::size_t i = 0; i < kCie1931Cmf.size(); ++i) {
    const double lambda_m = (kCmfFirstNm + kCmfStepNm * static_cast<double>(i)) * 1e-9;
    const double l5 = std::pow(lambda_m * 1e6, 5);  // in µm^5, to keep the values near 1
    const double radiance = 1.0 / (l5 * std::expm1(kC2 / (lambda_m * cct_kelvin)));
    sum.x += radiance * kCie1931Cmf[i][0];
    sum.y += radiance * kCie1931Cmf[i][1];
    sum.z += radiance * kCie1931Cmf[i][2];
  }
  return xyz_to_xy(sum);
}

Chromaticity daylight_xy(double cct_kelvin) {
  check_range(cct_kelvin, 1000, 25000, "daylight");
  return cct_kelvin >= 4000 ? daylight_locus_xy(cct_kelvin) : planckian_xy(cct_kelvin);
}

Rgb chromaticity_to_linear(const Chromaticity& xy) { return xyz_to_linear(xy_to_xyz(xy, 1.0)); }

Rgb daylight_rgb(double cct_kelvin) { return chromaticity_to_linear(daylight_xy(cct_kelvin)); }

// --- CIEDE2000 ---

double ciede2000(const Lab& lab1, const Lab& lab2, const Ciede2000Weights& weights) {
  constexpr double k25To7 = 6103515625.0;  // 25^7
  const double c1 = std::hypot(lab1.a, lab1.b);
  const double c2 = std::hypot(lab2.a, lab2.b);
  const double c_mean7 = pow7(0.5 * (c1 + c2));
  const double g = 0.5 * (1.0 - std::sqrt(c_mean7 / (c_mean7 + k25To7)));
  const double a1p = (1.0 + g) * lab1.a;
  const double a2p = (1.0 + g) * lab2.a;
  const double c1p = std::hypot(a1p, lab1.b);
  const double c2p = std::hypot(a2p, lab2.b);
  const double h1p = hue_degrees(lab1.b, a1p);
  const double h2p = hue_degrees(lab2.b, a2p);
  const bool neutral = c1p * c2p == 0;

  double dhp = 0;
  if (!neutral) {
    dhp = h2p - h1p;
    if (dhp > 180) dhp -= 360;
    if (dhp < -180) dhp += 360;
  }
  const double dlp = lab2.l - lab1.l;
  const double dcp = c2p - c1p;
  const double dhp_big = 2.0 * std::sqrt(c1p * c2p) * std::sin(radians(dhp / 2.0));

  const double l_mean = 0.5 * (lab1.l + lab2.l);
  const double cp_mean = 0.5 * (c1p + c2p);
  double hp_mean = h1p + h2p;
  if (!neutral) {
    if (std::abs(h1p - h2p) <= 180) {
      hp_mean *= 0.5;
    } else {
      hp_mean = hp_mean < 360 ? 0.5 * (hp_mean + 360) : 0.5 * (hp_mean - 360);
    }
  }

  const double t =
      1.0 - 0.17 * std::cos(radians(hp_mean - 30)) + 0.24 * std::cos(radians(2 * hp_mean)) +
      0.32 * std::cos(radians(3 * hp_mean + 6)) - 0.20 * std::cos(radians(4 * hp_mean - 63));
  const double d_theta = 30.0 * std::exp(-std::pow((hp_mean - 275.0) / 25.0, 2));
  const double cp_mean7 = pow7(cp_mean);
  const double rc = 2.0 * std::sqrt(cp_mean7 / (cp_mean7 + k25To7));
  const double l50 = (l_mean - 50) * (l_mean - 50);
  const double sl = 1.0 + 0.015 * l50 / std::sqrt(20.0 + l50);
  const double sc = 1.0 + 0.045 * cp_mean;
  const double sh = 1.0 + 0.015 * cp_mean * t;
  const double rt = -std::sin(radians(2 * d_theta)) * rc;

  const double tl = dlp / (weights.kl * sl);
  const double tc = dcp / (weights.kc * sc);
  const double th = dhp_big / (weights.kh * sh);
  return std::sqrt(tl * tl + tc * tc + th * th + rt * tc * th);
}

double delta_e00(const Rgb& linear1, const Rgb& linear2) {
  return ciede2000(linear_to_lab(linear1), linear_to_lab(linear2));
}

// ---------------------------------------------------------------------------------------
// Chromatic adaptation (CAT16)
// ---------------------------------------------------------------------------------------

namespace {

// Li, Li, Wang, Zu, Luo, Cui, Melgosa, Brill & Pointer (2017), "Comprehensive color
// solutions: CAM16, CAT16, and CAM16-UCS", Color Res. Appl. 42(6), eq. (5).
constexpr double kM16[3][3] = {{0.401288, 0.650173, -0.051461},
                               {-0.250268, 1.204414, 0.045854},
                               {-0.002079, 0.048952, 0.953127}};

std::array<double, 3> to_cat16(const Xyz& c) {
  std::array<double, 3> r{};
  for (int i = 0; i < 3; ++i) r[i] = kM16[i][0] * c.x + kM16[i][1] * c.y + kM16[i][2] * c.z;
  return r;
}

Xyz from_cat16(const std::array<double, 3>& r) {
  // The inverse of M16 by cofactors, in double.
  const double(&m)[3][3] = kM16;
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  auto cof = [&](int i, int j) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    return m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1];
  };
  double out[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[i] += cof(j, i) / det * r[j];
  return {out[0], out[1], out[2]};
}

}  // namespace

double cat16_degree_of_adaptation(double adapting_luminance_cdm2, double surround_f) {
  const double d =
      surround_f * (1.0 - (1.0 / 3.6) * std::exp((-adapting_luminance_cdm2 - 42.0) / 92.0));
  return std::clamp(d, 0.0, 1.0);
}

Xyz cat16_adapt(const Xyz& xyz, const Xyz& source_white, const Xyz& target_white, double degree) {
  const std::array<double, 3> w = to_cat16(source_white), wr = to_cat16(target_white),
                              c = to_cat16(xyz);
  CA_CHECK(w[0] > 0 && w[1] > 0 && w[2] > 0);
  std::array<double, 3> adapted{};
  for (int i = 0; i < 3; ++i)
    adapted[i] =
        c[i] * (degree * (source_white.y * wr[i]) / (target_white.y * w[i]) + 1.0 - degree);
  return from_cat16(adapted);
}

}  // namespace ca
