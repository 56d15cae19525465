// The flags of ca-pathtrace and the run they ask for: the scene, the ca-eval flags for
// materials and light (common/evaluation/eval_request.h), the outputs, the sample budget.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

#include "common/evaluation/eval_request.h"
#include "common/evaluation/model.h"
#include "common/scene/scene.h"

namespace CLI {
class App;
}

namespace ca::pathtrace {

struct PathTraceRequest {
  std::string scene_file;
  EvalRequest eval;
  std::string sensors_csv, probes_csv, probe_out, image;
  std::string view = "perspective", camera, target, size = "640x400";
  double fov_y_deg = 60;
  double target_error = 0.01;
  std::optional<std::uint64_t> samples;
  int pixel_samples = 64;
  std::uint64_t seed = 1;
  int threads = 0;
  bool quiet = false;

  void add_flags(CLI::App& app);
  // InputError for flags that contradict each other or are out of range (before any work).
  void check() const;
};

// The scene's materials, site and ground as a Model without geometry, so that the ca-eval
// flags apply to a scene exactly as to a precomputed file. Every material is editable here:
// nothing was folded into coefficients.
Model flag_model(const Scene& scene);

// Reads the scene, traces what was asked and writes the outputs; one "sensor NAME: E lx ±
// s" line per sensor on `out`, progress and the summary on `log` (null: quiet). Throws
// InputError for bad input.
void run_pathtrace(const PathTraceRequest& request, std::ostream& out, std::ostream* log);

}  // namespace ca::pathtrace
