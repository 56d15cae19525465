#include "common/light/cie_sky.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "common/base/error.h"

namespace ca {

namespace {

// CIE S 011/E:2003 Table 1 (also Darula & Kittler, eSim 2002), double-checked against two
// independent public transcriptions.
constexpr std::array<CieSkyType, 15> kTypes = {{
    {1, 4.0, -0.70, 0, -1.0, 0.00,
     "CIE standard overcast sky, steep luminance gradation towards zenith, azimuthal uniformity"},
    {2, 4.0, -0.70, 2, -1.5, 0.15,
     "Overcast, with steep luminance gradation and slight brightening towards the sun"},
    {3, 1.1, -0.80, 0, -1.0, 0.00, "Overcast, moderately graded with azimuthal uniformity"},
    {4, 1.1, -0.80, 2, -1.5, 0.15,
     "Overcast, moderately graded and slight brightening towards the sun"},
    {5, 0.0, -1.00, 0, -1.0, 0.00, "Sky of uniform luminance"},
    {6, 0.0, -1.00, 2, -1.5, 0.15,
     "Partly cloudy sky, no gradation towards zenith, slight brightening towards the sun"},
    {7, 0.0, -1.00, 5, -2.5, 0.30,
     "Partly cloudy sky, no gradation towards zenith, brighter circumsolar region"},
    {8, 0.0, -1.00, 10, -3.0, 0.45,
     "Partly cloudy sky, no gradation towards zenith, distinct solar corona"},
    {9, -1.0, -0.55, 2, -1.5, 0.15, "Partly cloudy, with the obscured sun"},
    {10, -1.0, -0.55, 5, -2.5, 0.30, "Partly cloudy, with brighter circumsolar region"},
    {11, -1.0, -0.55, 10, -3.0, 0.45, "White-blue sky with distinct solar corona"},
    {12, -1.0, -0.32, 10, -3.0, 0.45, "CIE standard clear sky, low luminance turbidity"},
    {13, -1.0, -0.32, 16, -3.0, 0.30, "CIE standard clear sky, polluted atmosphere"},
    {14, -1.0, -0.15, 16, -3.0, 0.30, "Cloudless turbid sky with broad solar corona"},
    {15, -1.0, -0.15, 24, -2.8, 0.15, "White-blue turbid sky with broad solar corona"},
}};

// ---- Adaptive Gauss–Kronrod (7-point Gauss, 15-point Kronrod) ------------------------

constexpr std::array<double, 8> kKronrodNodes = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr std::array<double, 8> kKronrodWeights = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
// The Gauss points are the Kronrod nodes 1, 3, 5 and the centre.
constexpr std::array<double, 4> kGaussWeights = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

struct Piece {
  double a = 0, b = 0, value = 0, error = 0;
  bool operator<(const Piece& o) const { return error < o.error; }
};

template <class F>
Piece gauss_kronrod(const F& f, double a, double b) {
  const double mid = 0.5 * (a + b);
  const double half = 0.5 * (b - a);
  const double centre = f(mid);
  double kronrod = kKronrodWeights[7] * centre;
  double gauss = kGaussWeights[3] * centre;
  for (int i = 0; i < 7; ++i) {
    const double x = half * kKronrodNodes[i];
    const double pair = f(mid - x) + f(mid + x);
    kronrod += kKronrodWeights[i] * pair;
    if (i % 2 == 1) gauss += kGaussWeights[i / 2] * pair;
  }
  return {a, b, kronrod * half, std::abs((kronrod - gauss) * half)};
}

// Globally adaptive: always bisect the piece with the largest error estimate, until the
// estimate is below max(abs_tol, rel_tol·|I|). |K15 − G7| overestimates the K15 error by
// orders of magnitude on smooth pieces, so the result is far better than the tolerance.
template <class F>
double integrate(const F& f, double a, double b, double rel_tol, double abs_tol) {
  constexpr std::size_t kMaxPieces = 1000;
  if (!(b > a)) return 0;
  std::vector<Piece> heap = {gauss_kronrod(f, a, b)};
  double value = heap[0].value, error = heap[0].error;
  auto resum = [&] {
    value = 0;
    error = 0;
    for (const Piece& p : heap) {
      value += p.value;
      error += p.error;
    }
  };
  auto done = [&] { return error <= std::max(abs_tol, rel_tol * std::abs(value)); };
  while (heap.size() < kMaxPieces) {
    if (done()) {
      resum();  // the running sums may have drifted: confirm
      if (done()) break;
    }
    std::pop_heap(heap.begin(), heap.end());
    const Piece worst = heap.back();
    heap.pop_back();
    const double mid = 0.5 * (worst.a + worst.b);
    if (!(mid > worst.a && mid < worst.b)) {  // no room left to split: take it as it is
      heap.push_back({worst.a, worst.b, worst.value, 0});
      std::push_heap(heap.begin(), heap.end());
      error -= worst.error;
      continue;
    }
    const Piece left = gauss_kronrod(f, worst.a, mid), right = gauss_kronrod(f, mid, worst.b);
    for (const Piece& p : {left, right}) {
      heap.push_back(p);
      std::push_heap(heap.begin(), heap.end());
    }
    value += left.value + right.value - worst.value;
    error += left.error + right.error - worst.error;
  }
  resum();
  return value;
}

// The part [lo, hi] of χ ∈ [0, π] where α·cos χ + β·sin χ ≥ 0: a half great circle leaves
// a hemisphere at most once.
struct Arc {
  double lo = 0, hi = 0;
};
Arc positive_arc(double alpha, double beta) {
  if (alpha >= 0) return {0, std::atan2(alpha, -beta)};
  return {std::atan2(-alpha, beta), kPi};
}

// Adds to `breaks` the angles ψ in [0, 2π) of t(ψ) = u cos ψ + v sin ψ pointing towards
// `target` projected on the plane of u and v, and away from it.
void add_break_towards(const Vec3& target, const Vec3& u, const Vec3& v,
                       std::vector<double>& breaks) {
  const double x = glm::dot(target, u), y = glm::dot(target, v);
  if (std::hypot(x, y) < 1e-14) return;
  const double psi = std::atan2(y, x);
  for (double p : {psi, psi + kPi}) breaks.push_back(std::fmod(p + 4 * kPi, 2 * kPi));
}

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool parse_double(std::string_view text, double& out) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(out);
}

}  // namespace

double CieSkyType::gradation(double cos_zenith) const {
  // b < 0 for every type, so exp(b / cos Z) → 0 as cos Z → 0+: φ(90°) = 1 exactly.
  if (cos_zenith <= 0) return 1;
  return 1 + a * std::exp(b / cos_zenith);
}

double CieSkyType::indicatrix(double chi) const {
  const double cos_chi = std::cos(chi);
  return 1 + c * (std::exp(d * chi) - std::exp(d * kPi / 2)) + e * cos_chi * cos_chi;
}

std::span<const CieSkyType> cie_sky_types() { return kTypes; }

const CieSkyType& cie_sky_type(int number) {
  if (number < 1 || number > 15)
    throw InputError("CIE sky type " + std::to_string(number) + " is not one of 1..15");
  return kTypes[static_cast<std::size_t>(number - 1)];
}

Vec3 direction_from_altitude_azimuth(double altitude_deg, double azimuth_deg) {
  const double h = altitude_deg * kDegree, az = azimuth_deg * kDegree;
  return {std::sin(az) * std::cos(h), std::cos(az) * std::cos(h), std::sin(h)};
}

AltitudeAzimuth altitude_azimuth(const Vec3& direction) {
  const double horizontal = std::hypot(direction.x, direction.y);
  AltitudeAzimuth aa;
  aa.altitude_deg = std::atan2(direction.z, horizontal) / kDegree;
  if (horizontal > 0) {
    aa.azimuth_deg = std::atan2(direction.x, direction.y) / kDegree;
    if (aa.azimuth_deg < 0) aa.azimuth_deg += 360;
    if (aa.azimuth_deg >= 360) aa.azimuth_deg -= 360;
  }
  return aa;
}

AltitudeAzimuth parse_altitude_azimuth(std::string_view text, std::string_view what) {
  const std::string where = std::string(what) + ": \"" + std::string(text) + "\"";
  const std::size_t comma = text.find(',');
  AltitudeAzimuth aa;
  if (comma == std::string_view::npos || text.find(',', comma + 1) != std::string_view::npos ||
      !parse_double(text.substr(0, comma), aa.altitude_deg) ||
      !parse_double(text.substr(comma + 1), aa.azimuth_deg))
    throw InputError(where + " is not ALT,AZ (two numbers in degrees, e.g. 30,180)");
  if (aa.altitude_deg < -90 || aa.altitude_deg > 90)
    throw InputError(where + ": altitude " + format_number(aa.altitude_deg) +
                     " is outside [-90, 90] degrees");
  return aa;
}

CieSky::CieSky(int type, const Vec3& sun_direction, const SkyScale& scale, const Rgb& tint)
    : type_(&cie_sky_type(type)) {
  const double length = glm::length(sun_direction);
  CA_CHECK(length > 0 && std::isfinite(length));
  sun_ = sun_direction / length;

  if (!(std::isfinite(scale.value) && scale.value > 0))
    throw InputError(std::string(scale.kind == SkyScale::Kind::kZenithLuminance
                                     ? "zenith luminance "
                                     : "diffuse horizontal illuminance ") +
                     format_number(scale.value) + " must be a positive number");
  const double y = tint.luminance();
  if (!(y > 0 && std::isfinite(y)) || tint.r < 0 || tint.g < 0 || tint.b < 0)
    throw InputError("sky colour must have no negative channel and a positive luminance");
  tint_ = tint / y;

  // Z_s exactly as relative_luminance() computes χ towards the zenith, so that L/L_z is 1
  // there to the last bit.
  const double sun_zenith = std::atan2(glm::length(glm::cross(Vec3(0, 0, 1), sun_)), sun_.z);
  exp_d_half_pi_ = std::exp(type_->d * kPi / 2);
  normalisation_ = 1;
  normalisation_ = 1 / relative(1, sun_zenith, sun_.z);

  zenith_luminance_ = 1;  // plane_illuminance() scales by L_z: integrate for L_z = 1 first
  horizontal_ratio_ = plane_illuminance(Vec3(0, 0, 1));
  CA_CHECK(horizontal_ratio_ > 0 && std::isfinite(horizontal_ratio_));
  zenith_luminance_ = scale.kind == SkyScale::Kind::kZenithLuminance
                          ? scale.value
                          : scale.value / horizontal_ratio_;
}

double CieSky::relative(double cos_zenith, double chi, double cos_chi) const {
  const CieSkyType& t = *type_;
  const double f = 1 + t.c * (std::exp(t.d * chi) - exp_d_half_pi_) + t.e * cos_chi * cos_chi;
  const double phi = t.a == 0 || cos_zenith <= 0 ? 1 : 1 + t.a * std::exp(t.b / cos_zenith);
  return f * phi * normalisation_;
}

double CieSky::relative_luminance(double cos_zenith, double chi) const {
  return relative(cos_zenith, chi, std::cos(chi));
}

double CieSky::relative_luminance(const Vec3& direction) const {
  const double length = glm::length(direction);
  CA_CHECK(length > 0);
  const Vec3 w = direction / length;
  // atan2(|w × s|, w·s) is the law of cosines' angle without acos's loss of precision
  // next to the sun.
  const double cos_chi = glm::dot(w, sun_);
  const double chi = std::atan2(glm::length(glm::cross(w, sun_)), cos_chi);
  return relative(w.z, chi, cos_chi);
}

// ∫ L (n·ω) dω over {ω_z > 0, n·ω > 0}, in spherical coordinates (χ, ψ) around the sun:
// ω = s cos χ + t(ψ) sin χ, t = u cos ψ + v sin ψ, dω = sin χ dχ dψ. The indicatrix's kinks
// at the sun and opposite it are the poles χ = 0 and π, where the integrand is smooth in
// (χ, ψ). For each ψ the visible part of the half great circle is one χ interval; the ψ
// integral is split where that interval can jump or kink, so every piece is smooth.
double CieSky::plane_illuminance(const Vec3& normal) const {
  CA_CHECK(glm::length(normal) > 0);
  const Vec3 n = glm::normalize(normal);
  const Vec3 up(0, 0, 1);
  const double sin_zs = std::hypot(sun_.x, sun_.y);
  // u: the tangent at the sun towards the zenith (v horizontal), so t_z = sin Z_s·cos ψ and
  // the sun-on-horizon jumps sit at ψ = ±π/2.
  const Vec3 h = sin_zs > 1e-12 ? Vec3(sun_.x / sin_zs, sun_.y / sin_zs, 0) : Vec3(0, 1, 0);
  const Vec3 u =
      glm::normalize(sin_zs > 1e-12 ? -sun_.z * h + sin_zs * up : h - glm::dot(h, sun_) * sun_);
  const Vec3 v = glm::cross(sun_, u);

  // Mirror symmetry about the sun's vertical plane (ψ → −ψ keeps χ, ω_z and n·ω when n
  // lies in that plane, as the horizontal does): integrate half and double.
  const bool symmetric = std::abs(glm::dot(n, v)) < 1e-15;
  const double psi_end = symmetric ? kPi : 2 * kPi;
  std::vector<double> breaks = {0, kPi / 2, kPi, 3 * kPi / 2};
  add_break_towards(glm::cross(n, sun_), u, v, breaks);   // where n·t = 0
  add_break_towards(glm::cross(up, sun_), u, v, breaks);  // where t_z = 0
  add_break_towards(glm::cross(up, n), u, v, breaks);     // through the horizon/plane corners
  breaks.push_back(psi_end);
  std::sort(breaks.begin(), breaks.end());

  // Absolute tolerances from a bound on L/L_z (f peaks at the sun, φ at the zenith or the
  // horizon), so that pieces that hold (almost) nothing are not refined for ever.
  const double peak = type_->indicatrix(0) * std::max(type_->gradation(1), 1.0) * normalisation_;
  const double outer_tolerance = 1e-13 * kPi * peak;
  const double inner_tolerance = 1e-2 * outer_tolerance / (2 * kPi);

  const double n_s = glm::dot(n, sun_), up_s = sun_.z;
  auto along_circle = [&](double psi) {
    const Vec3 t = u * std::cos(psi) + v * std::sin(psi);
    const Arc sky = positive_arc(up_s, t.z);
    const Arc front = positive_arc(n_s, glm::dot(n, t));
    const double lo = std::max(sky.lo, front.lo), hi = std::min(sky.hi, front.hi);
    auto integrand = [&](double chi) {
      const double cos_chi = std::cos(chi), sin_chi = std::sin(chi);
      const Vec3 w = sun_ * cos_chi + t * sin_chi;
      return relative(w.z, chi, cos_chi) * std::max(0.0, glm::dot(n, w)) * sin_chi;
    };
    return integrate(integrand, lo, hi, 1e-13, inner_tolerance);
  };
  double total = 0;
  for (std::size_t i = 0; i + 1 < breaks.size() && breaks[i + 1] <= psi_end; ++i)
    if (breaks[i + 1] - breaks[i] > 1e-15)
      total += integrate(along_circle, breaks[i], breaks[i + 1], 1e-12, outer_tolerance);
  if (symmetric) total *= 2;
  return zenith_luminance_ * total;
}

}  // namespace ca
