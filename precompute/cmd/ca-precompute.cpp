// ca-precompute: scene → one HDF5 file of symbolic radiosity equations. The same binary
// runs alone or under mpirun/srun (docs/distributed.md): ranks split the patches, exchange between
// bounces only what their rows read, and write the file collectively; the file does not
// depend on the rank count. Rank 0 alone prints.
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "common/base/error.h"
#include "common/base/tool_main.h"
#include "common/file/atomic_write.h"
#include "common/file/model_file.h"
#include "common/scene/scene.h"
#include "precompute/checkpoint.h"
#include "precompute/distribution.h"
#include "precompute/model_writer.h"
#include "precompute/precompute.h"
#include "precompute/precompute_request.h"
#include "precompute/stop_signal.h"

namespace {

constexpr const char* kTool = "ca-precompute";

void write_report(const std::string& path, const nlohmann::json& report) {
  ca::write_file_atomically(path, [&](std::ostream& out) { out << report.dump(2) << '\n'; });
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
  ca::PrecomputeRequest request;
  request.add_flags(app);
  // Every rank parses the same arguments; one prints.
  if (const std::optional<int> stop =
          ca::parse_flags(kTool, app, argc, argv, std::cout, std::cerr, rank == 0))
    return *stop;

  // Stage 1, before any collective: settings and scene. Failures are agreed on, so a bad
  // scene gives one message and a clean exit on every rank.
  ca::PrecomputeSettings settings;
  std::optional<ca::Scene> loaded;
  ca::Checkpoint checkpoint;
  ca::ToolFailure failure{ca::kExitOk, ""};
  try {
    settings = request.settings();
    if (!request.threads && ranks > 1) settings.threads = default_threads();
    ca::SceneLoadOptions load;
    load.strict = request.strict;
    loaded = ca::load_scene(request.scene, load);
    // Rank 0 creates the folder and checks that it holds a checkpoint of these inputs.
    if (!request.checkpoint.empty() && !request.dry_run && rank == 0)
      checkpoint = ca::Checkpoint::open(request.checkpoint, ca::run_inputs(*loaded, settings), true,
                                        request.checkpoint_block);
  } catch (...) {
    failure = ca::current_failure(kTool);
  }
  if (const int worst = agree_on_failure(failure.code, failure.message + "\n"); worst != 0)
    return worst;
  const ca::Scene& scene = *loaded;
  if (rank == 0) {
    for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
    for (const std::string& m : scene.dropped.messages) std::cerr << "warning: " << m << "\n";
  }

  // Stage 2: the precompute and the file. A rank that fails here leaves the others inside
  // a collective: it prints and aborts the job, which leaves at most its temporary
  // (OUT.h5.tmp.PID.RANDOM). SIGTERM (the scheduler's time limit) stops the ray stages
  // between receivers and the exchange between bounces, with a message and no output; with a
  // checkpoint what is complete so far stays kept. Once the file is being written it is
  // finished.
  try {
    if (!request.checkpoint.empty() && !request.dry_run && rank != 0)
      checkpoint = ca::Checkpoint::open(request.checkpoint, ca::run_inputs(scene, settings), false,
                                        request.checkpoint_block);
    ca::catch_stop_signals();
    const ca::Checkpoint* kept = checkpoint.enabled() ? &checkpoint : nullptr;
    if (request.dry_run) {
      if (rank != 0) return 0;
      ca::Scene patched = scene;
      if (settings.patch_size) patched.patches.size = *settings.patch_size;
      nlohmann::json report = ca::scene_report(patched, ca::make_patches(patched));
      report["settings"] = settings.to_json();
      print_summary(report, std::cout);
      if (!request.report.empty()) write_report(request.report, report);
      return 0;
    }

    std::ostream* log = request.quiet ? nullptr : &std::cerr;
    if (ranks == 1) {
      ca::PrecomputeResult result = ca::run_precompute(scene, settings, log, kept);
      ca::write_model(result.model, request.output);
      checkpoint.remove();
      result.report["file_size_bytes"] = std::filesystem::file_size(request.output);
      print_summary(result.report, std::cout);
      if (!request.report.empty()) write_report(request.report, result.report);
      return 0;
    }
    ca::PrecomputeResult result = ca::run_precompute(scene, settings, log, MPI_COMM_WORLD, kept);
    ca::write_model_parallel(result.model, request.output, MPI_COMM_WORLD);
    if (rank == 0) {
      checkpoint.remove();
      result.report["file_size_bytes"] = std::filesystem::file_size(request.output);
      print_summary(result.report, std::cout);
      if (!request.report.empty()) write_report(request.report, result.report);
    }
    return 0;
  } catch (const ca::Stopped& stopped) {
    // Exit 128 + signal, as the shell reports a process ended by it.
    const int code = 128 + stopped.signal();
    std::cerr << kTool << ": " << stopped.what();
    if (checkpoint.enabled())
      std::cerr << "; the blocks computed so far are kept in " << request.checkpoint
                << ": run the same command again to resume";
    else
      std::cerr << "; no file written, nothing kept (--checkpoint DIR keeps the completed stages "
                   "for a rerun)";
    if (ranks > 1) std::cerr << " (rank " << rank << " of " << ranks << ")";
    std::cerr << std::endl;
    if (ranks > 1) MPI_Abort(MPI_COMM_WORLD, code);
    return code;
  } catch (...) {
    const ca::ToolFailure f = ca::current_failure(kTool);
    std::cerr << f.message;
    if (ranks > 1) std::cerr << " (rank " << rank << " of " << ranks << ")";
    std::cerr << std::endl;
    if (ranks > 1) MPI_Abort(MPI_COMM_WORLD, f.code);
    return f.code;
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
