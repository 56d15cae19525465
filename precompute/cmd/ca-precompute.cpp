// ca-precompute: scene → one HDF5 file of symbolic radiosity equations.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "common/error.h"
#include "common/model_file.h"
#include "common/scene.h"
#include "precompute/precompute.h"

namespace {

void write_report(const std::string& path, const nlohmann::json& report) {
  const std::string temp = path + ".tmp";
  {
    std::ofstream out(temp);
    if (!out) throw ca::InputError("--report: cannot write " + path);
    out << report.dump(2) << '\n';
    if (!out) throw ca::InputError("--report: writing " + path + " failed");
  }
  std::filesystem::rename(temp, path);
}

void print_summary(const nlohmann::json& r, std::ostream& out) {
  out << "scene          " << r["scene"].get<std::string>() << "\n";
  out << "patches        " << r["patches"] << "  (area " << r["area_m2"].get<double>() << " m²)\n";
  out << "materials\n";
  for (const auto& [name, m] : r["materials"].items()) {
    out << "  " << name << ": " << m["kind"].get<std::string>()
        << (m["editable"].get<bool>() ? ", variable" : ", fixed") << ", " << m["patches"]
        << " patches, " << m["area_m2"].get<double>() << " m²\n";
  }
  out << "dropped        " << r["dropped_triangles"]["total"] << " degenerate triangles\n";
  out << "sensors        " << r["sensors"].size() << "\n";
  if (r.contains("terms_per_patch")) {
    const auto& t = r["terms_per_patch"];
    out << "variables      " << r["variables"].size() << ", monomials " << r["monomials"] << "\n";
    out << "lights         " << r["lights"]["total"] << " (" << r["lights"]["sky_nodes"]
        << " sky nodes of " << r["lights"]["sky_nodes_possible"] << ")\n";
    out << "bounces        " << r["bounces"] << "\n";
    out << "terms/patch    min " << t["min"] << ", median " << t["median"] << ", max " << t["max"]
        << ", total " << t["total"] << "\n";
    out << "pruned energy  " << 100 * r["pruned_energy_fraction"].get<double>() << " % (bound)\n";
    if (r.contains("file_size_bytes"))
      out << "file size      " << r["file_size_bytes"].get<double>() / 1e6 << " MB\n";
    out << "peak memory    " << r["peak_memory_bytes"].get<double>() / 1e6 << " MB\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Precomputes the symbolic radiosity equations of a scene into one HDF5 file."};
  std::string scene_path, out_path, report_path, preset = "default";
  bool dry_run = false, strict = false, quiet = false;
  std::optional<int> exact_bounces;
  std::optional<double> patch_size, tolerance;
  std::optional<std::string> bounces;
  std::optional<int> rays, sky_level, transfer_level, sample_points, threads;
  app.add_option("scene", scene_path, "scene.json")->required();
  app.add_option("-o,--output", out_path, "output file (.h5)");
  app.add_option("--preset", preset, "draft | default | final")->capture_default_str();
  app.add_option("--patch-size", patch_size, "global patch size, metres (overrides the scene)");
  app.add_option("--bounces", bounces, "bounce depth N, or 'auto' (from the tolerance)");
  app.add_option("--tolerance", tolerance, "relative term tolerance (pruning and auto depth)");
  app.add_option("--rays", rays, "form-factor rays per patch");
  app.add_option("--sky-level", sky_level, "sky dome leaf level (6: about 1°)");
  app.add_option("--transfer-level", transfer_level, "dome level of the indirect sky variables");
  app.add_option("--sample-points", sample_points, "points per patch for direct light (1, 4, 16)");
  app.add_option("--threads", threads, "threads (0: all)");
  app.add_option("--exact-bounces", exact_bounces,
                 "bounces evaluated exactly from the transport rows instead of stored terms");
  app.add_flag("--dry-run", dry_run, "read and patch the scene, print what would be modelled, exit");
  app.add_option("--report", report_path, "also write the report as JSON to this file");
  app.add_flag("--strict", strict, "fail on degenerate triangles instead of dropping them");
  app.add_flag("-q,--quiet", quiet, "no progress output");
  CLI11_PARSE(app, argc, argv);

  try {
    ca::PrecomputeSettings settings = ca::PrecomputeSettings::preset_named(preset);
    if (patch_size) settings.patch_size = *patch_size;
    if (tolerance) settings.tolerance = *tolerance;
    if (bounces) {
      if (*bounces == "auto") {
        settings.auto_bounces = true;
        settings.bounces = 0;
      } else {
        try {
          std::size_t used = 0;
          settings.bounces = std::stoi(*bounces, &used);
          if (used != bounces->size()) throw std::invalid_argument("trailing text");
        } catch (const std::exception&) {
          throw ca::InputError("--bounces: expected a number or 'auto', got \"" + *bounces + "\"");
        }
      }
    }
    if (rays) settings.rays = *rays;
    if (sky_level) settings.sky_level = *sky_level;
    if (transfer_level) settings.transfer_level = *transfer_level;
    if (sample_points) settings.sample_points = *sample_points;
    if (threads) settings.threads = *threads;
    if (exact_bounces) settings.exact_bounces = *exact_bounces;
    settings.validate();
    if (!dry_run && out_path.empty()) throw ca::InputError("-o OUT.h5 is required (or --dry-run)");

    ca::SceneLoadOptions load;
    load.strict = strict;
    const ca::Scene scene = ca::load_scene(scene_path, load);
    for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
    for (const std::string& m : scene.dropped.messages) std::cerr << "warning: " << m << "\n";

    if (dry_run) {
      ca::Scene patched = scene;
      if (settings.patch_size) patched.patches.size = *settings.patch_size;
      nlohmann::json report = ca::scene_report(patched, ca::make_patches(patched));
      report["settings"] = settings.to_json();
      print_summary(report, std::cout);
      if (!report_path.empty()) write_report(report_path, report);
      return 0;
    }

    ca::PrecomputeResult result = ca::run_precompute(scene, settings, quiet ? nullptr : &std::cerr);
    ca::write_model(result.model, out_path);
    result.report["file_size_bytes"] = std::filesystem::file_size(out_path);
    print_summary(result.report, std::cout);
    if (!report_path.empty()) write_report(report_path, result.report);
    return 0;
  } catch (const ca::InputError& e) {
    std::cerr << "ca-precompute: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ca-precompute: error: " << e.what() << "\n";
    return 2;
  }
}
