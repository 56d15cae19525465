// The precompute pipeline: scene → patches → rays (direct light, form factors) → symbolic
// exchange → Model (README.md, "Layout"), with progress and the report of what was modelled (docs/extremes.md).
#pragma once

#include <mpi.h>

#include <cstdint>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/evaluation/model.h"
#include "common/scene/patches.h"
#include "common/scene/scene.h"

namespace ca {

class Checkpoint;

// The knobs of docs/tradeoff.md. A preset fills them; individual flags override.
struct PrecomputeSettings {
  std::string preset = "default";
  std::optional<double> patch_size;  // m; overrides the scene's global size
  int bounces = 8;                   // D; 0 with auto_bounces: as deep as the tolerance needs
  bool auto_bounces = false;
  double tolerance = 1e-4;           // relative term tolerance
  int rays = 256;                    // form-factor rays per patch
  int sky_level = 6;                 // dome leaf level (6: ≈1°, 16,384 leaves)
  int transfer_level = 2;            // dome level of the indirect sky variables
  int sample_points = 4;             // points per patch for direct light (1, 4, 16)
  int sensor_rays = 4;               // rays per sky leaf for a sensor
  int exact_bounces = 8;             // bounces evaluated from the transport rows (Equations);
                                     // fewer than D stores bounces exact+1..D as terms
  int threads = 0;                   // 0: all hardware threads
  std::uint64_t seed = 0x5eed;
  bool cull_openings = true;         // skip dome nodes no opening is seen in (direct_light.h)

  // Throws InputError for an unknown preset name.
  static PrecomputeSettings preset_named(const std::string& name);
  // Throws InputError naming the flag for values out of range.
  void validate() const;
  nlohmann::json to_json() const;
};

// What a scene and its patches are, before any light is computed (the --dry-run report).
nlohmann::json scene_report(const Scene& scene, const PatchMesh& patches);

struct PrecomputeResult {
  Model model;
  nlohmann::json report;  // scene_report plus the light, term and time keys
};

// Runs everything. `log` (may be null) gets progress lines and stage summaries. With a
// `checkpoint` (precompute/checkpoint.h; opened for these inputs and settings), the ray stages
// take the blocks it keeps and keep every block they compute; a stop signal
// (precompute/stop_signal.h) then ends the run with Stopped. The model does not depend on it.
PrecomputeResult run_precompute(const Scene& scene, const PrecomputeSettings& settings,
                                std::ostream* log, const Checkpoint* checkpoint = nullptr);

// The same on the ranks of `comm` (docs/distributed.md; collective: every rank calls it with the same
// scene and settings). Each rank computes its contiguous range of patches and sensors; the
// model holds every table and this rank's receiver rows (offsets from 0), to be written with
// write_model_parallel(); the report (rank 0's, with every rank's times, memory and exchange
// volume under "ranks") is the same on every rank. The equations do not depend on the rank
// count. Only rank 0 writes to `log`. A one-rank `comm` is exactly the call above.
PrecomputeResult run_precompute(const Scene& scene, const PrecomputeSettings& settings,
                                std::ostream* log, MPI_Comm comm,
                                const Checkpoint* checkpoint = nullptr);

// Peak resident memory of this process so far, bytes (VmHWM); 0 where unknown.
std::uint64_t peak_memory_bytes();

// A stable 64-bit hash (hex) of the scene file, the model files and the photometry files it names.
std::string scene_inputs_hash(const Scene& scene);

// What the results of a run depend on, for a checkpoint (precompute/checkpoint.h): the scene
// files' hash and the settings (threads and ranks aside: results do not depend on them).
nlohmann::json run_inputs(const Scene& scene, const PrecomputeSettings& settings);

}  // namespace ca
