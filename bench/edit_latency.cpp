// What an edit costs with the incremental solve (docs/method.md, "The incremental solve"):
// random edits of four kinds, each from the state the previous one left —
//   material-local   the reflectance of a material whose patches lie within one room (8 m),
//   material-global  the reflectance of a material used all over (or the largest one),
//   transmittance    the τ of a glazing,
//   daylight         a new CIE sky type and sun position —
// each propagated to the solve's tolerance in frames of --frame-entries transport entries.
// One JSON record per edit: CPU time of all threads to convergence (latency_ms), wall time with
// --threads (wall_ms), wall time to the first frame, the error against the exact reference
// (Gauss–Seidel, precompute/reference.h) of the same state, the rows read, and the time of the
// fixed-sweep evaluator (common/evaluation/evaluator.h) for the same state, measured in the same
// run. Prints p50/p95 per kind. Not a CTest test.
//
//   bench-edit-latency FILE.h5 --edits 20 --seed 1 --json out.json [--threads 2]
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "common/base/error.h"
#include "common/base/tool_main.h"
#include "common/colour/colour.h"
#include "common/evaluation/compare.h"
#include "common/evaluation/incremental_solve.h"
#include "common/file/atomic_write.h"
#include "common/file/model_file.h"
#include "precompute/reference.h"

namespace {

using Clock = std::chrono::steady_clock;
const char* const kKinds[] = {"material-local", "material-global", "transmittance", "daylight"};
// A transmittance edit is followed by a second one of the same glazing, as in a slider drag:
// by then the pane's basis is up to date.
const char* const kDrag = "transmittance-drag";
constexpr double kRoomExtentM = 8;  // a material within a box of this diagonal is in one room

double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The editable materials of each kind.
struct EditTargets {
  std::vector<std::uint32_t> local, global, glazing;
};

EditTargets find_targets(const ca::Model& model) {
  EditTargets t;
  std::map<std::uint32_t, std::pair<ca::Vec3, ca::Vec3>> box;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    auto [it, fresh] = box.try_emplace(model.patch_material[i],
                                       std::pair{model.patch_centroid[i], model.patch_centroid[i]});
    it->second.first = glm::min(it->second.first, model.patch_centroid[i]);
    it->second.second = glm::max(it->second.second, model.patch_centroid[i]);
  }
  std::uint32_t largest = 0;
  double largest_area = -1;
  for (std::uint32_t m = 0; m < model.materials.size(); ++m) {
    const ca::ModelMaterial& mat = model.materials[m];
    if (mat.kind == ca::MaterialKind::Glazing) {
      if (mat.transmittance_variable >= 0) t.glazing.push_back(m);
      continue;
    }
    if (mat.reflectance_variable < 0 || !box.count(m)) continue;
    if (mat.area_m2 > largest_area) largest_area = mat.area_m2, largest = m;
  }
  for (std::uint32_t m = 0; m < model.materials.size(); ++m) {
    const ca::ModelMaterial& mat = model.materials[m];
    if (mat.kind == ca::MaterialKind::Glazing || mat.reflectance_variable < 0 || !box.count(m))
      continue;
    const double extent = glm::length(box[m].second - box[m].first);
    (m != largest && extent <= kRoomExtentM ? t.local : t.global).push_back(m);
  }
  return t;
}

ca::Daylight random_daylight(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  ca::Daylight d;
  d.sky_type = 1 + static_cast<int>(rng() % 15);
  const double a = (5 + 60 * unit(rng)) * ca::kDegree, z = 360 * unit(rng) * ca::kDegree;
  d.sun_direction = ca::Vec3(std::cos(a) * std::sin(z), std::cos(a) * std::cos(z), std::sin(a));
  return d;
}

// Applies one random edit of `kind` to the state; false if the model has nothing to edit.
bool random_edit(const std::string& kind, const EditTargets& t, std::mt19937& rng,
                 ca::MaterialState* m, ca::Daylight* d, std::uint32_t* glazing) {
  std::uniform_real_distribution<double> unit(0, 1);
  auto pick = [&](const std::vector<std::uint32_t>& from) { return from[rng() % from.size()]; };
  if (kind == "daylight") {
    *d = random_daylight(rng);
    return true;
  }
  if (kind == "transmittance") {
    if (t.glazing.empty()) return false;
    *glazing = pick(t.glazing);
    m->transmittance[*glazing] = 0.05 + 0.9 * unit(rng);
    return true;
  }
  const std::vector<std::uint32_t>& from = kind == "material-local" ? t.local : t.global;
  if (from.empty()) return false;
  ca::Rgb& rho = m->reflectance[pick(from)];
  for (int c = 0; c < 3; ++c) rho[c] = 0.05 + 0.85 * unit(rng);
  return true;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

// Per-patch ΔE00 of `test` against `reference` at the reference's white; their p95.
double p95_delta_e(const ca::Model& model, const ca::Evaluation& test,
                   const ca::Evaluation& reference) {
  std::vector<double> luminance, de;
  for (std::size_t i = 0; i < model.patch_count(); ++i)
    if (model.materials[model.patch_material[i]].kind != ca::MaterialKind::Glazing)
      luminance.push_back(reference.patch_radiosity[i].luminance());
  const double white = percentile(luminance, 0.95);
  if (!(white > 0)) return 0;
  for (std::size_t i = 0; i < model.patch_count(); ++i)
    if (model.materials[model.patch_material[i]].kind != ca::MaterialKind::Glazing)
      de.push_back(ca::ciede2000(ca::linear_to_lab(test.patch_radiosity[i] / white),
                                 ca::linear_to_lab(reference.patch_radiosity[i] / white)));
  return percentile(de, 0.95);
}

struct Settings {
  std::string file, json;
  int edits = 10, threads = 2;
  unsigned seed = 1;
  double tolerance = ca::IncrementalOptions{}.tolerance;
  double block_fraction = ca::IncrementalOptions{}.block_fraction;
  double gather_share = ca::IncrementalOptions{}.gather_share;
  double overshoot = ca::IncrementalOptions{}.overshoot;
  std::uint64_t frame_entries = 1'000'000;
  bool no_reference = false;
};

nlohmann::ordered_json measure_edit(const ca::Model& model, ca::IncrementalSolve& solve,
                                    const ca::MaterialState& m, const ca::LightState& light,
                                    const Settings& s) {
  nlohmann::ordered_json r;
  const double c0 = cpu_ms();
  const auto t0 = Clock::now();
  solve.edit(m, light);
  bool done = solve.propagate(s.frame_entries);
  const double first_wall = ms_since(t0), first_cpu = cpu_ms() - c0;
  r["first_frame_ms"] = first_wall;
  r["first_frame_cpu_ms"] = first_cpu;
  r["bound_de00_first_frame"] = solve.delta_e_bound();  // not timed
  const double c1 = cpu_ms();
  const auto t1 = Clock::now();
  int frames = 1;
  while (!done) {
    done = solve.propagate(s.frame_entries);
    ++frames;
  }
  r["latency_ms"] = first_cpu + (cpu_ms() - c1);
  r["wall_ms"] = first_wall + ms_since(t1);
  r["frames"] = frames;
  r["rows_touched"] = solve.stats().rows_touched;
  r["rows_total"] = model.patch_count();
  r["entries"] = solve.stats().entries;
  r["bound_de00"] = solve.delta_e_bound();
  const ca::Evaluation got = solve.evaluation();
  ca::EvaluationOptions eo;
  eo.threads = 1;
  const double c2 = cpu_ms();
  const ca::Evaluation sweeps = ca::evaluate(model, m, light, eo);
  r["full_eval_ms"] = cpu_ms() - c2;
  if (!s.no_reference) {
    ca::ReferenceOptions ro;
    ro.tolerance = 1e-7;
    const ca::Evaluation exact = ca::reference_solve(model, m, light, ro);
    r["max_de00"] = ca::compare_evaluations(model, got, exact).max_delta_e;
    r["p95_de00"] = p95_delta_e(model, got, exact);
    r["full_eval_max_de00"] = ca::compare_evaluations(model, sweeps, exact).max_delta_e;
  }
  return r;
}

void print_table(const std::string& file, const nlohmann::ordered_json& records,
                 const Settings& s) {
  std::printf("\n%s, %d edits per kind, seed %u, tolerance %g, %d threads for wall times\n",
              file.c_str(), s.edits, s.seed, s.tolerance, s.threads);
  std::printf(
      "| kind | n | CPU ms p50 / p95 | wall ms p50 / p95 | first frame wall (CPU) ms p50 / p95 | "
      "max dE00 "
      "| p95 dE00 (p95) | rows touched p50 / of | full sweeps CPU ms p50 (max dE00) |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  std::vector<const char*> kinds(std::begin(kKinds), std::end(kKinds));
  kinds.insert(kinds.begin() + 3, kDrag);
  for (const char* kind : kinds) {
    std::vector<double> cpu, wall, first, first_cpu, max_de, p95_de, rows, full, full_de;
    double total = 0;
    for (const auto& r : records) {
      if (r["kind"] != kind) continue;
      cpu.push_back(r["latency_ms"]);
      wall.push_back(r["wall_ms"]);
      first.push_back(r["first_frame_ms"]);
      first_cpu.push_back(r["first_frame_cpu_ms"]);
      rows.push_back(r["rows_touched"]);
      full.push_back(r["full_eval_ms"]);
      total = r["rows_total"];
      if (r.contains("max_de00")) {
        max_de.push_back(r["max_de00"]);
        p95_de.push_back(r["p95_de00"]);
        full_de.push_back(r["full_eval_max_de00"]);
      }
    }
    if (cpu.empty()) continue;
    std::printf(
        "| %s | %zu | %.3g / %.3g | %.3g / %.3g | %.3g (%.3g) / %.3g (%.3g) | %.3f | %.3f | %.0f / "
        "%.0f | %.1f "
        "(%.3f) |\n",
        kind, cpu.size(), percentile(cpu, 0.5), percentile(cpu, 0.95), percentile(wall, 0.5),
        percentile(wall, 0.95), percentile(first, 0.5), percentile(first_cpu, 0.5),
        percentile(first, 0.95), percentile(first_cpu, 0.95),
        max_de.empty() ? 0.0 : *std::max_element(max_de.begin(), max_de.end()),
        percentile(p95_de, 0.95), percentile(rows, 0.5), total, percentile(full, 0.5),
        full_de.empty() ? 0.0 : *std::max_element(full_de.begin(), full_de.end()));
  }
}

int run(const Settings& s) {
  if (s.edits < 1) throw ca::InputError("--edits must be at least 1");
  const ca::Model model = ca::read_model(s.file);
  const EditTargets targets = find_targets(model);
  std::mt19937 rng(s.seed);
  ca::MaterialState m = ca::MaterialState::defaults(model);
  ca::Daylight d = random_daylight(rng);
  ca::IncrementalOptions o;
  o.tolerance = s.tolerance;
  o.block_fraction = s.block_fraction;
  o.gather_share = s.gather_share;
  o.overshoot = s.overshoot;
  o.threads = s.threads;
  const auto t0 = Clock::now();
  ca::IncrementalSolve solve(model, m, ca::make_light_state(model, d, m), o);
  solve.propagate();
  std::printf("%s: %zu patches, %zu transport entries; first solve %.0f ms wall (%d threads)\n",
              s.file.c_str(), model.patch_count(), model.patch_transport.entries.size(),
              ms_since(t0), s.threads);
  std::printf("edit targets: %zu local, %zu global materials, %zu glazings\n", targets.local.size(),
              targets.global.size(), targets.glazing.size());
  // Each kind s.edits times, in a random order.
  std::vector<std::string> order;
  for (const char* kind : kKinds)
    for (int k = 0; k < s.edits; ++k) order.push_back(kind);
  std::shuffle(order.begin(), order.end(), rng);
  nlohmann::ordered_json records = nlohmann::ordered_json::array();
  for (const std::string& kind : order) {
    std::uint32_t glazing = 0;
    if (!random_edit(kind, targets, rng, &m, &d, &glazing)) continue;
    const ca::LightState light = ca::make_light_state(model, d, m);
    nlohmann::ordered_json r;
    r["kind"] = kind;
    r.update(measure_edit(model, solve, m, light, s));
    records.push_back(r);
    if (kind != "transmittance") continue;
    m.transmittance[glazing] = std::clamp(m.transmittance[glazing] + 0.02, 0.0, 1.0);
    nlohmann::ordered_json drag;
    drag["kind"] = kDrag;
    drag.update(measure_edit(model, solve, m, ca::make_light_state(model, d, m), s));
    records.push_back(drag);
  }
  if (!s.json.empty())
    ca::write_file_atomically(s.json, [&](std::ostream& out) { out << records.dump(1) << "\n"; });
  print_table(s.file, records, s);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Latency and error of edits with the incremental solve, per kind of edit."};
  Settings s;
  app.add_option("file", s.file, "precomputed .h5 file (with transport rows)")->required();
  app.add_option("--edits", s.edits, "edits of each kind")->capture_default_str();
  app.add_option("--seed", s.seed, "random seed of the edits")->capture_default_str();
  app.add_option("--json", s.json, "write one record per edit here");
  app.add_option("--threads", s.threads, "threads of the solve (wall times)")
      ->capture_default_str();
  app.add_option("--tolerance", s.tolerance, "the solve's tolerance (fraction of the white)")
      ->capture_default_str();
  app.add_option("--block-fraction", s.block_fraction,
                 "shoot every patch within this fraction of the largest unshot light")
      ->capture_default_str();
  app.add_option("--gather-share", s.gather_share,
                 "gather over every row when a block's columns hold more than this share")
      ->capture_default_str();
  app.add_option("--overshoot", s.overshoot, "shoot this multiple of the residual")
      ->capture_default_str();
  app.add_option("--frame-entries", s.frame_entries, "transport entries per frame")
      ->capture_default_str();
  app.add_flag("--no-reference", s.no_reference, "skip the exact reference (no error columns)");
  return ca::tool_main("bench-edit-latency", app, argc, argv, [&] { return run(s); });
}
