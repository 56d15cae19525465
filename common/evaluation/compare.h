// How far one evaluation is from another (docs/tradeoff.md, "evaluation error"), over patches.
//
// Colours are compared as a viewer shows them at one exposure: each patch's radiosity is
// divided by the reference's 95th-percentile patch luminance (white), converted to CIELab
// (D65) without clipping, and CIEDE2000 is taken against the reference patch. Relative
// luminance errors are taken on patches brighter than 1 % of that white, so that black
// corners do not divide by zero. Glazing patches (no radiosity) are skipped.
#pragma once

#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"

namespace ca {

struct EvaluationError {
  double max_delta_e = 0;
  double p95_delta_e = 0;
  double max_relative_luminance = 0;
  double p95_relative_luminance = 0;
  double total_illuminance_relative = 0;  // |Σ A·E − Σ A·E_ref| / Σ A·E_ref over patches
  std::size_t worst_patch = 0;            // of max_delta_e
  std::size_t patches = 0;                // compared
};

EvaluationError compare_evaluations(const Model& model, const Evaluation& test,
                                    const Evaluation& reference);

}  // namespace ca
