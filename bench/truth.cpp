// bench-truth: the physical error of the presets. Each preset is precomputed and evaluated
// (the library behind ca-precompute and ca-eval) on examples/window-room and
// examples/cornell-box, with a work-plane grid of sensors added, and compared with
// ca-pathtrace (docs/pathtrace.md) at the sensors and at probe points spread over every
// surface, under CIE skies 1, 5 and 12 with and without the sun. Prints the table and writes
// it as markdown (--out).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "bench/truth_compare.h"
#include "common/error.h"
#include "common/sun.h"
#include "common/variant.h"
#include "precompute/precompute.h"

namespace {

struct PresetRun {
  std::string preset;
  ca::Model model;
  double seconds = 0;
  std::vector<int> probe_patch;
};

std::string row(const char* format, auto... values) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, values...);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Physical error of the presets against ca-pathtrace (docs/pathtrace.md)."};
  std::string source = CA_SOURCE_DIR, out_md, date = "2026-06-21", time = "15:00", grid = "5x5";
  std::vector<std::string> scenes = {"window-room", "cornell-box"};
  std::vector<std::string> presets = {"draft", "default", "final"};
  std::vector<int> skies = {1, 5, 12};
  ca::bench::TruthSettings truth_settings;
  int probes = 200, per_material = 8;
  double height = 0.85;
  app.add_option("--source", source, "project root (examples/ below it)")->capture_default_str();
  app.add_option("--scenes", scenes, "example scenes")->capture_default_str();
  app.add_option("--presets", presets, "precompute presets")->capture_default_str();
  app.add_option("--skies", skies, "CIE sky types")->capture_default_str();
  app.add_option("--date", date, "local date at the scene's site")->capture_default_str();
  app.add_option("--time", time, "local time")->capture_default_str();
  app.add_option("--grid", grid, "work-plane sensors NXxNY")->capture_default_str();
  app.add_option("--height", height, "work plane above the floor, m")->capture_default_str();
  app.add_option("--probes", probes, "probe points per scene (by area)")->capture_default_str();
  app.add_option("--per-material", per_material, "at least this many per material")
      ->capture_default_str();
  app.add_option("--sensor-error", truth_settings.sensor_error, "truth's relative stderr")
      ->capture_default_str();
  app.add_option("--probe-error", truth_settings.probe_error, "truth's relative stderr")
      ->capture_default_str();
  app.add_option("--threads", truth_settings.threads, "0: all cores")->capture_default_str();
  app.add_option("--out", out_md, "write the table as markdown");
  CLI11_PARSE(app, argc, argv);
  try {
    int nx = 0, ny = 0;
    if (std::sscanf(grid.c_str(), "%dx%d", &nx, &ny) != 2 || nx < 1 || ny < 1)
      throw ca::InputError("--grid: expected NXxNY, got \"" + grid + "\"");
    const ca::LocalDate local_date = ca::parse_date(date);
    const ca::LocalTime local_time = ca::parse_time(time);
    std::ostringstream md;
    md << "| scene | light | preset | patches | precompute s | sensors | E median % | E max % "
          "| probes | ΔE00 p50 | p95 | max (probe) | truth: stderr median %, ΔE00 p95 | truth s "
          "(sensors + probes) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const std::string& name : scenes) {
      ca::Scene scene = ca::load_scene(source + "/examples/" + name + "/scene.json");
      const auto plane = ca::bench::work_plane_sensors(scene, "floor", height, nx, ny);
      scene.sensors.insert(scene.sensors.end(), plane.begin(), plane.end());
      const auto probe_points = ca::bench::surface_probes(scene, probes, per_material, 3);
      std::cerr << name << ": " << scene.sensors.size() << " sensors, " << probe_points.size()
                << " probes\n";
      std::vector<PresetRun> runs;
      for (const std::string& preset : presets) {
        PresetRun r;
        r.preset = preset;
        const auto t0 = std::chrono::steady_clock::now();
        r.model =
            ca::run_precompute(scene, ca::PrecomputeSettings::preset_named(preset), nullptr).model;
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        r.probe_patch = ca::bench::probe_patches(r.model, probe_points);
        std::cerr << "  " << preset << ": " << r.model.patch_count() << " patches, " << r.seconds
                  << " s\n";
        runs.push_back(std::move(r));
      }
      for (const int sky : skies) {
        for (const bool sun : {false, true}) {
          const ca::bench::Condition condition{sky, sun};
          ca::LightChoice choice;
          choice.sky_type = sky;
          choice.site = scene.site;
          choice.date = local_date;
          choice.time = local_time;
          choice.sun = sun;
          const ca::Daylight day = choice.daylight();
          const ca::bench::Truth truth =
              ca::bench::trace_truth(scene, probe_points, day, truth_settings, nullptr);
          for (const PresetRun& r : runs) {
            const ca::MaterialState materials = ca::MaterialState::defaults(r.model);
            const ca::LightState light = ca::make_light_state(r.model, day, materials);
            const ca::Evaluation e = ca::evaluate(r.model, materials, light);
            const ca::bench::Errors err =
                ca::bench::compare_to_truth(e, r.probe_patch, probe_points, truth);
            const std::string line = row(
                "| %s | %s | %s | %zu | %.1f | %d | %.2f | %.2f | %d | %.2f | %.2f | %.2f (%s) | "
                "%.2f, %.2f | %.1f + %.1f |\n",
                name.c_str(), condition.label().c_str(), r.preset.c_str(), r.model.patch_count(),
                r.seconds, err.sensors, err.sensor_median, err.sensor_max, err.probes, err.de_p50,
                err.de_p95, err.de_max, err.worst_probe.c_str(), err.noise_sensor, err.noise_de_p95,
                truth.sensor_seconds, truth.probe_seconds);
            std::cout << line << std::flush;
            md << line;
          }
        }
      }
    }
    if (!out_md.empty()) std::ofstream(out_md) << md.str();
    return 0;
  } catch (const ca::InputError& e) {
    std::cerr << "bench-truth: " << e.what() << "\n";
    return 1;
  }
}
