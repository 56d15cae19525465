// The exact reference (docs/tradeoff.md): the same patches, direct light and transport rows as the
// symbolic equations, but no symbols, no transfer-level sky, no pruning and no truncation —
// Gauss–Seidel on H = H_direct + F·τ·ρ·H until the largest relative change is below the
// tolerance. The baseline every approximation is measured against, and the stand-in for
// "re-run the radiosity" that users do today.
#pragma once

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"

namespace ca {

struct ReferenceOptions {
  double tolerance = 1e-9;     // largest relative change of any patch's irradiance per sweep
  int max_iterations = 100000;
};

struct ReferenceStats {
  int iterations = 0;
  double last_change = 0;
  bool converged = false;
};

// Throws InputError if the file has no transport rows (written without them).
Evaluation reference_solve(const Model& model, const MaterialState& materials,
                           const LightState& light, const ReferenceOptions& options = {},
                           ReferenceStats* stats = nullptr);

}  // namespace ca
