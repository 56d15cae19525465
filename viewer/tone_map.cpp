#include "viewer/tone_map.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/base/error.h"
#include "common/colour/colour.h"

namespace ca {

ExposureSetting ExposureSetting::parse(const std::string& text) {
  ExposureSetting s;
  if (text == "auto") return s;
  if (text == "p95") {
    s.mode = ExposureMode::AutoP95;
    return s;
  }
  try {
    std::size_t used = 0;
    s.ev = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(s.ev)) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw InputError("--exposure: \"" + text + "\" is not auto, p95 or an EV number");
  }
  s.mode = ExposureMode::Manual;
  return s;
}

double exposure_scale_of_ev(double ev) { return 1.0 / (1.2 * std::exp2(ev)); }
double ev_of_exposure_scale(double k) { return std::log2(1.0 / (1.2 * k)); }

double weighted_quantile(const std::vector<double>& values, const std::vector<double>& weights,
                         double q) {
  CA_CHECK_EQ(values.size(), weights.size());
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  if (!(total > 0)) return 0;
  double sum = 0;
  for (std::size_t i : order) {
    sum += weights[i];
    if (sum >= q * total) return values[i];
  }
  return values[order.back()];
}

double choose_ev(const ExposureSetting& setting, const std::vector<double>& luminance,
                 const std::vector<double>& area) {
  if (setting.mode == ExposureMode::Manual) return setting.ev;
  const double q =
      weighted_quantile(luminance, area, setting.mode == ExposureMode::AutoMedian ? 0.5 : 0.95);
  if (!(q > 0)) return 0;
  const double k = setting.mode == ExposureMode::AutoMedian ? 0.18 / q : 1.0 / q;
  return ev_of_exposure_scale(k);
}

Rgb tone_map(const Rgb& radiance, double k) {
  const Rgb c = radiance * k;
  const double y = c.luminance();
  const Rgb mapped = y > 0 ? c * (1.0 / (1.0 + y)) : Rgb();
  return srgb_encode(Rgb(std::clamp(mapped.r, 0.0, 1.0), std::clamp(mapped.g, 0.0, 1.0),
                         std::clamp(mapped.b, 0.0, 1.0)));
}

Rgb false_colour(double value, double lo, double hi) {
  const double t =
      value > 0 ? std::clamp(std::log10(value / lo) / std::log10(hi / lo), 0.0, 1.0) : 0.0;
  // Five stops, evenly spaced: blue, cyan, green, yellow, red.
  static const Rgb stops[5] = {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  const double x = t * 4;
  const int i = std::min(3, static_cast<int>(x));
  const double f = x - i;
  return stops[i] * (1 - f) + stops[i + 1] * f;
}

void false_colour_range(const std::vector<double>& values, const std::vector<double>& area,
                        double* lo, double* hi) {
  std::vector<double> v, w;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i] > 0) {
      v.push_back(values[i]);
      w.push_back(area[i]);
    }
  if (v.empty()) {
    *lo = 1;
    *hi = 10;
    return;
  }
  *lo = std::pow(10.0, std::floor(std::log10(weighted_quantile(v, w, 0.02))));
  *hi = std::pow(10.0, std::ceil(std::log10(weighted_quantile(v, w, 0.98))));
  if (*hi <= *lo) *hi = *lo * 10;
}

}  // namespace ca
