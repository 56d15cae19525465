#include "viewer/projector_compensation.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"

namespace ca {

namespace {

// Below this a channel counts as unable to reflect or receive projector light.
constexpr double kTiny = 1e-12;
// Relative slack before a target counts as out of reach (round-off of the inversion).
constexpr double kSlack = 1e-9;

}  // namespace

ProjectorResponse ProjectorResponse::gamma(double gamma, double black_level) {
  CA_CHECK_GT(gamma, 0.0);
  CA_CHECK(black_level >= 0 && black_level < 1);
  ProjectorResponse r;
  r.gamma_ = gamma;
  r.black_ = black_level;
  return r;
}

ProjectorResponse ProjectorResponse::table(std::vector<double> input,
                                           std::array<std::vector<double>, 3> light) {
  CA_CHECK_GE(input.size(), 2u);
  CA_CHECK_EQ(input.front(), 0.0);
  CA_CHECK_EQ(input.back(), 1.0);
  for (std::size_t k = 1; k < input.size(); ++k) CA_CHECK_LT(input[k - 1], input[k]);
  for (const auto& l : light) {
    CA_CHECK_EQ(l.size(), input.size());
    CA_CHECK_EQ(l.back(), 1.0);
    CA_CHECK_LT(l.front(), 1.0);
    for (std::size_t k = 1; k < l.size(); ++k) CA_CHECK_LE(l[k - 1], l[k]);
  }
  ProjectorResponse r;
  r.input_ = std::move(input);
  r.light_ = std::move(light);
  return r;
}

double ProjectorResponse::light(int channel, double input) const {
  const double i = std::clamp(input, 0.0, 1.0);
  if (input_.empty()) return black_ + (1 - black_) * std::pow(i, gamma_);
  const std::vector<double>& l = light_[channel];
  const std::size_t k =
      std::upper_bound(input_.begin(), input_.end() - 1, i) - input_.begin();  // 1..n-1
  const double t = (i - input_[k - 1]) / (input_[k] - input_[k - 1]);
  return l[k - 1] + t * (l[k] - l[k - 1]);
}

double ProjectorResponse::input_for(int channel, double light) const {
  if (input_.empty()) {
    const double f = std::clamp((light - black_) / (1 - black_), 0.0, 1.0);
    return std::pow(f, 1 / gamma_);
  }
  const std::vector<double>& l = light_[channel];
  if (light <= l.front()) return 0;
  if (light >= 1) return 1;
  // The first sample reaching `light`; the segment before it rises, so it inverts.
  const std::size_t k = std::lower_bound(l.begin(), l.end(), light) - l.begin();
  const double t = (light - l[k - 1]) / (l[k] - l[k - 1]);
  return input_[k - 1] + t * (input_[k] - input_[k - 1]);
}

Rgb observed_radiance(const SurfaceSample& s, const ProjectorOutput& p, const Rgb& input) {
  Rgb l;
  for (int c = 0; c < 3; ++c)
    l[c] = s.reflectance[c] / kPi *
           (s.ambient_lx[c] + s.full_white_lx * p.white[c] * p.response.light(c, input[c]));
  return l;
}

Rgb reachable_radiance(const SurfaceSample& s, const ProjectorOutput& p) {
  return observed_radiance(s, p, Rgb(1, 1, 1));
}

double overreach(const SurfaceSample& s, const ProjectorOutput& p, const Rgb& target) {
  const Rgb reach = reachable_radiance(s, p);
  double worst = 0;
  for (int c = 0; c < 3; ++c)
    if (reach[c] > kTiny) worst = std::max(worst, target[c] / reach[c]);
  return worst;
}

Compensation compensate(const SurfaceSample& s, const ProjectorOutput& p, const Rgb& target) {
  Compensation out;
  const Rgb reach = reachable_radiance(s, p);
  // Dim the whole colour until its most demanding channel is reachable: keeps the hue.
  double dim = 1;
  for (int c = 0; c < 3; ++c)
    if (reach[c] > kTiny && target[c] > reach[c] * (1 + kSlack))
      dim = std::min(dim, reach[c] / target[c]);
  out.too_bright = dim < 1;
  const Rgb want = target * dim;
  for (int c = 0; c < 3; ++c) {
    const double gain =
        s.reflectance[c] / kPi * s.full_white_lx * p.white[c];  // cd/m² per unit light
    if (gain <= kTiny) {
      // The projector can't change this channel here: it shows what the ambient light gives.
      const double fixed = s.reflectance[c] / kPi * s.ambient_lx[c];
      out.too_bright |= want[c] > fixed * (1 + kSlack) + kTiny;
      out.too_dark |= want[c] < fixed * (1 - kSlack) - kTiny;
      out.input[c] = 0;
      continue;
    }
    const double light = (want[c] - s.reflectance[c] / kPi * s.ambient_lx[c]) / gain;
    const double black = p.response.black(c);
    if (light < black - kSlack * std::max(1.0, std::abs(black))) out.too_dark = true;
    out.input[c] = p.response.input_for(c, std::min(light, 1.0));
  }
  out.radiance = observed_radiance(s, p, out.input);
  return out;
}

double fit_scale(std::vector<double> overreach_per_point, double fraction) {
  CA_CHECK(fraction > 0 && fraction <= 1);
  if (overreach_per_point.empty()) return 1;
  const std::size_t n = overreach_per_point.size();
  const std::size_t k =
      std::min(n - 1, static_cast<std::size_t>(std::ceil(fraction * double(n) - 1e-9)) - 1);
  std::nth_element(overreach_per_point.begin(), overreach_per_point.begin() + std::ptrdiff_t(k),
                   overreach_per_point.end());
  const double q = overreach_per_point[k];
  return q > 0 ? 1 / q : 1;
}

}  // namespace ca
