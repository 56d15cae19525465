// bench-tradeoff: the speed/accuracy trade of docs/tradeoff.md in one run. Sweeps the knobs (one at
// a time around the default preset) and the presets over the Cornell box, the window room
// and a procedural storey; measures precompute time and memory, file size, terms, CPU (and
// GPU) time per material and sky edit, and the evaluation error against the exact solve;
// writes tradeoff.md and two plots with the Pareto fronts.
//
//   bench-tradeoff --out docs            the full sweep (about 20 min on 2 cores)
//   bench-tradeoff --quick --out /tmp/t   a smoke test (under a minute)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "bench/tradeoff_sweep.h"
#include "common/base/error.h"
#include "common/base/tool_main.h"

namespace {

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int k = 0; k < argc; ++k) s += (k ? " " : "") + std::string(argv[k]);
  return s;
}

std::string now() {
  const std::time_t t = std::time(nullptr);
  char text[64];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M %Z", std::localtime(&t));
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Sweeps the precompute knobs and presets over three scenes and writes the measured "
      "speed/accuracy trade (Markdown table, two PNG plots with the Pareto fronts)."};
  std::string out = "docs", examples = CA_SOURCE_DIR "/examples";
  bool quick = false, no_gpu = false;
  int cases = 8, storey_cases = 4, storey_rooms = 18;
  ca::SweepOptions options;
  options.precompute_exe = CA_PRECOMPUTE_EXE;
  options.work_dir = std::filesystem::temp_directory_path() / "bench-tradeoff";
  app.add_option("--out", out, "folder for tradeoff.md and tradeoff-*.png")->capture_default_str();
  app.add_flag("--quick", quick,
               "a tiny sweep (draft-sized precomputes, 2 cases, a 2-room storey): a smoke test");
  app.add_option("--cases", cases, "random material + daylight choices per small scene")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--storey-cases", storey_cases, "choices on the storey")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--storey-rooms", storey_rooms, "rooms of the storey (18: 52,808 patches)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--examples", examples, "folder holding cornell-box/ and window-room/")
      ->capture_default_str();
  app.add_option("--precompute", options.precompute_exe, "the ca-precompute executable")
      ->capture_default_str();
  app.add_option("--work", options.work_dir, "folder for the .h5 files, reports and logs")
      ->capture_default_str();
  app.add_option("--threads", options.threads, "ca-precompute --threads (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-gpu", no_gpu, "skip the GpuEvaluator (EGL/llvmpipe) edit timings");
  app.add_option("--gpu-cases", options.gpu_cases, "at most this many cases on the GPU")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_flag("--keep-files", options.keep_files, "keep the .h5 files in --work");
  app.add_option("--repeats", options.repeats, "CPU runs per edit (the fastest counts)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  std::vector<std::string> scenes = {"cornell-box", "window-room", "storey"};
  app.add_option("--scenes", scenes, "only these scenes (cornell-box, window-room, storey)")
      ->delimiter(',')
      ->check(CLI::IsMember({"cornell-box", "window-room", "storey"}));
  return ca::tool_main("bench-tradeoff", app, argc, argv, [&] {
    options.gpu = !no_gpu;
    if (!std::filesystem::is_regular_file(options.precompute_exe))
      throw ca::InputError("--precompute: no executable at " + options.precompute_exe.string());
    std::filesystem::create_directories(options.work_dir);
    const int rooms = quick ? 2 : storey_rooms;
    const ca::SweepScenePaths paths{std::filesystem::path(examples) / "cornell-box" / "scene.json",
                                    std::filesystem::path(examples) / "window-room" / "scene.json",
                                    ca::write_storey_scene(rooms, options.work_dir)};
    std::vector<ca::SweepScene> plan;
    for (ca::SweepScene& s : ca::sweep_plan(quick ? ca::SweepSize::Quick : ca::SweepSize::Full,
                                            paths, cases, storey_cases))
      if (std::find(scenes.begin(), scenes.end(), s.name) != scenes.end())
        plan.push_back(std::move(s));
    ca::TradeoffRun run;
    run.repeats = options.repeats;
    run.gpu_cases = options.gpu_cases;
    run.command = command_line(argc, argv);
    run.started = now();
    std::vector<ca::SweepRow> rows = ca::run_sweep(plan, options, &run, std::cout);
    for (const ca::SweepScene& s : plan)
      run.scene_notes.push_back(
          s.name + ": " + s.scene_file.string() + ", " + std::to_string(s.cases) +
          " random choices (seed " + std::to_string(options.seed) + ")" +
          (s.name == "storey" ? ", " + std::to_string(rooms) +
                                    " rooms from ca::storey_example (ca-examples --storey " +
                                    std::to_string(rooms) + ")"
                              : ""));
    ca::write_tradeoff_outputs(rows, run, out);
    std::cout << "wrote " << out << "/tradeoff.md and its plots in " << run.wall_seconds / 60
              << " min\n";
    return ca::kExitOk;
  });
}
