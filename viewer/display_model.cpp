#include "viewer/display_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/base/error.h"
#include "common/colour/colour.h"

namespace ca {

namespace {

constexpr double kSmallestLuminance = 1e-4;  // cd/m²; darker pixels count as this
constexpr double kAnchorQuantile = 0.95;     // of the surfaces' luminance, shown at most white
constexpr double kShoulder = 0.8;            // display fraction above which highlights compress

double ward_contrast_scale(double adapting_luminance) {
  const double display = std::pow(kDisplayWhiteLuminance / 2, 0.4);
  return std::pow((1.219 + display) / (1.219 + std::pow(adapting_luminance, 0.4)), 2.5);
}

// Display fraction of a linearly scaled one: identity up to the shoulder, then a Reinhard
// curve that reaches white only at infinity (slope 1 at the joint).
double shoulder(double x) {
  if (x <= kShoulder) return x;
  const double t = (x - kShoulder) / (1 - kShoulder);
  return kShoulder + (1 - kShoulder) * t / (1 + t);
}

// CAT16 from the adapting light to D65, as a matrix on linear sRGB.
glm::dmat3 adaptation_matrix(const Rgb& white, double degree) {
  const Xyz source = linear_to_xyz(white);
  glm::dmat3 m(0.0);
  for (int j = 0; j < 3; ++j) {
    Rgb basis;
    basis[j] = 1;
    const Rgb column = xyz_to_linear(cat16_adapt(linear_to_xyz(basis), source, kD65White, degree));
    for (int i = 0; i < 3; ++i) m[j][i] = column[i];  // glm: m[column][row]
  }
  return m;
}

Rgb apply(const glm::dmat3& m, const Rgb& c) {
  const glm::dvec3 v = m * glm::dvec3(std::max(c.r, 0.0), std::max(c.g, 0.0), std::max(c.b, 0.0));
  return {v.x, v.y, v.z};
}

Rgb positive(const Rgb& c) { return {std::max(c.r, 0.0), std::max(c.g, 0.0), std::max(c.b, 0.0)}; }

// The tabulated curve: log10 of shoulder(scale · L / white) over [lo, hi] (log10 cd/m²).
void tabulate(double scale, double lo, double hi, DisplayMapping* m) {
  m->log_lo = lo;
  m->log_hi = hi > lo ? hi : lo + 1;
  for (int k = 0; k < DisplayMapping::kCurvePoints; ++k) {
    const double x = m->log_lo + (m->log_hi - m->log_lo) * k / (DisplayMapping::kCurvePoints - 1);
    m->curve[k] = std::log10(shoulder(scale * std::pow(10.0, x) / kDisplayWhiteLuminance));
  }
}

}  // namespace

DisplayMode parse_display_mode(const std::string& name) {
  if (name == "perceived") return DisplayMode::Perceived;
  if (name == "photographic") return DisplayMode::Photographic;
  throw InputError("--display: \"" + name + "\" is not one of perceived, photographic");
}

const char* display_mode_name(DisplayMode mode) {
  return mode == DisplayMode::Perceived ? "perceived" : "photographic";
}

double DisplayMapping::log_display(double luminance) const {
  const double x = std::log10(std::max(luminance, kSmallestLuminance));
  const double t = (x - log_lo) / (log_hi - log_lo) * (kCurvePoints - 1);
  if (t <= 0) return curve.front() + (x - log_lo);
  if (t >= kCurvePoints - 1) return curve.back();
  const int i = static_cast<int>(t);
  return curve[i] + (t - i) * (curve[i + 1] - curve[i]);
}

Rgb DisplayMapping::display(const Rgb& radiance) const {
  if (mode == DisplayMode::Photographic) return tone_map(radiance, exposure_scale_of_ev(ev));
  const Rgb adapted = apply(adaptation, radiance);
  const double y = adapted.luminance();
  if (!(y > 0)) return Rgb();
  Rgb shown = adapted * (std::pow(10.0, log_display(y)) / y);
  shown *= 1.0 / std::max(1.0, shown.max_component());  // out of gamut: darker, same hue
  return srgb_encode(Rgb(std::clamp(shown.r, 0.0, 1.0), std::clamp(shown.g, 0.0, 1.0),
                         std::clamp(shown.b, 0.0, 1.0)));
}

std::string DisplayMapping::describe() const {
  char text[200];
  if (mode == DisplayMode::Photographic) {
    std::snprintf(text, sizeof text, "photographic, EV %.2f", ev);
  } else {
    std::snprintf(text, sizeof text,
                  "perceived (Ward 1994 contrast scale %.3g%s, CAT16 D %.2f to the light seen, La "
                  "%.3g cd/m2)",
                  scale, anchored ? " anchored to the lightest surfaces" : "", degree,
                  adapting_luminance);
  }
  return text;
}

DisplayMapping choose_display_mapping(DisplayMode mode, const ExposureSetting& exposure,
                                      const std::vector<ViewSample>& visible) {
  DisplayMapping m;
  m.mode = mode;
  std::vector<double> luminance;
  luminance.reserve(visible.size());
  for (const ViewSample& s : visible) luminance.push_back(std::max(s.radiance.luminance(), 0.0));
  m.ev = choose_ev(exposure, luminance, std::vector<double>(luminance.size(), 1.0));
  if (mode == DisplayMode::Photographic) return m;

  // 1. Adaptation luminance; 2. the adapting light and CAT16: from the room's pixels, or from
  // all where the view shows no room.
  const bool room_in_view =
      std::any_of(visible.begin(), visible.end(), [](const ViewSample& s) { return !s.outside; });
  double log_sum = 0, chroma_n = 0, adapting_n = 0;
  Rgb chroma_sum;
  for (std::size_t i = 0; i < visible.size(); ++i) {
    if (room_in_view && visible[i].outside) continue;
    adapting_n += 1;
    log_sum += std::log(std::max(luminance[i], kSmallestLuminance));
    Rgb light = positive(visible[i].light);
    if (!(light.luminance() > 0)) light = positive(visible[i].radiance);
    if (light.luminance() > 0) {
      chroma_sum += light * (1.0 / light.luminance());
      chroma_n += 1;
    }
  }
  if (exposure.mode == ExposureMode::Manual)
    m.adapting_luminance = 0.18 / exposure_scale_of_ev(exposure.ev);
  else
    m.adapting_luminance = adapting_n == 0 ? 1.0 : std::exp(log_sum / adapting_n);
  if (chroma_n > 0) m.adapting_white = chroma_sum * (1.0 / chroma_sum.luminance());
  m.degree = cat16_degree_of_adaptation(m.adapting_luminance);
  m.adaptation = adaptation_matrix(m.adapting_white, m.degree);

  // 3. The scale, anchored to the lightest surfaces, and the curve over what is seen.
  m.scale = ward_contrast_scale(m.adapting_luminance);
  std::vector<double> adapted, surfaces;
  for (const ViewSample& s : visible) {
    adapted.push_back(std::max(apply(m.adaptation, s.radiance).luminance(), kSmallestLuminance));
    if (s.surface) surfaces.push_back(adapted.back());
  }
  if (exposure.mode != ExposureMode::Manual && !surfaces.empty()) {
    const auto at = surfaces.begin() +
                    static_cast<std::ptrdiff_t>(kAnchorQuantile * double(surfaces.size() - 1));
    std::nth_element(surfaces.begin(), at, surfaces.end());
    if (m.scale * *at > kDisplayWhiteLuminance) {
      m.scale = kDisplayWhiteLuminance / *at;
      m.anchored = true;
    }
  }
  double lo = std::log10(m.adapting_luminance) - 3, hi = std::log10(m.adapting_luminance) + 3;
  if (!adapted.empty()) {
    const auto [a, b] = std::minmax_element(adapted.begin(), adapted.end());
    lo = std::min(lo, std::log10(*a));
    hi = std::max(hi, std::log10(*b));
  }
  tabulate(m.scale, lo, hi, &m);
  return m;
}

}  // namespace ca
