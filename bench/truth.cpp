// bench-truth: the physical error of the presets. Each preset is precomputed and evaluated
// (the library behind ca-precompute and ca-eval) on examples/window-room and
// examples/cornell-box, with a work-plane grid of sensors added, and compared with
// ca-pathtrace (docs/pathtrace.md) at the sensors and at probe points spread over every
// surface, under CIE skies 1, 5 and 12 with and without the sun. Prints the table and writes
// it as markdown (--out); docs/truth.md is one run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "bench/truth_compare.h"
#include "common/base/error.h"
#include "common/base/tool_main.h"
#include "common/evaluation/variant.h"
#include "common/light/sun.h"
#include "precompute/precompute.h"

namespace {

struct Options {
  std::string source = CA_SOURCE_DIR, out_md, probe_detail, date = "2026-06-21", time = "15:00",
              grid = "5x5";
  std::vector<std::string> scenes = {"window-room", "cornell-box"};
  std::vector<std::string> presets = {"draft", "default", "final"};
  std::vector<int> skies = {1, 5, 12};
  ca::bench::TruthSettings truth;
  int probes = 200, per_material = 8;
  double height = 0.85;

  void add_flags(CLI::App& app) {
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
    app.add_option("--sensor-error", truth.sensor_error, "truth's relative stderr at sensors")
        ->capture_default_str();
    app.add_option("--probe-error", truth.probe_error, "truth's relative stderr at probes")
        ->capture_default_str();
    app.add_option("--threads", truth.threads, "0: all cores")->capture_default_str();
    app.add_option("--out", out_md, "write the table as markdown");
    app.add_option("--probe-detail", probe_detail,
                   "write every compared probe (truth, model, patch) as CSV");
  }
};

struct PresetRun {
  std::string preset;
  ca::Model model;
  double seconds = 0;
  std::vector<int> probe_patch;
};

// Per-material bias lines of every row, for the second table.
std::string bias_rows;
// The --probe-detail CSV.
std::string detail_rows =
    "scene,light,preset,probe,material,x,y,z,patch,truth_cdm2,model_cdm2,ratio,de00\n";

std::string row(const char* format, auto... values) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, values...);
  return buf;
}

constexpr const char* kTableHeader =
    "| scene | light | preset | patches | precompute s | sensors | E median % | E max % | probes "
    "| ΔE00 p50 | p95 | max (probe) | truth: stderr median %, ΔE00 p95 | truth s (sensors + "
    "probes) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

// The example with its sensors and the work-plane grid.
ca::Scene scene_with_work_plane(const Options& o, const std::string& name) {
  int nx = 0, ny = 0;
  if (std::sscanf(o.grid.c_str(), "%dx%d", &nx, &ny) != 2 || nx < 1 || ny < 1)
    throw ca::InputError("--grid: expected NXxNY, got \"" + o.grid + "\"");
  ca::Scene scene = ca::load_scene(o.source + "/examples/" + name + "/scene.json");
  const auto plane = ca::bench::work_plane_sensors(scene, "floor", o.height, nx, ny);
  scene.sensors.insert(scene.sensors.end(), plane.begin(), plane.end());
  return scene;
}

std::vector<PresetRun> precompute_presets(const Options& o, const ca::Scene& scene,
                                          const std::vector<ca::pathtrace::Probe>& probes) {
  std::vector<PresetRun> runs;
  for (const std::string& preset : o.presets) {
    PresetRun r;
    r.preset = preset;
    const auto t0 = std::chrono::steady_clock::now();
    r.model =
        ca::run_precompute(scene, ca::PrecomputeSettings::preset_named(preset), nullptr).model;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.probe_patch = ca::bench::probe_patches(r.model, probes);
    std::cerr << "  " << preset << ": " << r.model.patch_count() << " patches, " << r.seconds
              << " s\n";
    runs.push_back(std::move(r));
  }
  return runs;
}

ca::Daylight daylight_of(const Options& o, const ca::Scene& scene, const ca::bench::Condition& c) {
  ca::LightChoice choice;
  choice.sky_type = c.sky;
  choice.site = scene.site;
  choice.date = ca::parse_date(o.date);
  choice.time = ca::parse_time(o.time);
  choice.sun = c.sun && !c.lamps_only;
  if (c.lamps_only) choice.diffuse_lx = 1e-3;
  return choice.daylight();
}

// The rows of one scene under one light: the truth once, every preset against it.
std::string measure(const Options& o, const std::string& name, const ca::Scene& scene,
                    const std::vector<ca::pathtrace::Probe>& probes,
                    const std::vector<PresetRun>& runs, const ca::bench::Condition& condition) {
  const ca::Daylight day = daylight_of(o, scene, condition);
  const ca::bench::Truth truth = ca::bench::trace_truth(scene, probes, day, o.truth, nullptr);
  std::string rows;
  for (const PresetRun& r : runs) {
    const ca::MaterialState materials = ca::MaterialState::defaults(r.model);
    const ca::Evaluation e =
        ca::evaluate(r.model, materials, ca::make_light_state(r.model, day, materials));
    const ca::bench::Errors err =
        ca::bench::compare_to_truth(r.model, e, r.probe_patch, probes, truth);
    const std::string line =
        row("| %s | %s | %s | %zu | %.1f | %d | %.2f | %.2f | %d | %.2f | %.2f | %.2f (%s) | "
            "%.2f, %.2f | %.1f + %.1f |\n",
            name.c_str(), condition.label().c_str(), r.preset.c_str(), r.model.patch_count(),
            r.seconds, err.sensors, err.sensor_median, err.sensor_max, err.probes, err.de_p50,
            err.de_p95, err.de_max, err.worst_probe.c_str(), err.noise_sensor, err.noise_de_p95,
            truth.sensor_seconds, truth.probe_seconds);
    std::cout << line << std::flush;
    std::cerr << row("    worst probe %s at %.3f %.3f %.3f: truth %.4g cd/m2, %s %.4g\n",
                     err.worst_probe.c_str(), err.worst_position.x, err.worst_position.y,
                     err.worst_position.z, err.worst_truth, r.preset.c_str(), err.worst_model);
    std::string bias = "    Y_model / Y_truth - 1 per material, mean / median:";
    for (const ca::bench::Errors::Bias& b : err.material_bias)
      bias += row(" %s %+.1f / %+.1f %%", b.material.c_str(), b.mean, b.median);
    std::cerr << bias << "\n";
    bias_rows += "| " + name + " | " + condition.label() + " | " + r.preset + " |" +
                 bias.substr(bias.find(':') + 1) + " |\n";
    rows += line;
    for (const ca::bench::Errors::Probe& p : err.compared) {
      const ca::pathtrace::Probe& at = probes[p.index];
      detail_rows +=
          row("%s,\"%s\",%s,%s,%s,%.4f,%.4f,%.4f,%d,%.6g,%.6g,%.5f,%.3f\n", name.c_str(),
              condition.label().c_str(), r.preset.c_str(), at.name.c_str(),
              r.model.materials[r.model.patch_material[p.patch]].name.c_str(), at.position.x,
              at.position.y, at.position.z, p.patch, p.truth, p.model, p.model / p.truth, p.de);
    }
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Physical error of the presets against ca-pathtrace (docs/pathtrace.md)."};
  Options o;
  o.add_flags(app);
  return ca::tool_main("bench-truth", app, argc, argv, [&] {
    std::string md = kTableHeader;
    std::cout << kTableHeader;
    for (const std::string& name : o.scenes) {
      const ca::Scene scene = scene_with_work_plane(o, name);
      const auto probes = ca::bench::surface_probes(scene, o.probes, o.per_material, 3);
      std::cerr << name << ": " << scene.sensors.size() << " sensors, " << probes.size()
                << " probes\n";
      const std::vector<PresetRun> runs = precompute_presets(o, scene, probes);
      for (const int sky : o.skies)
        for (const bool sun : {false, true})
          md += measure(o, name, scene, probes, runs, ca::bench::Condition{sky, sun, false});
      const bool lamps =
          !scene.lights.empty() ||
          std::any_of(scene.materials.begin(), scene.materials.end(),
                      [](const ca::Material& m) { return m.kind == ca::MaterialKind::Emitter; });
      if (lamps) md += measure(o, name, scene, probes, runs, ca::bench::Condition{12, false, true});
    }
    md +=
        "\n| scene | light | preset | Y_model / Y_truth − 1 at the probes per material, mean / "
        "median "
        "|\n"
        "|---|---|---|---|\n" +
        bias_rows;
    if (!o.out_md.empty()) std::ofstream(o.out_md) << md;
    if (!o.probe_detail.empty()) {
      std::ofstream(o.probe_detail) << detail_rows;
      std::cerr << "probe detail: " << std::count(detail_rows.begin(), detail_rows.end(), '\n') - 1
                << " probes written to " << o.probe_detail << "\n";
    }
    return ca::kExitOk;
  });
}
