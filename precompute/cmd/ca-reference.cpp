// ca-reference: the exact solve on the same patches and transport rows (no symbols).
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>

#include "common/base/tool_main.h"
#include "common/evaluation/eval_request.h"
#include "common/file/csv_output.h"
#include "common/file/model_file.h"
#include "precompute/reference.h"

int main(int argc, char** argv) {
  CLI::App app{"Solves a precomputed scene exactly (Gauss-Seidel, no symbols, no pruning)."};
  ca::EvalRequest request;
  ca::EvalOutputs outputs;
  ca::ReferenceOptions options;
  outputs.add_flags(app);
  request.add_flags(app);
  app.add_option("--convergence", options.tolerance, "largest relative change per sweep")
      ->capture_default_str();
  return ca::tool_main("ca-reference", app, argc, argv, [&] {
    const ca::Model model = ca::read_model(outputs.file);
    const ca::MaterialState materials = request.material_state(model);
    const ca::Daylight lighting = request.daylight(model);
    const auto t0 = std::chrono::steady_clock::now();
    const ca::LightState light = ca::make_light_state(model, lighting, materials);
    ca::ReferenceStats stats;
    const ca::Evaluation e = ca::reference_solve(model, materials, light, options, &stats);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "ca-reference: " << ca::describe(lighting) << "; " << stats.iterations
              << " sweeps, last change " << stats.last_change << ", " << ms << " ms\n";
    if (!stats.converged)
      std::cerr << "ca-reference: warning: not converged to " << options.tolerance << "\n";
    ca::write_outputs(model, e, outputs.patch_csv, outputs.sensor_csv, std::cout);
    return ca::kExitOk;
  });
}
