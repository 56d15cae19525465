// IES LM-63 and EULUMDAT texts of a known analytic distribution, for the photometry tests.
#pragma once

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "common/base/types.h"

namespace ca::test {

// Intensity (cd) as a function of C and γ in degrees.
using Distribution = std::function<double(double c, double gamma)>;

// A downlight: I0 cos γ (1 + a sin γ cos C) below the horizon, 0 above (one value at the
// nadir, where C is undefined); flux π I0 for any a.
inline Distribution cosine_downlight(double i0, double a) {
  return [=](double c, double g) {
    return g < 90 ? i0 * std::cos(g * kDegree) *
                        (1 + a * std::sin(g * kDegree) * std::cos(c * kDegree))
                  : 0.0;
  };
}

inline std::vector<double> steps(double from, double to, double step) {
  std::vector<double> out;
  for (double v = from; v <= to + 1e-9; v += step) out.push_back(v);
  return out;
}

// LM-63-2002, TILT=NONE, type C, one lamp of `lumens` (−1: absolute), multiplier 1.
inline std::string ies_text(const std::vector<double>& cs, const std::vector<double>& gammas,
                            const Distribution& f, double lumens, double multiplier = 1) {
  std::ostringstream s;
  s.precision(12);
  s << "IESNA:LM-63-2002\n[TEST] analytic\n[MANUFAC] Colored Architecture tests\nTILT=NONE\n";
  s << "1 " << lumens << " " << multiplier << " " << gammas.size() << " " << cs.size()
    << " 1 2 0.1 0.1 0\n1.0 1.0 20\n";
  for (double g : gammas) s << g << " ";
  s << "\n";
  for (double c : cs) s << c << " ";
  s << "\n";
  for (double c : cs) {
    for (double g : gammas) s << f(c, g) / multiplier << " ";
    s << "\n";
  }
  return s.str();
}

// EULUMDAT with Mc planes every 360/Mc°, Ng angles every 180/(Ng−1)°, symmetry `isym`,
// one lamp set of `lamp_flux` lm and light output ratio `lor_percent`; intensities in cd/klm.
inline std::string eulumdat_text(int mc, int ng, int isym, const Distribution& f, double lamp_flux,
                                 double lor_percent) {
  std::ostringstream s;
  s.precision(12);
  const double dc = 360.0 / mc, dg = 180.0 / (ng - 1);
  s << "Colored Architecture tests\n1\n"
    << isym << "\n"
    << mc << "\n"
    << dc << "\n"
    << ng << "\n"
    << dg << "\nreport\nanalytic\n1\ntest.ldt\n2026-12-17\n100\n0\n50\n100\n0\n0\n0\n0\n0\n"
    << "100\n"
    << lor_percent << "\n1\n0\n1\n1\nLED\n"
    << lamp_flux << "\n3000\n90\n20\n";
  for (int k = 0; k < 10; ++k) s << "0.5\n";
  for (int k = 0; k < mc; ++k) s << k * dc << "\n";
  for (int k = 0; k < ng; ++k) s << k * dg << "\n";
  int first = 0, kept = mc;
  if (isym == 1) kept = 1;
  if (isym == 2) kept = mc / 2 + 1;
  if (isym == 3) first = mc / 4, kept = mc / 2 + 1;
  if (isym == 4) kept = mc / 4 + 1;
  for (int c = first; c < first + kept; ++c)
    for (int g = 0; g < ng; ++g) s << f(c * dc, g * dg) * 1000 / lamp_flux << "\n";
  return s.str();
}

}  // namespace ca::test
