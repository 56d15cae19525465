// The GPU side of an edit (viewer/gpu_evaluator.h) for bench-tradeoff: the same cases as the
// CPU measurement, timed as the viewer runs them (separable update after a material edit and
// after a sky edit). On this machine the "GPU" is Mesa's llvmpipe on the CPU cores.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench/tradeoff_measure.h"
#include "common/evaluation/model.h"

namespace ca {

// Medians over the cases, wall clock; profiling is on, so update() waits for the device.
struct GpuEditTimes {
  double material_edit_ms = 0;  // set_materials() + update()
  double sky_edit_ms = 0;       // make_light_state() + set_light() + update()
};

class GpuEditTimer {
 public:
  // Creates the headless GL context. Throws (gl::GlError) where none can be made.
  GpuEditTimer();
  ~GpuEditTimer();
  GpuEditTimer(const GpuEditTimer&) = delete;
  GpuEditTimer& operator=(const GpuEditTimer&) = delete;

  std::string renderer() const;
  // Streams `file` (whose rows `model` holds) to the GPU and times the edits of `cases`.
  GpuEditTimes measure(const std::filesystem::path& file, const Model& model,
                       const std::vector<EvalCase>& cases, const EvaluationOptions& options);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ca
