// Evaluation of the symbolic equations in compute shaders: the same sums, in the same
// order of bounces, as the CPU evaluator (common/evaluation/evaluator.h) — direct sky and sun from
// the visibility trees, bounce-0 terms, the exact bounces as sweeps over the transport rows, the
// stored groups, one more sweep and the scene-wide decay closure of the tail.
//
// Separable evaluation (docs/viewer.md): the light part of every run of equal monomial
// (Σ c·ℓ, and Σ f·max(0, n·M1) for the sky trees) is kept per light state, so
//   - after a material edit only the runs are combined with the new monomial values
//     (a pass over the runs, not over the terms), then the transport sweeps and the tail;
//   - after a light edit the run sums are recomputed (one pass over the terms), then the same.
// A full pass (UpdateMode::Full) sums c·ℓ·μ over every term without the runs, as the CPU does.
//
// The decay of the tail is a reduction over patches: per-workgroup partial sums on the GPU,
// the few partials summed on the CPU.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "viewer/display_source.h"
#include "viewer/gl.h"
#include "viewer/gpu_model.h"

namespace ca {

// Accumulation and storage type of the shaders. Double needs GL_ARB_gpu_shader_fp64 (core
// in GL 4.0; llvmpipe has it); Float is for GPUs with slow fp64 (see docs/viewer.md for
// the error it costs).
enum class GpuPrecision { Double, Float };

enum class UpdateMode {
  Separable,  // only what the edits since the last update need
  Full,       // everything, from the terms, without the run sums
};

// Wall-clock time of the last update() by part, ms, measured with glFinish between parts
// only when GpuEvaluator::set_profiling(true).
struct GpuEvalTimings {
  double light_ms = 0;      // run sums (terms, sky trees)
  double material_ms = 0;   // combination of runs and monomials (or the full term pass)
  double transport_ms = 0;  // exact bounces and the tail sweep
  double finish_ms = 0;     // reduction, decay, totals, display values
  double total_ms = 0;
};

class GpuEvaluator : public DisplaySource {
 public:
  explicit GpuEvaluator(const GpuModel& model, GpuPrecision precision = GpuPrecision::Double);
  ~GpuEvaluator();
  GpuEvaluator(const GpuEvaluator&) = delete;
  GpuEvaluator& operator=(const GpuEvaluator&) = delete;

  void set_materials(const MaterialState& materials);
  // `light` from make_light_state() on model.tables() (its ground value depends on the
  // ground reflectance, a material flag: a ground edit is a light edit).
  void set_light(const LightState& light);
  void set_options(const EvaluationOptions& options);
  void set_profiling(bool on) { profiling_ = on; }

  // Brings the results up to date with the state set since the last update. Until the
  // model is complete only the direct sky and sun are evaluated (the first picture);
  // update() again once complete() to get everything.
  void update(UpdateMode mode = UpdateMode::Separable);
  const GpuEvalTimings& timings() const { return timings_; }
  bool partial() const { return partial_; }  // the last update lacked rows still streaming

  // The results of the last update, read back (irradiance, radiosity; per channel).
  Evaluation read_back() const;

  // Per patch vec4 (float): radiosity r, g, b and the luminance of the irradiance (lux),
  // both without the direct sun (the renderer adds it per pixel), for drawing; valid after
  // update(). A glazing patch shows τ·H instead of its radiosity (0): the light arriving on
  // its front passed through, i.e. what the window looks like from behind when the outside
  // is taken as uniformly bright (the viewer does not draw the sky itself).
  const gl::Buffer& patch_display() const override;
  std::vector<Rgb> patch_irradiance() const override;
  const gl::Buffer& patch_surface() const override;  // valid after update()
  DisplaySun display_sun() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  GpuEvalTimings timings_;
  bool profiling_ = false;
  bool partial_ = false;
};

}  // namespace ca
