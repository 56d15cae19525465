#include "precompute/precompute_request.h"

#include <CLI/CLI.hpp>
#include <stdexcept>

#include "common/base/error.h"

namespace ca {

namespace {

// --bounces N or --bounces auto.
void apply_bounces(const std::string& text, PrecomputeSettings& settings) {
  if (text == "auto") {
    settings.auto_bounces = true;
    settings.bounces = 0;
    return;
  }
  try {
    std::size_t used = 0;
    settings.bounces = std::stoi(text, &used);
    if (used != text.size()) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw InputError("--bounces: expected a number or 'auto', got \"" + text + "\"");
  }
}

}  // namespace

void PrecomputeRequest::add_flags(CLI::App& app) {
  app.add_option("scene", scene, "scene.json")->required();
  app.add_option("-o,--output", output, "output file (.h5)");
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
  app.add_flag("--dry-run", dry_run,
               "read and patch the scene, print what would be modelled, exit");
  app.add_option("--report", report, "also write the report as JSON to this file");
  app.add_option("--checkpoint", checkpoint,
                 "keep the direct light and form-factor rows in this folder as they are computed; "
                 "the same command again resumes after a kill (SIGTERM: stop cleanly)");
  app.add_option("--checkpoint-block", checkpoint_block,
                 "receivers per kept block of the checkpoint")
      ->capture_default_str();
  app.add_flag("--strict", strict, "fail on degenerate triangles instead of dropping them");
  app.add_flag("-q,--quiet", quiet, "no progress output");
}

PrecomputeSettings PrecomputeRequest::settings() const {
  PrecomputeSettings s = PrecomputeSettings::preset_named(preset);
  if (patch_size) s.patch_size = *patch_size;
  if (tolerance) s.tolerance = *tolerance;
  if (bounces) apply_bounces(*bounces, s);
  if (rays) s.rays = *rays;
  if (sky_level) s.sky_level = *sky_level;
  if (transfer_level) s.transfer_level = *transfer_level;
  if (sample_points) s.sample_points = *sample_points;
  if (threads) s.threads = *threads;
  if (exact_bounces) s.exact_bounces = *exact_bounces;
  if (no_cull_openings) s.cull_openings = false;
  s.validate();
  if (!dry_run && output.empty()) throw InputError("-o OUT.h5 is required (or --dry-run)");
  if (checkpoint_block < 1 || checkpoint_block > (1u << 20))
    throw InputError("--checkpoint-block: must be 1..1048576 receivers");
  return s;
}

}  // namespace ca
