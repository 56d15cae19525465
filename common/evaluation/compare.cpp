#include "common/evaluation/compare.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"
#include "common/colour/colour.h"

namespace ca {

namespace {
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  const std::size_t k =
      std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
}  // namespace

EvaluationError compare_evaluations(const Model& model, const Evaluation& test,
                                    const Evaluation& reference) {
  CA_CHECK_EQ(test.patch_radiosity.size(), reference.patch_radiosity.size());
  std::vector<std::size_t> patches;
  std::vector<double> luminance;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    if (model.materials[model.patch_material[i]].kind == MaterialKind::Glazing) continue;
    patches.push_back(i);
    luminance.push_back(reference.patch_radiosity[i].luminance());
  }
  EvaluationError e;
  e.patches = patches.size();
  const double white = percentile(luminance, 0.95);
  if (!(white > 0)) return e;
  std::vector<double> delta_e, relative;
  double total = 0, total_ref = 0;
  for (std::size_t i : patches) {
    const Rgb a = test.patch_radiosity[i] / white;
    const Rgb b = reference.patch_radiosity[i] / white;
    const double d = ciede2000(linear_to_lab(a), linear_to_lab(b));
    delta_e.push_back(d);
    if (d > e.max_delta_e) {
      e.max_delta_e = d;
      e.worst_patch = i;
    }
    const double yb = b.luminance();
    if (yb > 0.01) {
      const double r = std::abs(a.luminance() - yb) / yb;
      relative.push_back(r);
      e.max_relative_luminance = std::max(e.max_relative_luminance, r);
    }
    total += model.patch_area[i] * test.patch_irradiance[i].luminance();
    total_ref += model.patch_area[i] * reference.patch_irradiance[i].luminance();
  }
  e.p95_delta_e = percentile(delta_e, 0.95);
  e.p95_relative_luminance = percentile(relative, 0.95);
  e.total_illuminance_relative = total_ref > 0 ? std::abs(total - total_ref) / total_ref : 0;
  return e;
}

}  // namespace ca
