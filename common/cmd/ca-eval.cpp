// ca-eval: evaluates a precomputed file for one choice of materials and daylight (CPU).
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>

#include "common/base/tool_main.h"
#include "common/evaluation/eval_request.h"
#include "common/evaluation/evaluator.h"
#include "common/evaluation/grid_stats.h"
#include "common/file/csv_output.h"
#include "common/file/model_file.h"

int main(int argc, char** argv) {
  CLI::App app{"Evaluates the symbolic radiosity equations of a precomputed file on the CPU."};
  ca::EvalRequest request;
  ca::EvalOutputs outputs;
  ca::GridRequest grids;
  outputs.add_flags(app);
  request.add_flags(app);
  grids.add_flags(app);
  return ca::tool_main("ca-eval", app, argc, argv, [&] {
    grids.check();
    const ca::Model model = ca::read_model(outputs.file);
    const ca::MaterialState materials = request.material_state(model);
    const ca::Daylight lighting = request.daylight(model);
    const auto t0 = std::chrono::steady_clock::now();
    const ca::LightState light = ca::make_light_state(model, lighting, materials);
    ca::EvaluationOptions options;
    options.tail_closure = !request.no_tail;
    const ca::Evaluation e = ca::evaluate(model, materials, light, options);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "ca-eval: " << ca::describe(lighting) << "; " << model.patch_count()
              << " patches evaluated in " << ms << " ms\n";
    // The grids' numbers before any file is written, so that a model without grids writes none.
    std::vector<ca::GridStats> grid_stats;
    if (!grids.csv.empty()) {
      grid_stats =
          ca::evaluate_grids(model, materials, lighting, light, e, options, grids.target_lx);
      if (!grid_stats.front().df_mean_pct)
        std::cerr
            << "ca-eval: no daylight factor: it needs the CIE overcast sky, --sky 1 --no-sun\n";
    }
    ca::write_outputs(model, e, outputs.patch_csv, outputs.sensor_csv, std::cout);
    if (!grids.csv.empty()) ca::write_grid_csv(grids.csv, grid_stats);
    for (const ca::GridStats& g : grid_stats) std::cout << ca::describe(g) << "\n";
    return ca::kExitOk;
  });
}
