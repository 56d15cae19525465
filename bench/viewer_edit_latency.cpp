// Edit-to-pixels latency of the viewer (GPU evaluation + drawing + read-back) for a material
// edit, a sky edit and a sun move, against the CPU evaluator and the exact reference for the
// same edit; the viewer's CPU display path (CPU evaluation + upload + drawing, what ca-view
// uses on a software OpenGL); one frame without an edit per display model; and the error of
// float accumulation on the GPU; with --projector, the projector image after a material edit
// (docs/projector.md: the old CPU compensation against the GPU passes). Median of N; not a
// CTest test.
//
//   bench-viewer-latency /tmp/window-room-default.h5 [--repeats 5] [--size 640x400]
//                        [--projector CAL.json [--projector-only]] [--cpu-time]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <functional>

#include "common/base/flag_values.h"
#include "common/base/tool_main.h"
#include "precompute/reference.h"
#include "viewer/cpu_display.h"
#include "viewer/headless.h"
#include "viewer/projector.h"
#include "viewer/projector_gpu.h"
#include "viewer/screenshot_request.h"

namespace {

using Clock = std::chrono::steady_clock;

// With --cpu-time: the process's CPU time (every thread, llvmpipe's included) instead of the
// wall time; steadier than the wall time on a machine shared with other jobs.
bool g_cpu_time = false;

double now_ms() {
  if (!g_cpu_time)
    return std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

double median_ms(int repeats, const std::function<void(int)>& run) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = now_ms();
    run(r);
    t.push_back(now_ms() - t0);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

double max_rel(const ca::Evaluation& a, const ca::Evaluation& b) {
  double largest = 0, worst = 0;
  for (const ca::Rgb& h : b.patch_irradiance) largest = std::max(largest, h.max_component());
  for (std::size_t i = 0; i < a.patch_irradiance.size(); ++i)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(a.patch_irradiance[i][c] - b.patch_irradiance[i][c]) /
                                  std::max(std::abs(b.patch_irradiance[i][c]), 1e-9 * largest));
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Viewer edit-to-pixels latency against the CPU evaluator and the exact reference."};
  std::string file, size = "640x400", projector;
  int repeats = 5;
  app.add_option("file", file, "precomputed .h5 file")->required();
  app.add_option("--repeats", repeats, "runs per measurement (median)")->capture_default_str();
  app.add_option("--size", size, "image size WxH")->capture_default_str();
  app.add_option("--projector", projector,
                 "also time the projector image of this calibration after a material edit");
  bool projector_only = false;
  app.add_flag("--projector-only", projector_only,
               "with --projector: only the projector's timings (skip the edits and the accuracy)");
  app.add_flag("--cpu-time", g_cpu_time,
               "report the process's CPU time (all threads) instead of the wall time");
  return ca::tool_main("bench-viewer-latency", app, argc, argv, [&] {
    int width = 0, height = 0;
    ca::parse_size(size, &width, &height);

    const ca::Model model = ca::read_model(file);
    const auto t0 = Clock::now();
    ca::HeadlessView headless(file);
    std::printf("device: %s\nfile: %s, %zu patches, %llu terms\n",
                headless.context().renderer().c_str(), file.c_str(), model.patch_count(),
                static_cast<unsigned long long>(model.equations.patches.terms.size()));
    std::printf("open and stream to GPU: %.0f ms\n",
                std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    const ca::SkyDome& dome = headless.dome();
    ca::GpuModel& gpu_model = headless.gpu_model();

    ca::MaterialState materials = ca::MaterialState::defaults(model);
    ca::Daylight day;
    day.sun_direction = glm::normalize(ca::Vec3(-0.4, -0.6, 0.55));
    headless.evaluate(materials, day, ca::EvaluationOptions{});
    ca::GpuEvaluator& gpu = headless.evaluator();
    gpu.set_profiling(true);
    ca::Renderer& renderer = headless.renderer();
    const ca::Camera camera =
        ca::make_camera(headless.tables(), ca::ViewRequest{}, double(width) / height);
    const ca::RenderSettings settings;
    ca::CpuDisplay cpu_display(model);
    cpu_display.update(materials, ca::make_light_state(model, dome, day, materials));
    ca::Renderer cpu_renderer(headless.tables(), cpu_display);

    const std::uint32_t jamb = [&] {
      for (std::uint32_t m = 0; m < model.materials.size(); ++m)
        if (model.materials[m].name == "jamb") return m;
      return 0u;
    }();
    auto material_edit = [&](int r) {
      materials.reflectance[jamb] = ca::Rgb(0.1 + 0.05 * r, 0.5, 0.2);
    };
    auto sky_edit = [&](int r) { day.sky_type = 1 + (r % 15); };
    auto sun_move = [&](int r) {
      const double az = (200 + 3 * r) * ca::kDegree, alt = 35 * ca::kDegree;
      day.sun_direction =
          ca::Vec3(std::sin(az) * std::cos(alt), std::cos(az) * std::cos(alt), std::sin(alt));
    };

    std::printf("\n%-14s %12s %12s %10s %10s %10s %12s %12s %12s\n", "edit", "gpu->pixels",
                "gpu full", "light", "combine", "transport", "cpu->pixels", "cpu eval",
                "reference");
    struct Edit {
      const char* name;
      std::function<void(int)> apply;
      bool light;
    };
    const Edit edits[] = {{"material", material_edit, false},
                          {"sky type", sky_edit, true},
                          {"sun move", sun_move, true}};
    struct Split {
      const char* name;
      double values_ms, render_ms;  // means over the repeats
    };
    std::vector<Split> cpu_split;
    for (const Edit& e : edits) {
      if (projector_only && !projector.empty()) break;
      ca::GpuEvalTimings parts;
      const double gpu_ms = median_ms(repeats, [&](int r) {
        e.apply(r);
        if (e.light)
          gpu.set_light(ca::make_light_state(model, dome, day, materials));
        else
          gpu.set_materials(materials);
        gpu.update();
        parts = gpu.timings();
        renderer.render(camera, width, height, settings);
      });
      const double full_ms = median_ms(repeats, [&](int r) {
        e.apply(r);
        gpu.set_light(ca::make_light_state(model, dome, day, materials));
        gpu.set_materials(materials);
        gpu.update(ca::UpdateMode::Full);
        renderer.render(camera, width, height, settings);
      });
      ca::LightState light = ca::make_light_state(model, dome, day, materials);
      double update_sum = 0, render_sum = 0;
      const double cpu_pixels_ms = median_ms(repeats, [&](int r) {
        e.apply(r);
        const double s0 = now_ms();
        if (e.light) light = ca::make_light_state(model, dome, day, materials);
        cpu_display.update(materials, light);
        const double s1 = now_ms();
        cpu_renderer.render(camera, width, height, settings);
        update_sum += s1 - s0;
        render_sum += now_ms() - s1;
      });
      cpu_split.push_back({e.name, update_sum / repeats, render_sum / repeats});
      const double cpu_ms = median_ms(repeats, [&](int r) {
        e.apply(r);
        if (e.light) light = ca::make_light_state(model, dome, day, materials);
        ca::evaluate(model, materials, light);
      });
      const double ref_ms = median_ms(std::min(repeats, 3), [&](int r) {
        e.apply(r);
        if (e.light) light = ca::make_light_state(model, dome, day, materials);
        ca::reference_solve(model, materials, light);
      });
      std::printf("%-14s %9.1f ms %9.1f ms %7.1f ms %7.1f ms %7.1f ms %9.1f ms %9.1f ms %9.1f ms\n",
                  e.name, gpu_ms, full_ms, parts.light_ms, parts.material_ms, parts.transport_ms,
                  cpu_pixels_ms, cpu_ms, ref_ms);
    }

    // Where the CPU path's time goes: the display values (light state, evaluation, the
    // per-patch sun taken out, upload) and the drawing (the sun's maps when the sun moved,
    // the passes, the display model from the read-back pixels, the image read back).
    for (const Split& s : cpu_split)
      std::printf("cpu->pixels %-9s display values %.1f ms, render %.1f ms (means)\n", s.name,
                  s.values_ms, s.render_ms);

    // One frame without an edit (draw, display model from the read-back pixels, read-back of
    // the image), per display model.
    for (ca::DisplayMode mode : {ca::DisplayMode::Perceived, ca::DisplayMode::Photographic}) {
      if (projector_only && !projector.empty()) break;
      ca::RenderSettings s;
      s.display = mode;
      const double frame_ms =
          median_ms(repeats, [&](int) { cpu_renderer.render(camera, width, height, s); });
      std::printf("frame %dx%d, %s display: %.1f ms\n", width, height, ca::display_mode_name(mode),
                  frame_ms);
    }

    // The projector image after a material edit, ready (glFinish; no PNG written): the old
    // path (read-back, compensation on the CPU, the patch-level sun) against the GPU passes
    // (viewer/projector_gpu.h), from the GPU evaluator and from the viewer's CPU display path
    // (what ca-view's projector window uses on a software OpenGL), in the same run.
    if (!projector.empty()) {
      const ca::ProjectorCalibration cal = ca::load_projector_calibration(projector);
      const ca::ProjectorView view(headless.tables(), cal, renderer);
      const ca::SurfaceReflectance surface = ca::SurfaceReflectance::load(
          "", headless.tables(), cal.intrinsics.width, cal.intrinsics.height);
      const ca::ProjectorSettings projector_settings;
      ca::GpuProjector gpu_projector(view, surface);
      double read_ms = 0, compensate_ms = 0, compensate_cpu_ms = 0;
      const double old_ms = median_ms(repeats, [&](int r) {
        material_edit(r);
        gpu.set_materials(materials);
        gpu.update();
        const auto t1 = Clock::now();
        const ca::Evaluation e = gpu.read_back();
        const auto t2 = Clock::now();
        const std::clock_t c2 = std::clock();
        const ca::ProjectorFrame frame =
            ca::compensate_projector(view, e, surface, projector_settings);
        compensate_cpu_ms = 1000.0 * double(std::clock() - c2) / CLOCKS_PER_SEC;
        const auto t3 = Clock::now();
        read_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
        compensate_ms = std::chrono::duration<double, std::milli>(t3 - t2).count();
        (void)frame;
      });
      gpu_projector.update(gpu, renderer, projector_settings);  // the sun's factor, once
      const double gpu_ms = median_ms(repeats, [&](int r) {
        material_edit(r);
        gpu.set_materials(materials);
        gpu.update();
        gpu_projector.update(gpu, renderer, projector_settings);
        CA_GL(glFinish());
      });
      const double gpu_pass_ms = median_ms(repeats, [&](int) {
        gpu_projector.update(gpu, renderer, projector_settings);
        CA_GL(glFinish());
      });
      gpu_projector.set_profiling(true);
      gpu_projector.update(gpu, renderer, projector_settings);
      const ca::ProjectorTimings parts = gpu_projector.timings();
      gpu_projector.set_profiling(false);
      const ca::ProjectorView cpu_view(headless.tables(), cal, cpu_renderer);
      ca::GpuProjector cpu_projector(cpu_view, surface);
      ca::LightState light = ca::make_light_state(model, dome, day, materials);
      cpu_projector.update(cpu_display, cpu_renderer, projector_settings);
      const double cpu_fed_ms = median_ms(repeats, [&](int r) {
        material_edit(r);
        cpu_display.update(materials, light);
        cpu_projector.update(cpu_display, cpu_renderer, projector_settings);
        CA_GL(glFinish());
      });
      std::printf(
          "projector %dx%d after a material edit, image ready (medians of %d):\n"
          "  old: GPU evaluation, read-back, compensation on the CPU: %.1f ms (last run: read-back "
          "%.1f ms, compensation %.1f ms, %.1f ms of CPU time)\n"
          "  new: GPU evaluation, projector passes on the GPU: %.1f ms (the passes alone %.1f ms)\n"
          "  new: the viewer's CPU display path (CPU evaluation, upload), projector passes on the "
          "GPU: %.1f ms\n"
          "  the passes by part (one profiled run, wall ms, glFinish between): sun check %.1f ms, "
          "designed "
          "radiance %.1f ms, fit %.1f ms, compensation %.1f ms, copy %.1f ms\n",
          cal.intrinsics.width, cal.intrinsics.height, repeats, old_ms, read_ms, compensate_ms,
          compensate_cpu_ms, gpu_ms, gpu_pass_ms, cpu_fed_ms, parts.sun_ms, parts.designed_ms,
          parts.fit_ms, parts.compensate_ms, parts.copy_ms);
    }

    if (projector_only && !projector.empty()) return ca::kExitOk;
    // Accuracy of both precisions against the CPU evaluator.
    const ca::LightState light = ca::make_light_state(model, dome, day, materials);
    const ca::Evaluation cpu = ca::evaluate(model, materials, light);
    for (ca::GpuPrecision p : {ca::GpuPrecision::Double, ca::GpuPrecision::Float}) {
      ca::GpuEvaluator g(gpu_model, p);
      g.set_materials(materials);
      g.set_light(light);
      g.set_profiling(true);
      g.update();
      const double ms = g.timings().total_ms;
      std::printf("%s accumulation: max relative error vs CPU %.2e, full evaluation %.1f ms\n",
                  p == ca::GpuPrecision::Double ? "double" : "float ", max_rel(g.read_back(), cpu),
                  ms);
    }
    return ca::kExitOk;
  });
}
