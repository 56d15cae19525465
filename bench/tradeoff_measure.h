// What one precomputed file costs and how far it is from the exact solve (docs/tradeoff.md,
// evaluation error): over a fixed, seeded set of random material and daylight choices, the
// CPU evaluator is timed per material edit and per sky edit and compared with
// reference_solve() on the same patches.
#pragma once

#include <cstdint>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"

namespace ca {

// One user choice: every editable reflectance and transmittance, and the daylight.
struct EvalCase {
  MaterialState materials;
  Daylight daylight;
};

// `count` choices drawn from `seed`: reflectances 0.02–0.95 per channel, transmittances
// 0.1–0.95, CIE sky 1–15, sun altitude 5–60° and azimuth 90–270° (the southern half, where
// the example windows face), the ground as in the file. The draws depend only on the seed
// and the model's materials, so every setting of a scene gets the same choices.
std::vector<EvalCase> random_cases(const Model& model, int count, std::uint64_t seed);

struct EvalMeasurement {
  int cases = 0;
  // CPU time of the one evaluating thread (options.threads = 1), the fastest of `repeats`
  // runs, median over the cases: the work of an edit, without the time other processes on a
  // shared machine held the core (wall clock would measure the load).
  double material_edit_ms = 0;  // evaluate() after new materials, light kept
  double sky_edit_ms = 0;       // make_light_state() + evaluate() after a new daylight
  double reference_ms = 0;      // reference_solve(), once per case
  // Worst over the cases; ΔE00 at one exposure as common/evaluation/compare.h takes it.
  double max_delta_e = 0;
  double p95_delta_e = 0;
  double max_relative_illuminance = 0;
};

// Relative illuminance error |E − E_ref| / E_ref (photometric, of the irradiance), largest
// over patches whose reference illuminance is above 1 % of the reference's 95th-percentile
// patch illuminance (the same floor as compare.h's luminance errors).
double max_relative_illuminance(const Evaluation& test, const Evaluation& reference);

// Each case: the sky edit (to its daylight, with the previous case's materials), then the
// material edit (to its materials); the result is compared with the exact solve.
// `options.threads` should be 1 for the times to be the edit's work.
EvalMeasurement measure_evaluation(const Model& model, const std::vector<EvalCase>& cases,
                                   const EvaluationOptions& options, int repeats);

double median(std::vector<double> values);

}  // namespace ca
