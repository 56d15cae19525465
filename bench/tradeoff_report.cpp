#include "bench/tradeoff_report.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

namespace ca {

const char* const kGeneratedEnd =
    "<!-- end of the generated part: bench-tradeoff keeps what follows this line -->";

namespace {

std::string format(const char* pattern, double v) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, v);
  return text;
}

std::string mb(std::uint64_t bytes) { return format("%.1f", static_cast<double>(bytes) / 1e6); }

bool dominates(const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return a[0] <= b[0] && a[1] <= b[1] && (a[0] < b[0] || a[1] < b[1]);
}

std::array<double, 2> time_point(const SweepRow& r) {
  return {r.eval.material_edit_ms, r.eval.max_delta_e};
}
std::array<double, 2> size_point(const SweepRow& r) {
  return {static_cast<double>(r.file_bytes), r.eval.max_delta_e};
}

std::vector<std::string> scenes_in_order(const std::vector<SweepRow>& rows) {
  std::vector<std::string> names;
  for (const SweepRow& r : rows)
    if (std::find(names.begin(), names.end(), r.scene) == names.end()) names.push_back(r.scene);
  return names;
}

std::string table_row(const SweepRow& r) {
  std::ostringstream o;
  const std::string name = r.preset ? "**" + r.setting + "**" : r.setting;
  o << "| " << name << " | " << r.patches << " | ";
  if (r.file_of.empty())
    o << format("%.1f", r.precompute_s) << " (" << format("%.1f", r.precompute_cpu_s) << ") | "
      << mb(r.peak_rss_bytes) << " | ";
  else
    o << "(" << r.file_of << "'s file) | | ";
  o << mb(r.file_bytes) << " | " << format("%.2f", r.terms_per_patch) << " / "
    << r.terms_per_patch_max << " | " << format("%.0f", r.transport_per_patch) << " | "
    << format("%.0f", r.sky_entries_per_patch) << " | " << format("%.1f", r.eval.material_edit_ms)
    << " | " << format("%.1f", r.eval.sky_edit_ms) << " | ";
  if (r.gpu)
    o << format("%.0f", r.gpu->material_edit_ms) << " | " << format("%.0f", r.gpu->sky_edit_ms)
      << " | ";
  else
    o << "– | – | ";
  o << format("%.1f", r.eval.reference_ms) << " | " << format("%.3g", r.eval.max_delta_e) << " | "
    << format("%.3g", r.eval.p95_delta_e) << " | "
    << format("%.2e", r.eval.max_relative_illuminance) << " | " << (r.front_time ? "t" : "")
    << (r.front_time && r.front_size ? " " : "") << (r.front_size ? "s" : "") << " |\n";
  return o.str();
}

// "draft: on both fronts" or which settings dominate it, with their numbers.
std::string preset_verdict(const SweepRow& p, const std::vector<const SweepRow*>& scene_rows) {
  std::ostringstream o;
  o << "- **" << p.setting << "**: ";
  if (p.front_time && p.front_size) {
    o << "on both fronts.\n";
    return o.str();
  }
  auto list = [&](const char* what, auto point, auto unit) {
    std::vector<const SweepRow*> by;
    for (const SweepRow* r : scene_rows)
      if (r != &p && dominates(point(*r), point(p))) by.push_back(r);
    std::sort(by.begin(), by.end(), [](const SweepRow* a, const SweepRow* b) {
      return a->eval.max_delta_e < b->eval.max_delta_e;
    });
    o << "dominated on " << what << " (own: max ΔE00 " << format("%.3g", p.eval.max_delta_e) << ", "
      << unit(p) << ") by";
    for (std::size_t k = 0; k < std::min<std::size_t>(by.size(), 4); ++k)
      o << (k ? "; " : " ") << by[k]->setting << " (" << format("%.3g", by[k]->eval.max_delta_e)
        << ", " << unit(*by[k]) << ")";
    if (by.size() > 4) o << "; and " << by.size() - 4 << " more";
    o << ". ";
  };
  auto ms = [](const SweepRow& r) { return format("%.1f ms", r.eval.material_edit_ms); };
  auto size = [](const SweepRow& r) { return mb(r.file_bytes) + " MB"; };
  if (!p.front_time)
    list("evaluation time", time_point, ms);
  else
    o << "on the time front. ";
  if (!p.front_size)
    list("file size", size_point, size);
  else
    o << "on the size front.";
  o << "\n";
  return o.str();
}

std::string fronts(const std::vector<const SweepRow*>& scene_rows) {
  std::ostringstream o;
  auto members = [&](bool SweepRow::*flag, auto key) {
    std::vector<const SweepRow*> f;
    for (const SweepRow* r : scene_rows)
      if (r->*flag) f.push_back(r);
    std::sort(f.begin(), f.end(),
              [&](const SweepRow* a, const SweepRow* b) { return key(*a) < key(*b); });
    std::string s;
    for (const SweepRow* r : f) s += (s.empty() ? "" : ", ") + r->setting;
    return s;
  };
  o << "- front of error vs evaluation time (fastest first): "
    << members(&SweepRow::front_time, [](const SweepRow& r) { return r.eval.material_edit_ms; })
    << "\n";
  o << "- front of error vs file size (smallest first): "
    << members(&SweepRow::front_size, [](const SweepRow& r) { return r.file_bytes; }) << "\n";
  return o.str();
}

}  // namespace

std::vector<bool> pareto_front(const std::vector<std::array<double, 2>>& points) {
  std::vector<bool> front(points.size(), true);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = 0; j < points.size() && front[i]; ++j)
      if (j != i && dominates(points[j], points[i])) front[i] = false;
  return front;
}

void mark_pareto_fronts(std::vector<SweepRow>* rows) {
  for (const std::string& scene : scenes_in_order(*rows)) {
    std::vector<SweepRow*> in;
    for (SweepRow& r : *rows)
      if (r.scene == scene) in.push_back(&r);
    std::vector<std::array<double, 2>> t, s;
    for (const SweepRow* r : in) {
      t.push_back(time_point(*r));
      s.push_back(size_point(*r));
    }
    const std::vector<bool> ft = pareto_front(t), fs = pareto_front(s);
    for (std::size_t k = 0; k < in.size(); ++k) {
      in[k]->front_time = ft[k];
      in[k]->front_size = fs[k];
    }
  }
}

std::string tradeoff_markdown(const std::vector<SweepRow>& rows, const TradeoffRun& run,
                              const std::string& kept) {
  std::ostringstream o;
  o << "# The speed/accuracy trade, measured (docs/tradeoff.md)\n\n"
    << "Made by this command, from the repository root:\n\n    " << run.command << "\n\n"
    << "Started " << run.started << " on " << run.machine << "; the whole sweep took "
    << format("%.1f", run.wall_seconds / 60) << " min. Load average (1/5/15 min) "
    << format("%.2f", run.load_start[0]) << "/" << format("%.2f", run.load_start[1]) << "/"
    << format("%.2f", run.load_start[2]) << " at the start, " << format("%.2f", run.load_end[0])
    << "/" << format("%.2f", run.load_end[1]) << "/" << format("%.2f", run.load_end[2])
    << " at the end, 1-minute average " << format("%.2f", run.load_min) << "–"
    << format("%.2f", run.load_max)
    << " during the rows: other work shared the cores, so wall times are inflated and noisy; "
       "the CPU seconds of each precompute are the steadier number. GPU column: "
    << run.gpu << ".\n\n";
  for (const std::string& note : run.scene_notes) o << "- " << note << "\n";
  o << "\n![max ΔE00 vs CPU material-edit time](tradeoff-error-vs-time.png)\n\n"
    << "![max ΔE00 vs file size](tradeoff-error-vs-size.png)\n\n"
    << "## Columns\n\n"
    << "- *precompute s (CPU s)*: wall clock of `ca-precompute` run as a child process (all "
       "cores), and its user + system CPU time; *peak MB*: that child's own peak resident set "
       "(`wait4` rusage `ru_maxrss`, one process per precompute, so one run's peak does not "
       "carry into the next); *file MB*: the .h5 file.\n"
    << "- *terms/patch*: mean / max stored terms per patch, from the precompute report; "
       "*transport/patch* and *sky entries/patch*: the transport-row entries and sky "
       "visibility-tree entries per patch, what an evaluation sweeps over.\n"
    << "- *CPU material ms*: `evaluate()` after a material edit (light state kept); *CPU sky "
       "ms*: `make_light_state()` + `evaluate()` after a daylight edit. Both on one thread "
       "(`EvaluationOptions::threads = 1`) and measured as that thread's CPU time "
       "(`CLOCK_THREAD_CPUTIME_ID`), the fastest of "
    << run.repeats
    << " runs per case, median "
       "over the cases: the work of an edit on one core, without the time the other processes "
       "held it. *GPU material / sky ms*: the viewer's `GpuEvaluator` separable update for the "
       "same edits, wall clock (profiling on, so each update waits for the device), median over "
       "at most "
    << run.gpu_cases
    << " cases; llvmpipe runs on the same shared cores, so these are load-inflated. "
       "*reference ms*: `reference_solve()` (Gauss–Seidel to 1e-9), thread CPU time.\n"
    << "- *max ΔE00*, *p95 ΔE00*: CIEDE2000 against `reference_solve()` on the same file at one "
       "exposure (common/evaluation/compare.h), worst over the cases of the scene's per-case "
       "maximum and "
       "95th percentile over patches; *max rel. E*: largest |E − E_ref| / E_ref of patch "
       "illuminance over patches above 1 % of the reference's 95th-percentile illuminance, "
       "worst case. Evaluation error only: every row is compared with the exact solve of its own "
       "patches and form factors, so discretisation (patch size, rays, sky level against the "
       "real building) is not in these numbers.\n"
    << "- *front*: `t` on the Pareto front of max ΔE00 vs CPU material-edit time, `s` of max "
       "ΔE00 vs file size, per scene. Presets in bold.\n\n";
  for (const std::string& scene : scenes_in_order(rows)) {
    std::vector<const SweepRow*> in;
    for (const SweepRow& r : rows)
      if (r.scene == scene) in.push_back(&r);
    o << "## " << scene << " (" << in.front()->eval.cases << " cases)\n\n"
      << "| setting | patches | precompute s (CPU s) | peak MB | file MB | terms/patch | "
         "transport/patch | sky entries/patch | CPU material ms | CPU sky ms | GPU material ms | "
         "GPU sky ms | reference ms | max ΔE00 | p95 ΔE00 | max rel. E | front |\n"
      << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const SweepRow* r : in) o << table_row(*r);
    o << "\n" << fronts(in);
    for (const SweepRow* r : in)
      if (r->preset) o << preset_verdict(*r, in);
    o << "\n";
  }
  o << kGeneratedEnd << "\n";
  if (!kept.empty()) o << kept;
  return o.str();
}

}  // namespace ca
