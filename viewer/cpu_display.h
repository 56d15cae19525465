// The CPU evaluator (common/evaluation/evaluator.h) as the viewer's source of display values, for
// machines whose OpenGL is a software renderer: there the compute shaders run on the same
// CPU far slower than the evaluator's own loops (bench-viewer-latency measures both). It
// holds the whole model, rows included, in CPU memory.
#pragma once

#include <memory>
#include <optional>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/incremental_solve.h"
#include "common/evaluation/model.h"
#include "common/light/sky_dome.h"
#include "viewer/display_source.h"

namespace ca {

class CpuDisplay : public DisplaySource {
 public:
  explicit CpuDisplay(const Model& model);  // the full model; must outlive this

  void set_options(const EvaluationOptions& options) { options_ = options; }
  // Evaluates and uploads the display values; needs a current GL context. With the incremental
  // solve, propagates the edit by about `entry_budget` transport entries (all: to convergence).
  void update(const MaterialState& materials, const LightState& light,
              std::uint64_t entry_budget = kAll);
  // One more frame of propagation and upload; false (nothing done) once converged.
  bool refine(std::uint64_t entry_budget = kAll);
  bool converged() const { return !solve_ || solve_->converged(); }
  // The incremental solve's bound as ΔE00 over up to 4096 patches, evenly strided (0 for the
  // fixed sweeps, which have none).
  double error_bound_de00() const { return solve_ ? solve_->delta_e_bound(4096) : 0.0; }
  bool incremental() const { return solve_ != nullptr; }
  static constexpr std::uint64_t kAll = std::numeric_limits<std::uint64_t>::max();
  const Evaluation& evaluation() const { return evaluation_; }
  const gl::Buffer& patch_display() const override { return display_; }
  std::vector<Rgb> patch_irradiance() const override { return evaluation_.patch_irradiance; }
  const gl::Buffer& patch_surface() const override { return surface_; }
  DisplaySun display_sun() const override { return display_sun_; }

 private:
  void upload(const MaterialState& materials, const LightState& light);

  const Model& model_;
  SkyDome dome_;
  std::unique_ptr<IncrementalSolve> solve_;
  // The direct sun and the view through the glazing per patch, for the light and glazing they
  // were made for (they change with neither reflectances nor propagation).
  std::vector<Rgb> sun_, through_;
  std::optional<LightState> sun_light_;
  std::vector<double> sun_transmittance_;
  MaterialState last_materials_;
  LightState last_light_;
  EvaluationOptions options_;
  Evaluation evaluation_;
  gl::Buffer display_, surface_;
  DisplaySun display_sun_;
};

}  // namespace ca
