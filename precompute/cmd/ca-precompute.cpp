// ca-precompute: scene → one HDF5 file of symbolic radiosity equations. The same binary
// runs alone or under mpirun/srun (design §7): ranks split the patches, exchange between
// bounces only what their rows read, and write the file collectively; the file does not
// depend on the rank count. Rank 0 alone prints.
#include <CLI/CLI.hpp>

#include <mpi.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "common/error.h"
#include "common/model_file.h"
#include "common/scene.h"
#include "precompute/distribution.h"
#include "precompute/model_writer.h"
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
    if (r.contains("warnings"))
      for (const auto& w : r["warnings"]) out << "warning        " << w.get<std::string>() << "\n";
  }
}

// A failure seen by some ranks before the first collective: every rank learns of it, the
// lowest failing rank prints its message, all return the worst exit code (0: none failed).
int agree_on_failure(int code, const std::string& message) {
  const int rank = ca::rank_in(MPI_COMM_WORLD), ranks = ca::ranks_in(MPI_COMM_WORLD);
  int worst = 0, first = ranks;
  const int mine = code != 0 ? rank : ranks;
  MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (worst != 0 && rank == first) std::cerr << message << std::flush;
  return worst;
}

// Threads per rank when --threads is not given: the node's hardware threads shared by the
// ranks on the node.
int default_threads() {
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  const int local = ca::ranks_in(node);
  MPI_Comm_free(&node);
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, hardware / local);
}

int run(int argc, char** argv) {
  const int rank = ca::rank_in(MPI_COMM_WORLD), ranks = ca::ranks_in(MPI_COMM_WORLD);
  CLI::App app{"Precomputes the symbolic radiosity equations of a scene into one HDF5 file."};
  std::string scene_path, out_path, report_path, preset = "default";
  bool dry_run = false, strict = false, quiet = false, no_cull_openings = false;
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
  app.add_flag("--no-cull-openings", no_cull_openings,
               "trace every dome node, also those no opening of the envelope is seen in");
  app.add_flag("--dry-run", dry_run, "read and patch the scene, print what would be modelled, exit");
  app.add_option("--report", report_path, "also write the report as JSON to this file");
  app.add_flag("--strict", strict, "fail on degenerate triangles instead of dropping them");
  app.add_flag("-q,--quiet", quiet, "no progress output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Every rank parses the same arguments; one prints.
    return rank == 0 ? app.exit(e) : e.get_exit_code();
  }

  // Stage 1, before any collective: settings and scene. Failures are agreed on, so a bad
  // scene gives one message and a clean exit on every rank.
  ca::PrecomputeSettings settings;
  std::optional<ca::Scene> loaded;
  int code = 0;
  std::string message;
  try {
    settings = ca::PrecomputeSettings::preset_named(preset);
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
    if (no_cull_openings) settings.cull_openings = false;
    settings.validate();
    if (!dry_run && out_path.empty()) throw ca::InputError("-o OUT.h5 is required (or --dry-run)");
    if (!threads && ranks > 1) settings.threads = default_threads();

    ca::SceneLoadOptions load;
    load.strict = strict;
    loaded = ca::load_scene(scene_path, load);
  } catch (const ca::InputError& e) {
    code = 1;
    message = std::string("ca-precompute: ") + e.what() + "\n";
  } catch (const std::exception& e) {
    code = 2;
    message = std::string("ca-precompute: error: ") + e.what() + "\n";
  }
  if (const int worst = agree_on_failure(code, message); worst != 0) return worst;
  const ca::Scene& scene = *loaded;
  if (rank == 0) {
    for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
    for (const std::string& m : scene.dropped.messages) std::cerr << "warning: " << m << "\n";
  }

  // Stage 2: the precompute and the file. A rank that fails here leaves the others inside
  // a collective: it prints and aborts the job, which leaves at most OUT.h5.tmp.
  try {
    if (dry_run) {
      if (rank != 0) return 0;
      ca::Scene patched = scene;
      if (settings.patch_size) patched.patches.size = *settings.patch_size;
      nlohmann::json report = ca::scene_report(patched, ca::make_patches(patched));
      report["settings"] = settings.to_json();
      print_summary(report, std::cout);
      if (!report_path.empty()) write_report(report_path, report);
      return 0;
    }

    std::ostream* log = quiet ? nullptr : &std::cerr;
    if (ranks == 1) {
      ca::PrecomputeResult result = ca::run_precompute(scene, settings, log);
      ca::write_model(result.model, out_path);
      result.report["file_size_bytes"] = std::filesystem::file_size(out_path);
      print_summary(result.report, std::cout);
      if (!report_path.empty()) write_report(report_path, result.report);
      return 0;
    }
    ca::PrecomputeResult result = ca::run_precompute(scene, settings, log, MPI_COMM_WORLD);
    ca::write_model_parallel(result.model, out_path, MPI_COMM_WORLD);
    if (rank == 0) {
      result.report["file_size_bytes"] = std::filesystem::file_size(out_path);
      print_summary(result.report, std::cout);
      if (!report_path.empty()) write_report(report_path, result.report);
    }
    return 0;
  } catch (const std::exception& e) {
    const bool input = dynamic_cast<const ca::InputError*>(&e) != nullptr;
    std::cerr << "ca-precompute: " << (input ? "" : "error: ");
    if (ranks > 1) std::cerr << "(rank " << rank << " of " << ranks << ") ";
    std::cerr << e.what() << std::endl;
    if (ranks > 1) MPI_Abort(MPI_COMM_WORLD, input ? 1 : 2);
    return input ? 1 : 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Singleton init when started without mpirun; threads inside a rank make no MPI calls.
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  const int code = run(argc, argv);
  MPI_Finalize();
  return code;
}
