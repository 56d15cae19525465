#include "bench/tradeoff_measure.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <random>

#include "common/base/error.h"
#include "common/evaluation/compare.h"
#include "common/light/sky_dome.h"
#include "precompute/reference.h"

namespace ca {
namespace {

// CPU time of the calling thread, ms. The evaluations run on one thread, so this is their
// work without the time other processes held the core.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Runs `work` `repeats` times; the fastest run's thread CPU milliseconds.
template <class Work>
double fastest_ms(int repeats, Work&& work) {
  double best = 0;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = thread_cpu_ms();
    work();
    const double ms = thread_cpu_ms() - t0;
    best = r == 0 ? ms : std::min(best, ms);
  }
  return best;
}

Vec3 direction(double altitude_deg, double azimuth_deg) {
  const double a = altitude_deg * kDegree, z = azimuth_deg * kDegree;
  return {std::cos(a) * std::sin(z), std::cos(a) * std::cos(z), std::sin(a)};
}

}  // namespace

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::vector<EvalCase> random_cases(const Model& model, int count, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> reflectance(0.02, 0.95), transmittance(0.1, 0.95);
  std::uniform_real_distribution<double> altitude(5, 60), azimuth(90, 270);
  std::uniform_int_distribution<int> sky(1, 15);
  std::vector<EvalCase> cases;
  for (int k = 0; k < count; ++k) {
    EvalCase c{MaterialState::defaults(model), Daylight{}};
    for (std::size_t m = 0; m < model.materials.size(); ++m) {
      // Drawn for every material, used where editable: the draws do not depend on which
      // materials a file made variable.
      const Rgb rho(reflectance(random), reflectance(random), reflectance(random));
      const double tau = transmittance(random);
      if (model.materials[m].reflectance_variable >= 0) c.materials.reflectance[m] = rho;
      if (model.materials[m].transmittance_variable >= 0) c.materials.transmittance[m] = tau;
    }
    c.daylight.sky_type = sky(random);
    const double alt = altitude(random);
    c.daylight.sun_direction = direction(alt, azimuth(random));
    cases.push_back(c);
  }
  return cases;
}

double max_relative_illuminance(const Evaluation& test, const Evaluation& reference) {
  CA_CHECK_EQ(test.patch_irradiance.size(), reference.patch_irradiance.size());
  std::vector<double> lux;
  for (const Rgb& e : reference.patch_irradiance) lux.push_back(e.luminance());
  std::vector<double> sorted = lux;
  if (sorted.empty()) return 0;
  const std::size_t k95 = static_cast<std::size_t>(0.95 * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k95), sorted.end());
  const double floor = 0.01 * sorted[k95];
  double worst = 0;
  for (std::size_t i = 0; i < lux.size(); ++i) {
    if (!(lux[i] > floor)) continue;
    worst = std::max(worst, std::abs(test.patch_irradiance[i].luminance() - lux[i]) / lux[i]);
  }
  return worst;
}

EvalMeasurement measure_evaluation(const Model& model, const std::vector<EvalCase>& cases,
                                   const EvaluationOptions& options, int repeats) {
  CA_CHECK(!cases.empty());
  CA_CHECK_GE(repeats, 1);
  const SkyDome dome(model.equations.sky_leaf_level);  // kept, as the viewer keeps it
  std::vector<double> material_ms, sky_ms, reference_ms;
  EvalMeasurement out;
  MaterialState materials = cases.back().materials;
  for (const EvalCase& c : cases) {
    LightState light;
    Evaluation symbolic;
    sky_ms.push_back(fastest_ms(repeats, [&] {
      light = make_light_state(model, dome, c.daylight, materials);
      symbolic = evaluate(model, materials, light, options);
    }));
    materials = c.materials;
    material_ms.push_back(
        fastest_ms(repeats, [&] { symbolic = evaluate(model, materials, light, options); }));

    const double t0 = thread_cpu_ms();
    const Evaluation exact = reference_solve(model, materials, light);
    reference_ms.push_back(thread_cpu_ms() - t0);
    const EvaluationError e = compare_evaluations(model, symbolic, exact);
    out.max_delta_e = std::max(out.max_delta_e, e.max_delta_e);
    out.p95_delta_e = std::max(out.p95_delta_e, e.p95_delta_e);
    out.max_relative_illuminance =
        std::max(out.max_relative_illuminance, max_relative_illuminance(symbolic, exact));
  }
  out.cases = static_cast<int>(cases.size());
  out.material_edit_ms = median(material_ms);
  out.sky_edit_ms = median(sky_ms);
  out.reference_ms = median(reference_ms);
  return out;
}

}  // namespace ca
