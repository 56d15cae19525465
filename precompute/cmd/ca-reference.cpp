// ca-reference: the exact solve on the same patches and transport rows (no symbols).
#include <CLI/CLI.hpp>

#include <chrono>
#include <iostream>

#include "common/csv_output.h"
#include "common/error.h"
#include "common/eval_request.h"
#include "common/model_file.h"
#include "precompute/reference.h"

int main(int argc, char** argv) {
  CLI::App app{"Solves a precomputed scene exactly (Gauss-Seidel, no symbols, no pruning)."};
  std::string file, out_csv, sensors_csv;
  ca::EvalRequest request;
  ca::ReferenceOptions options;
  app.add_option("file", file, "precomputed .h5 file")->required();
  request.add_flags(app);
  app.add_option("--out", out_csv, "write per-patch results (CSV)");
  app.add_option("--sensors", sensors_csv, "write per-sensor illuminance (CSV)");
  app.add_option("--convergence", options.tolerance, "largest relative change per sweep")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const ca::Model model = ca::read_model(file);
    const ca::MaterialState materials = request.material_state(model);
    const ca::Daylight lighting = request.daylight(model);
    const auto t0 = std::chrono::steady_clock::now();
    const ca::LightState light = ca::make_light_state(model, lighting, materials);
    ca::ReferenceStats stats;
    const ca::Evaluation e = ca::reference_solve(model, materials, light, options, &stats);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "ca-reference: " << ca::describe(lighting) << "; " << stats.iterations
              << " sweeps, last change " << stats.last_change << ", " << ms << " ms\n";
    if (!stats.converged) std::cerr << "ca-reference: warning: not converged to " << options.tolerance << "\n";
    ca::write_outputs(model, e, out_csv, sensors_csv, std::cout);
    return 0;
  } catch (const ca::InputError& e) {
    std::cerr << "ca-reference: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ca-reference: error: " << e.what() << "\n";
    return 2;
  }
}
