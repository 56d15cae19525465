// Reference values for the CIE 171:2006 test cases that share nothing with the solver: the
// closed-form configuration factor of a polygon (Lambert), the integrating-sphere
// expression, and a CIE general sky written out here again from CIE S 011 Table 1 and
// integrated by adaptive Gauss–Legendre quadrature over the opening (not over dome nodes).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

#include "common/base/types.h"

namespace ca::validation {

// Configuration factor from a point with unit normal n to a planar polygon (corners in
// order), Lambert's contour integral: C = 1/(2π) Σ_k β_k n·(r_k × r_{k+1})/|r_k × r_{k+1}|,
// β_k the angle the edge subtends. The polygon is clipped to the half-space in front of the
// point first, so a polygon cut by the point's plane counts only its visible part.
inline double configuration_factor(const Vec3& p, const Vec3& n, const std::vector<Vec3>& polygon) {
  std::vector<Vec3> front;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Vec3& a = polygon[k];
    const Vec3& b = polygon[(k + 1) % polygon.size()];
    const double da = glm::dot(n, a - p), db = glm::dot(n, b - p);
    if (da >= 0) front.push_back(a);
    if ((da >= 0) != (db >= 0)) front.push_back(a + (b - a) * (da / (da - db)));
  }
  if (front.size() < 3) return 0;
  double sum = 0;
  for (std::size_t k = 0; k < front.size(); ++k) {
    const Vec3 r0 = front[k] - p, r1 = front[(k + 1) % front.size()] - p;
    const Vec3 c = glm::cross(r0, r1);
    const double len = glm::length(c);
    if (len <= 0) continue;
    sum += std::atan2(len, glm::dot(r0, r1)) * glm::dot(n, c) / len;
  }
  return std::abs(sum) / (2 * kPi);
}

// A rectangle corner + s·u + t·v, s, t in [0, 1].
struct Rectangle {
  Vec3 corner, u, v;
  std::vector<Vec3> polygon() const { return {corner, corner + u, corner + u + v, corner + v}; }
};

// Adaptive 2D Gauss–Legendre (5×5) on [s0, s1] × [t0, t1]: a cell is accepted when it agrees
// with the sum of its four halves to `tolerance` (absolute).
inline double integrate_2d(const std::function<double(double, double)>& f, double s0, double s1,
                           double t0, double t1, double tolerance, int depth = 0) {
  static constexpr std::array<double, 5> x = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                              0.5384693101056831, 0.9061798459386640};
  static constexpr std::array<double, 5> w = {0.2369268850561891, 0.4786286704993665,
                                              0.5688888888888889, 0.4786286704993665,
                                              0.2369268850561891};
  const auto gauss = [&](double a0, double a1, double b0, double b1) {
    double sum = 0;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        sum +=
            w[i] * w[j] *
            f(0.5 * (a0 + a1) + 0.5 * (a1 - a0) * x[i], 0.5 * (b0 + b1) + 0.5 * (b1 - b0) * x[j]);
    return sum * 0.25 * (a1 - a0) * (b1 - b0);
  };
  const double sm = 0.5 * (s0 + s1), tm = 0.5 * (t0 + t1);
  const double whole = gauss(s0, s1, t0, t1);
  const double halves =
      gauss(s0, sm, t0, tm) + gauss(sm, s1, t0, tm) + gauss(s0, sm, tm, t1) + gauss(sm, s1, tm, t1);
  if (depth >= 10 || std::abs(halves - whole) <= tolerance) return halves;
  return integrate_2d(f, s0, sm, t0, tm, tolerance / 4, depth + 1) +
         integrate_2d(f, sm, s1, t0, tm, tolerance / 4, depth + 1) +
         integrate_2d(f, s0, sm, tm, t1, tolerance / 4, depth + 1) +
         integrate_2d(f, sm, s1, tm, t1, tolerance / 4, depth + 1);
}

// Illuminance at p (unit normal n) from a radiance field seen through a rectangle:
// ∫ L(ω) (n·ω) |n_A·ω| / r² dA over the rectangle, the part behind p's plane excluded.
inline double illuminance_through(const Vec3& p, const Vec3& n, const Rectangle& r,
                                  const std::function<double(const Vec3&)>& radiance,
                                  double tolerance) {
  const Vec3 area_normal = glm::cross(r.u, r.v);
  const double area = glm::length(area_normal);
  const Vec3 na = area_normal / area;
  const auto integrand = [&](double s, double t) {
    const Vec3 d = r.corner + s * r.u + t * r.v - p;
    const double dist2 = glm::dot(d, d);
    const Vec3 w = d / std::sqrt(dist2);
    const double cos_p = glm::dot(n, w);
    if (cos_p <= 0) return 0.0;
    return radiance(w) * cos_p * std::abs(glm::dot(na, w)) / dist2 * area;
  };
  return integrate_2d(integrand, 0, 1, 0, 1, tolerance);
}

// A CIE general sky (CIE S 011/E:2003 Table 1), relative luminance L/L_z:
// f(χ)·φ(Z) / (f(Z_s)·φ(0)), φ(Z) = 1 + a·exp(b / cos Z), f(χ) = 1 + c·(exp(dχ) − exp(dπ/2))
// + e·cos²χ.
struct GeneralSky {
  double a, b, c, d, e;
  Vec3 sun;  // unit

  static GeneralSky type(int number, const Vec3& sun) {
    switch (number) {
      case 1:
        return {4.0, -0.70, 0, -1.0, 0, sun};
      case 5:
        return {0.0, -1.00, 0, -1.0, 0, sun};
      case 12:
        return {-1.0, -0.32, 10, -3.0, 0.45, sun};
      default:
        return {0, -1, 0, -1, 0, sun};  // only the three skies the cases use
    }
  }
  double gradation(double cos_z) const { return cos_z <= 0 ? 1.0 : 1 + a * std::exp(b / cos_z); }
  double indicatrix(double chi) const {
    return 1 + c * (std::exp(d * chi) - std::exp(d * kPi / 2)) + e * std::cos(chi) * std::cos(chi);
  }
  double relative_luminance(const Vec3& w) const {
    const double chi = std::acos(std::clamp(glm::dot(w, sun), -1.0, 1.0));
    const double zs = std::acos(std::clamp(sun.z, -1.0, 1.0));
    return indicatrix(chi) * gradation(w.z) / (indicatrix(zs) * gradation(1.0));
  }
  // E_h / L_z: ∫ (L/L_z) cos Z dω over the upper hemisphere, in (Z, azimuth).
  double horizontal_ratio() const {
    const auto f = [&](double zenith, double azimuth) {
      const Vec3 w(std::sin(zenith) * std::sin(azimuth), std::sin(zenith) * std::cos(azimuth),
                   std::cos(zenith));
      return relative_luminance(w) * std::cos(zenith) * std::sin(zenith);
    };
    return integrate_2d(f, 0, kPi / 2, 0, 2 * kPi, 1e-9);
  }
};

}  // namespace ca::validation
