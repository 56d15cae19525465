#include "bench/tradeoff_gpu.h"

#include <chrono>

#include "viewer/headless.h"

namespace ca {

struct GpuEditTimer::Impl {
  HeadlessContext context;
};

GpuEditTimer::GpuEditTimer() : impl_(std::make_unique<Impl>()) {}
GpuEditTimer::~GpuEditTimer() = default;

std::string GpuEditTimer::renderer() const { return impl_->context.renderer(); }

GpuEditTimes GpuEditTimer::measure(const std::filesystem::path& file, const Model& model,
                                   const std::vector<EvalCase>& cases,
                                   const EvaluationOptions& options) {
  using Clock = std::chrono::steady_clock;
  HeadlessView headless(file.string());
  MaterialState materials = cases.back().materials;
  headless.evaluate(materials, cases.back().daylight,
                    options);  // first: compiles and fills everything; not an edit
  GpuEvaluator& gpu = headless.evaluator();
  const SkyDome& dome = headless.dome();
  // glFinish after each part, so that an update's time is its work, not its submission.
  gpu.set_profiling(true);

  auto ms_since = [](Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  std::vector<double> material_ms, sky_ms;
  for (const EvalCase& c : cases) {
    auto t0 = Clock::now();
    gpu.set_light(make_light_state(model, dome, c.daylight, materials));
    gpu.update();
    sky_ms.push_back(ms_since(t0));
    materials = c.materials;
    t0 = Clock::now();
    gpu.set_materials(materials);
    gpu.update();
    material_ms.push_back(ms_since(t0));
  }
  return {median(material_ms), median(sky_ms)};
}

}  // namespace ca
