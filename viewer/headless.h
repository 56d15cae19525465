// The headless sequence every offline output of ca-view shares (screenshots, HDR images,
// colour cards, projector images, the benchmarks): open the file → a headless EGL context →
// stream the file into GPU buffers → evaluate one material and light choice in compute
// shaders → draw with the renderer. One object holds them in that order, so they end in
// the reverse order (the GL objects before the context).
#pragma once

#include <iosfwd>
#include <memory>
#include <string>

#include "common/evaluation/eval_request.h"
#include "common/evaluation/evaluator.h"
#include "common/file/model_file.h"
#include "common/light/sky_dome.h"
#include "viewer/egl_context.h"
#include "viewer/gpu_evaluator.h"
#include "viewer/gpu_model.h"
#include "viewer/renderer.h"

namespace ca {

class HeadlessView {
 public:
  // Opens and checks `file`, makes the context and streams the whole file; progress goes to
  // `log` (may be null). InputError for a missing or bad file; gl::GlError if the context
  // fails.
  explicit HeadlessView(const std::string& file, std::ostream* log = nullptr);
  ~HeadlessView();
  HeadlessView(const HeadlessView&) = delete;
  HeadlessView& operator=(const HeadlessView&) = delete;

  // Evaluates the flags' materials and daylight (InputError for bad flags), or a state
  // given directly.
  void evaluate(const EvalRequest& eval);
  void evaluate(const MaterialState& materials, const Daylight& daylight,
                const EvaluationOptions& options);

  const Model& tables() const { return file_.tables(); }
  const ModelFile& file() const { return file_; }
  const HeadlessContext& context() const { return context_; }
  const SkyDome& dome() const { return dome_; }
  GpuModel& gpu_model() { return gpu_model_; }
  GpuEvaluator& evaluator() { return *evaluator_; }
  // The last evaluated state.
  const MaterialState& materials() const { return materials_; }
  const Daylight& daylight() const { return daylight_; }
  const LightState& light() const { return light_; }
  // The renderer of the evaluator's display values (made on first use).
  Renderer& renderer();

 private:
  ModelFile file_;
  HeadlessContext context_;
  GpuModel gpu_model_;
  SkyDome dome_;
  std::unique_ptr<GpuEvaluator> evaluator_;
  std::unique_ptr<Renderer> renderer_;
  MaterialState materials_;
  Daylight daylight_;
  LightState light_;
};

// ca-view --headless --script: runs a script (viewer/script.h) against the file in a headless
// context; screenshots default to width × height. InputError for a bad file or script line.
void run_headless_script(const std::string& file, const EvalRequest& eval,
                         const std::string& script, int width, int height, std::ostream& log,
                         EvaluatorChoice evaluator = EvaluatorChoice::Auto);

}  // namespace ca
