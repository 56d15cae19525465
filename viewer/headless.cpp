#include "viewer/headless.h"

#include <filesystem>
#include <ostream>

#include "common/base/error.h"
#include "viewer/script.h"
#include "viewer/session.h"

namespace ca {

namespace {

const std::string& existing(const std::string& file) {
  if (!std::filesystem::exists(file)) throw InputError(file + ": no such file");
  return file;
}

}  // namespace

HeadlessView::HeadlessView(const std::string& file, std::ostream* log)
    : file_(existing(file)), gpu_model_(file_), dome_(file_.tables().equations.sky_leaf_level) {
  if (log) *log << "ca-view: " << context_.renderer() << "\n";
  int last_percent = -1;
  gpu_model_.stream_all([&](const StreamProgress& p) {
    const int percent = p.rows_total ? static_cast<int>(100 * p.rows_done / p.rows_total) : 100;
    if (log && percent / 10 != last_percent / 10)
      *log << "ca-view: streaming " << p.stage << " " << percent << "%\n";
    last_percent = percent;
  });
  evaluator_ = std::make_unique<GpuEvaluator>(gpu_model_);
}

HeadlessView::~HeadlessView() = default;

void HeadlessView::evaluate(const EvalRequest& eval) {
  EvaluationOptions options;
  options.tail_closure = !eval.no_tail;
  evaluate(eval.material_state(tables()), eval.daylight(tables()), options);
}

void HeadlessView::evaluate(const MaterialState& materials, const Daylight& daylight,
                            const EvaluationOptions& options) {
  materials_ = materials;
  daylight_ = daylight;
  light_ = make_light_state(tables(), dome_, daylight, materials);
  evaluator_->set_options(options);
  evaluator_->set_materials(materials_);
  evaluator_->set_light(light_);
  evaluator_->update();
}

Renderer& HeadlessView::renderer() {
  if (!renderer_) renderer_ = std::make_unique<Renderer>(tables(), *evaluator_);
  return *renderer_;
}

namespace {

class HeadlessHost : public ScriptHost {
 public:
  HeadlessHost(int width, int height) : width_(width), height_(height) {}
  void view_size(int* width, int* height) const override {
    *width = width_;
    *height = height_;
  }
  void window_screenshot(const std::string&) override {
    throw InputError("window-screenshot: there is no window with --headless (use screenshot)");
  }

 private:
  int width_, height_;
};

}  // namespace

void run_headless_script(const std::string& file, const EvalRequest& eval,
                         const std::string& script, int width, int height, std::ostream& log,
                         EvaluatorChoice evaluator) {
  const HeadlessContext context;
  log << "ca-view: " << context.renderer() << "\n";
  ViewerSession session(file, eval, &log, evaluator);
  session.stream_all();
  HeadlessHost host(width, height);
  ScriptRunner runner(script, session, host, log);
  runner.run_all();
}

}  // namespace ca
