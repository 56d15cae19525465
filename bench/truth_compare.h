// bench-truth's measurement: the stored equations of each preset against ca-pathtrace, the
// independent reference (docs/pathtrace.md), at work-plane sensors and at probe points spread
// over every surface. The physical error, not the evaluation error of docs/tradeoff.md.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "common/scene/scene.h"
#include "precompute/pathtrace/point_estimates.h"
#include "precompute/pathtrace/tables.h"

namespace ca::bench {

// A work-plane grid of `nx` × `ny` upward sensors at `height` above the lowest floor-facing
// surface, inset 10 % into the bounding box of the triangles of material `floor_material`;
// points inside closed objects (the first hit straight up is a back face) are left out.
std::vector<Sensor> work_plane_sensors(const Scene& scene, const std::string& floor_material,
                                       double height, int nx, int ny);

// `count` probe points uniform by area over the opaque surfaces (seeded), at least
// `per_material` on each material.
std::vector<pathtrace::Probe> surface_probes(const Scene& scene, int count, int per_material,
                                             std::uint64_t seed);

// The patch of `model` under each probe (same plane within 1 mm, facing the same side,
// inside the triangle); -1 where none.
std::vector<int> probe_patches(const Model& model, const std::vector<pathtrace::Probe>& probes);

struct Condition {
  int sky = 12;
  bool sun = true;
  bool lamps_only = false;    // emitters and point lights alone (sky at 1e-3 lx, no sun)
  std::string label() const;  // "CIE 12 + sun", "lamps only"
};

struct Truth {
  std::vector<pathtrace::PointEstimate> sensors;  // lx
  std::vector<pathtrace::PointEstimate> probes;   // cd/m²
  double sensor_seconds = 0, probe_seconds = 0;
};

struct TruthSettings {
  double sensor_error = 0.01, probe_error = 0.01;
  std::uint64_t seed = 1;
  int threads = 0;
};

// ca-pathtrace's library on `scene` (with its sensors) for `daylight`.
Truth trace_truth(const Scene& scene, const std::vector<pathtrace::Probe>& probes,
                  const Daylight& daylight, const TruthSettings& settings, std::ostream* log);

struct Errors {
  double sensor_median = 0, sensor_max = 0;   // |E − E_truth| / E_truth, %
  double de_p50 = 0, de_p95 = 0, de_max = 0;  // ΔE00 at the probes
  std::string worst_probe;                    // of de_max
  Vec3 worst_position;
  double worst_truth = 0, worst_model = 0;  // its luminance, cd/m²
  double noise_sensor = 0;                  // median relative stderr of the truth, %
  double noise_de_p95 = 0;                  // ΔE00 of the truth's own stderr, p95
  int sensors = 0, probes = 0;
  // Per material: the mean and the median of Y_model / Y_truth − 1 over its probes, %. The
  // mean is dominated by the few probes whose patch straddles a contact or shadow line (its
  // flat value mixes both sides); the median is the bias of the smooth parts (docs/truth.md).
  struct Bias {
    std::string material;
    double mean = 0, median = 0;
  };
  std::vector<Bias> material_bias;
  // Every compared probe, for bench-truth --probe-detail.
  struct Probe {
    std::size_t index = 0;  // into the probes
    int patch = -1;
    double truth = 0, model = 0, de = 0;  // luminance cd/m², ΔE00
  };
  std::vector<Probe> compared;
};

// One preset's evaluation against the truth. The probes are compared as a viewer shows them
// at one exposure: luminance divided by the truth's 95th-percentile probe luminance (white),
// CIEDE2000 of the two colours (common/colour/colour.h); probes darker than 1e-3 of white in the
// truth (under a box, in contact) and probes without a patch are left out.
Errors compare_to_truth(const Model& model, const Evaluation& evaluation,
                        const std::vector<int>& probe_patch,
                        const std::vector<pathtrace::Probe>& probes, const Truth& truth);

}  // namespace ca::bench
