// The flags of ca-precompute, registered on a CLI11 app and turned into settings.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "precompute/precompute.h"

namespace CLI {
class App;
}

namespace ca {

struct PrecomputeRequest {
  std::string scene;   // scene.json (positional, required)
  std::string output;  // -o OUT.h5 (required unless --dry-run)
  std::string report;  // --report FILE (empty: none)
  std::string checkpoint;              // --checkpoint DIR (empty: none; precompute/checkpoint.h)
  std::size_t checkpoint_block = 128;  // --checkpoint-block N: receivers per kept block
  std::string preset = "default";
  bool dry_run = false, strict = false, quiet = false, no_cull_openings = false;
  std::optional<double> patch_size, tolerance;
  std::optional<std::string> bounces;  // a number or "auto"
  std::optional<int> rays, sky_level, transfer_level, sample_points, threads, exact_bounces;

  void add_flags(CLI::App& app);

  // The preset with the knobs given on top, validated. Throws InputError naming the flag
  // (unknown preset, --bounces neither a number nor auto, a value out of range, no -o).
  PrecomputeSettings settings() const;
};

}  // namespace ca
