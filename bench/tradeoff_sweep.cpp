#include "bench/tradeoff_sweep.h"

#include <chrono>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <thread>

#include "bench/child_process.h"
#include "bench/tradeoff_gpu.h"
#include "bench/tradeoff_plot.h"
#include "common/base/error.h"
#include "common/file/atomic_write.h"
#include "common/file/model_file.h"
#include "common/scene/example_scenes.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

std::array<double, 3> load_average() {
  std::ifstream in("/proc/loadavg");
  std::array<double, 3> load{};
  in >> load[0] >> load[1] >> load[2];
  return load;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

std::string slug(const std::string& name) {
  std::string s;
  for (char c : name) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
  return s;
}

std::string tail_of(const fs::path& log) {
  std::ifstream in(log);
  std::ostringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  return text.size() > 2000 ? text.substr(text.size() - 2000) : text;
}

struct Precomputed {
  fs::path file;
  ChildRun child;
  nlohmann::json report;
};

Precomputed precompute(const SweepScene& scene, const SweepSetting& setting,
                       const SweepOptions& options) {
  const fs::path dir = options.work_dir / scene.name;
  fs::create_directories(dir);
  Precomputed p;
  p.file = dir / (slug(setting.name) + ".h5");
  const fs::path report = dir / (slug(setting.name) + ".report.json");
  const fs::path log = dir / (slug(setting.name) + ".log");
  fs::remove(log);
  std::vector<std::string> argv = {options.precompute_exe.string(),
                                   scene.scene_file.string(),
                                   "-o",
                                   p.file.string(),
                                   "--report",
                                   report.string(),
                                   "-q",
                                   "--preset",
                                   setting.preset};
  argv.insert(argv.end(), setting.flags.begin(), setting.flags.end());
  if (options.threads > 0) argv.insert(argv.end(), {"--threads", std::to_string(options.threads)});
  p.child = run_child(argv, log);
  if (p.child.exit_code != 0)
    throw InputError(scene.name + ", " + setting.name + ": ca-precompute exited with " +
                     std::to_string(p.child.exit_code) + "; its log " + log.string() + " ends:\n" +
                     tail_of(log));
  std::ifstream in(report);
  p.report = nlohmann::json::parse(in);
  return p;
}

SweepRow measure_row(const SweepScene& scene, const SweepSetting& setting, const Precomputed& p,
                     const SweepOptions& options, GpuEditTimer* gpu) {
  const Model model = read_model(p.file);
  SweepRow row;
  row.scene = scene.name;
  row.setting = setting.name;
  row.knob = setting.knob;
  row.preset = setting.is_preset();
  row.file_of = setting.file_of;
  row.patches = model.patch_count();
  row.precompute_s = p.child.wall_seconds;
  row.precompute_cpu_s = p.child.cpu_seconds;
  row.peak_rss_bytes = p.child.peak_rss_bytes;
  row.file_bytes = fs::file_size(p.file);
  const double patches = static_cast<double>(std::max<std::size_t>(row.patches, 1));
  row.terms_per_patch = p.report["terms_per_patch"]["total"].get<double>() / patches;
  row.terms_per_patch_max = p.report["terms_per_patch"]["max"].get<int>();
  row.transport_per_patch = static_cast<double>(model.patch_transport.entries.size()) / patches;
  row.sky_entries_per_patch =
      static_cast<double>(model.equations.patches.sky_entries.size()) / patches;

  EvaluationOptions eval_options;
  eval_options.tail_closure = setting.tail_closure;
  eval_options.threads = 1;  // one core: steadier under load than two shared ones
  const std::vector<EvalCase> cases = random_cases(model, scene.cases, options.seed);
  row.eval = measure_evaluation(model, cases, eval_options, options.repeats);
  if (gpu) {
    const std::vector<EvalCase> few(
        cases.begin(), cases.begin() + std::min<std::ptrdiff_t>(options.gpu_cases, scene.cases));
    row.gpu = gpu->measure(p.file, model, few, eval_options);
  }
  return row;
}

std::string row_line(const SweepRow& r) {
  char text[256];
  std::snprintf(text, sizeof text,
                "%-12s %-26s %6zu patches  precompute %6.1f s  %6.0f MB  file %6.1f MB  "
                "material %7.1f ms  sky %7.1f ms  dE00 max %.3g p95 %.3g  E %.2e",
                r.scene.c_str(), r.setting.c_str(), r.patches, r.precompute_s,
                static_cast<double>(r.peak_rss_bytes) / 1e6,
                static_cast<double>(r.file_bytes) / 1e6, r.eval.material_edit_ms,
                r.eval.sky_edit_ms, r.eval.max_delta_e, r.eval.p95_delta_e,
                r.eval.max_relative_illuminance);
  std::string line = text;
  if (r.gpu) {
    std::snprintf(text, sizeof text, "  gpu %.0f / %.0f ms", r.gpu->material_edit_ms,
                  r.gpu->sky_edit_ms);
    line += text;
  }
  return line;
}

std::unique_ptr<GpuEditTimer> make_gpu_timer(bool wanted, std::string* note) {
  if (!wanted) {
    *note = "not measured (--no-gpu)";
    return nullptr;
  }
  try {
    auto timer = std::make_unique<GpuEditTimer>();
    *note = timer->renderer();
    return timer;
  } catch (const std::exception& e) {
    *note = std::string("none (") + e.what() + ")";
    return nullptr;
  }
}

std::vector<PlotPanel> panels(const std::vector<SweepRow>& rows, bool size) {
  std::vector<PlotPanel> out;
  for (const SweepRow& r : rows) {
    if (out.empty() || out.back().title != r.scene) out.push_back({r.scene, {}});
    const double x = size ? static_cast<double>(r.file_bytes) / 1e6 : r.eval.material_edit_ms;
    out.back().points.push_back(
        {x, r.eval.max_delta_e, r.setting, r.preset, size ? r.front_size : r.front_time});
  }
  return out;
}

std::string kept_text(const fs::path& page) {
  std::ifstream in(page);
  if (!in) return {};
  std::ostringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  const std::size_t at = text.find(kGeneratedEnd);
  if (at == std::string::npos) return {};
  const std::size_t next = text.find('\n', at);
  return next == std::string::npos ? std::string() : text.substr(next + 1);
}

}  // namespace

fs::path write_storey_scene(int rooms, const fs::path& work_dir) {
  const ExampleScene storey = storey_example(rooms);
  const fs::path folder = work_dir / storey.name;
  write_example(storey, folder);
  return folder / "scene.json";
}

std::vector<SweepRow> run_sweep(const std::vector<SweepScene>& plan, const SweepOptions& options,
                                TradeoffRun* run, std::ostream& log) {
  const auto t0 = std::chrono::steady_clock::now();
  run->load_start = load_average();
  run->load_min = run->load_max = run->load_start[0];
  run->machine =
      std::to_string(std::thread::hardware_concurrency()) + " hardware threads, " + cpu_model();
  std::unique_ptr<GpuEditTimer> gpu = make_gpu_timer(options.gpu, &run->gpu);
  log << "GPU: " << run->gpu << "\n";
  std::vector<SweepRow> rows;
  for (const SweepScene& scene : plan) {
    std::vector<std::pair<std::string, Precomputed>> done;
    for (const SweepSetting& setting : scene.settings) {
      const double load = load_average()[0];
      run->load_min = std::min(run->load_min, load);
      run->load_max = std::max(run->load_max, load);
      const Precomputed* source = nullptr;
      if (!setting.file_of.empty()) {
        for (const auto& [name, p] : done)
          if (name == setting.file_of) source = &p;
        CA_CHECK(source != nullptr);
      } else {
        done.emplace_back(setting.name, precompute(scene, setting, options));
        source = &done.back().second;
      }
      rows.push_back(measure_row(scene, setting, *source, options, gpu.get()));
      log << row_line(rows.back()) << std::endl;
    }
    if (!options.keep_files)
      for (const auto& [name, p] : done) fs::remove(p.file);
  }
  run->load_end = load_average();
  run->wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rows;
}

void write_tradeoff_outputs(std::vector<SweepRow> rows, const TradeoffRun& run,
                            const fs::path& out_dir) {
  fs::create_directories(out_dir);
  mark_pareto_fronts(&rows);
  const fs::path page = out_dir / "tradeoff.md";
  const std::string kept = kept_text(page);
  write_file_atomically(page,
                        [&](std::ostream& out) { out << tradeoff_markdown(rows, run, kept); });
  write_tradeoff_plot(out_dir / "tradeoff-error-vs-time.png",
                      "Evaluation error against CPU time per material edit (Pareto front in red)",
                      "CPU material edit, ms", "max ΔE00 vs exact", panels(rows, false));
  write_tradeoff_plot(out_dir / "tradeoff-error-vs-size.png",
                      "Evaluation error against file size (Pareto front in red)", "file size, MB",
                      "max ΔE00 vs exact", panels(rows, true));
}

}  // namespace ca
