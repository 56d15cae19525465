// Form factors F_ij by ray casting (docs/method.md): rays leave patch i from stratified points in
// cosine-weighted directions; the fraction that arrives on the front of patch j is F_ij.
//
// - Glazing is crossed, not hit: a ray through a pane contributes to the opaque patch behind
//   it, keyed by the glazing it crossed (F_ij τ_glass for one pane, τ_glass² for two), so
//   one row may hold several entries for the same j. Glazing patches never appear as j;
//   their own rows are cast like any other (from their normal side).
// - Rays that leave the model go to the sky or the ground; they are kept per glazing symbol
//   as escape fractions, because the symbolic exchange needs them.
// - Rays that reach an opaque patch from behind are leaks in a closed model (a gap, a
//   flipped normal); they are counted and contribute nothing.
// So for every row: Σ entries + Σ escapes + back_hits / rays = 1.
//
// Sampling, per patch, from a seed derived from (options.seed, patch id) only, so rows do
// not depend on the thread count, the rank count or which patches are computed together:
// - points: a jittered Hammersley set on the unit square (x stratified in N columns, y the
//   base-2 radical inverse with a random digital shift; for N a power of two every
//   elementary interval of area 1/N holds one point), mapped to the triangle by Heitz's
//   area-preserving low-distortion map (2019);
// - directions: a second such set, randomly permuted against the points (so the two are
//   independent), mapped to the disk by Shirley and Chiu's concentric map and lifted to the
//   hemisphere (Malley's method: cosine-weighted).
#pragma once

#include <cstdint>
#include <vector>

#include "common/scene/patches.h"
#include "precompute/ray_scene.h"

namespace ca {

struct FormFactorOptions {
  int rays_per_patch = 256;
  std::uint64_t seed = 0x5eed;
  int threads = 0;  // 0: all hardware threads
};

struct FormFactorEntry {
  PatchId patch;          // j: the opaque patch reached
  GlazingSymbol glazing;  // what the rays crossed on the way (empty: nothing)
  double value = 0;       // F_ij for this glazing symbol, before the τ are applied
  bool operator==(const FormFactorEntry&) const = default;
};

struct EscapeEntry {
  GlazingSymbol glazing;
  double fraction = 0;  // of patch i's rays (= its form factor to sky and ground)
  bool operator==(const EscapeEntry&) const = default;
};

// One patch's row.
struct FormFactorRow {
  std::vector<FormFactorEntry> entries;  // sorted by (patch, glazing), keys unique
  std::vector<EscapeEntry> escapes;      // sorted by glazing, keys unique
  std::uint32_t rays = 0;
  std::uint32_t back_hits = 0;  // rays that arrived on the back of an opaque patch

  double sum() const;               // Σ F_ij over all entries (τ = 1)
  double escaped_fraction() const;  // Σ escapes
  double back_hit_fraction() const;
  bool operator==(const FormFactorRow&) const = default;
};

// Totals over rows, for the report of docs/extremes.md, "Model only what the scene requires".
struct FormFactorSummary {
  std::uint64_t rays = 0;
  std::uint64_t back_hits = 0;
  std::uint64_t entries = 0;
  std::uint32_t patches_with_back_hits = 0;
  double escaped_rays = 0;  // Σ escape fractions × rays
};

// Row of one patch, `rays` rays from seed `seed` (see the header comment).
FormFactorRow form_factor_row(const RayScene& scene, const PatchMesh& mesh, PatchId patch, int rays,
                              std::uint64_t seed);

// Row of a point with a normal (a sensor): the same sampling without the area part. `seed`
// is used as given; derive it from the sensor's id.
FormFactorRow form_factor_row_from_point(const RayScene& scene, const Vec3& point,
                                         const Vec3& normal, int rays, std::uint64_t seed);

// Rows of patches [begin, end) (a rank's own range), in order, on options.threads threads.
std::vector<FormFactorRow> compute_form_factors(const RayScene& scene, const PatchMesh& mesh,
                                                PatchId begin, PatchId end,
                                                const FormFactorOptions& options);
// Rows of every patch.
std::vector<FormFactorRow> compute_form_factors(const RayScene& scene, const PatchMesh& mesh,
                                                const FormFactorOptions& options);

FormFactorSummary summarize(const std::vector<FormFactorRow>& rows);

}  // namespace ca
