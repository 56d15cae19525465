// The CPU evaluator (common/evaluation/evaluator.h) as the viewer's source of display values, for
// machines whose OpenGL is a software renderer: there the compute shaders run on the same
// CPU far slower than the evaluator's own loops (bench-viewer-latency measures both). It
// holds the whole model, rows included, in CPU memory.
#pragma once

#include <memory>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "common/light/sky_dome.h"
#include "viewer/display_source.h"

namespace ca {

class CpuDisplay : public DisplaySource {
 public:
  explicit CpuDisplay(const Model& model);  // the full model; must outlive this

  void set_options(const EvaluationOptions& options) { options_ = options; }
  // Evaluates and uploads the display values; needs a current GL context.
  void update(const MaterialState& materials, const LightState& light);
  const Evaluation& evaluation() const { return evaluation_; }
  const gl::Buffer& patch_display() const override { return display_; }
  std::vector<Rgb> patch_irradiance() const override { return evaluation_.patch_irradiance; }
  const gl::Buffer& patch_surface() const override { return surface_; }
  DisplaySun display_sun() const override { return sun_; }

 private:
  const Model& model_;
  SkyDome dome_;
  EvaluationOptions options_;
  Evaluation evaluation_;
  gl::Buffer display_, surface_;
  DisplaySun sun_;
};

}  // namespace ca
