// bench-eval-error: the evaluation error of a precomputed file against the exact reference
// for one choice of materials and daylight (the flags of ca-eval), with both timings.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "common/base/error.h"
#include "common/base/tool_main.h"
#include "common/evaluation/compare.h"
#include "common/evaluation/eval_request.h"
#include "common/file/model_file.h"
#include "precompute/reference.h"

int main(int argc, char** argv) {
  CLI::App app{"Symbolic evaluation against the exact reference for one material/daylight choice."};
  std::string file;
  ca::EvalRequest request;
  app.add_option("file", file, "precomputed .h5 file")->required();
  request.add_flags(app);
  return ca::tool_main("bench-eval-error", app, argc, argv, [&] {
    const ca::Model model = ca::read_model(file);
    const ca::MaterialState materials = request.material_state(model);
    const ca::LightState light = ca::make_light_state(model, request.daylight(model), materials);
    ca::EvaluationOptions options;
    options.tail_closure = !request.no_tail;
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    const ca::Evaluation symbolic = ca::evaluate(model, materials, light, options);
    const double eval_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    t0 = Clock::now();
    ca::ReferenceStats stats;
    const ca::Evaluation exact = ca::reference_solve(model, materials, light, {}, &stats);
    const double ref_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const ca::EvaluationError e = ca::compare_evaluations(model, symbolic, exact);
    std::printf("patches %zu  eval %.1f ms  reference %.1f ms (%d sweeps)\n", e.patches, eval_ms,
                ref_ms, stats.iterations);
    std::printf("dE00 max %.3f (patch %zu, %s)  p95 %.3f\n", e.max_delta_e, e.worst_patch,
                model.materials[model.patch_material[e.worst_patch]].name.c_str(), e.p95_delta_e);
    std::printf("relative luminance max %.4f  p95 %.4f  total illuminance %.5f\n",
                e.max_relative_luminance, e.p95_relative_luminance, e.total_illuminance_relative);
    for (std::size_t s = 0; s < model.sensors.size(); ++s)
      std::printf("sensor %s: %.2f lx symbolic, %.2f lx exact\n", model.sensors[s].name.c_str(),
                  symbolic.sensor_irradiance[s].luminance(),
                  exact.sensor_irradiance[s].luminance());
    return ca::kExitOk;
  });
}
