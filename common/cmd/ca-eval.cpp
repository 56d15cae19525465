// ca-eval: evaluates a precomputed file for one choice of materials and daylight (CPU).
#include <CLI/CLI.hpp>

#include <chrono>
#include <iostream>

#include "common/csv_output.h"
#include "common/error.h"
#include "common/eval_request.h"
#include "common/evaluator.h"
#include "common/model_file.h"

int main(int argc, char** argv) {
  CLI::App app{"Evaluates the symbolic radiosity equations of a precomputed file on the CPU."};
  std::string file, out_csv, sensors_csv;
  ca::EvalRequest request;
  app.add_option("file", file, "precomputed .h5 file")->required();
  request.add_flags(app);
  app.add_option("--out", out_csv, "write per-patch results (CSV)");
  app.add_option("--sensors", sensors_csv, "write per-sensor illuminance (CSV)");
  CLI11_PARSE(app, argc, argv);
  try {
    const ca::Model model = ca::read_model(file);
    const ca::MaterialState materials = request.material_state(model);
    const ca::Daylight lighting = request.daylight(model);
    const auto t0 = std::chrono::steady_clock::now();
    const ca::LightState light = ca::make_light_state(model, lighting, materials);
    ca::EvaluationOptions options;
    options.tail_closure = !request.no_tail;
    const ca::Evaluation e = ca::evaluate(model, materials, light, options);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "ca-eval: " << ca::describe(lighting) << "; " << model.patch_count()
              << " patches evaluated in " << ms << " ms\n";
    ca::write_outputs(model, e, out_csv, sensors_csv, std::cout);
    return 0;
  } catch (const ca::InputError& e) {
    std::cerr << "ca-eval: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ca-eval: error: " << e.what() << "\n";
    return 2;
  }
}
