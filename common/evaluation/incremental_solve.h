// The incremental solve (docs/method.md, "The incremental solve"): the radiosity system of the
// transport rows, H = H_direct + T·H with T_ij = F_ij · μ_ij(τ) · ρ_j, solved to a bound on the
// remaining error rather than by a fixed number of sweeps, and kept solved across edits by
// propagating only what an edit changes.
//
// - State: an estimate x of every patch's irradiance and its residual r = H_direct + T·x − x
//   (the light that reached a patch but has not been reflected on yet). The exact solution is
//   x + (I − T)⁻¹ r, so a small residual is a small error.
// - An edit changes T or H_direct; the residual takes the change exactly, x stays:
//   a reflectance change Δρ on material m adds Σ_{j∈m} T-column_j · Δρ_j · x_j (the columns are
//   the transport rows transposed once, at construction), a light change adds ΔH_direct.
// - Propagation (Southwell's relaxation, in blocks): the patches whose unshot residual is within
//   a factor of the largest are shot at once — their residual moves into x and, through their
//   columns (few patches) or a gather over every row (many), into the residual of the patches
//   they light. The order depends only on the state, never on the thread count or on how the
//   work is split into calls, so the result is deterministic for a fixed tolerance.
// - Bound: with G_ij = ρ_i F_ij μ_ij and q = ‖G‖∞ per channel (≤ the largest ρ_i · Σ_j F_ij),
//   the reflected light ρ·(x + r) is within q/(1 − q) · max_i |ρ_i r_i| of the exact solution
//   on every patch. A state within `tolerance` × the white (the 95th percentile of patch
//   luminance) is converged; propagation, once started, goes down to half of that.
// - Exterior panes: a glazing whose τ appears alone in every direct-light monomial and in no
//   transport entry lets in light that the room's solution depends on linearly, so its
//   solution per unit τ (the pane's basis, solved when its τ is first edited) makes a τ edit one
//   multiply-add: x += Δτ · b, r += Δτ · r_b.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "common/base/types.h"
#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"

namespace ca {

struct IncrementalOptions {
  // Bound on the remaining error of every patch's radiosity, as a fraction of the white.
  double tolerance = 2e-4;
  // Shoot every patch whose unshot light is at least this fraction of the largest.
  double block_fraction = 0.5;
  // A block whose columns hold more than this share of all transport entries is gathered over
  // every row (in parallel) instead of shot column by column (in order).
  double gather_share = 0.5;
  // Shoot this multiple of a patch's residual (over-relaxation; 1: exactly what is there).
  double overshoot = 1.3;
  int threads = 0;  // for the gathers and the direct light (0: all); results do not depend on it
};

// What the propagation did since the last edit (or construction).
struct PropagationStats {
  std::uint64_t entries = 0;       // transport entries read
  std::uint64_t rows_touched = 0;  // patches whose row or column was read at least once
  int rounds = 0;
  int gathers = 0;  // rounds that gathered over every row
  // Stopped short of the bound after a fixed amount of work (reading every transport entry
  // 1024 times): light that is not lost, as in a closed room of perfect reflectors.
  bool exhausted = false;
};

class IncrementalSolve {
 public:
  // Starts from nothing: the residual is the whole direct light (call propagate()). Throws
  // InputError if the model has no transport rows or stored symbolic bounces (it needs every
  // bounce exact).
  IncrementalSolve(const Model& model, const MaterialState& materials, const LightState& light,
                   const IncrementalOptions& options = {});
  // Whether the model has what the solve needs (the constructor's InputError otherwise).
  static bool supports(const Model& model);

  // Takes the new state: seeds the residual with exactly what changed (nothing if nothing did).
  void edit(const MaterialState& materials, const LightState& light);
  // Propagates until the bound is met or about `entry_budget` transport entries were read
  // (a round is never split); true once converged. After an edit the work is capped
  // (PropagationStats::exhausted), so it ends even where the light is never lost.
  bool propagate(std::uint64_t entry_budget = std::numeric_limits<std::uint64_t>::max());
  bool converged() const;

  // Bound per channel on |B − B_exact| of every patch, lm/m², for the current estimate.
  Rgb error_bound() const;
  double white() const { return white_; }  // lm/m² of luminance that the tolerance refers to
  // The bound as the largest CIEDE2000 it allows on any patch at the white's exposure (what the
  // viewer shows as "±x ΔE00"); over every patch, or over `max_patches` of them evenly strided.
  double delta_e_bound(std::size_t max_patches = std::numeric_limits<std::size_t>::max()) const;

  // The current estimate (irradiance x + r, radiosity, sensors).
  Evaluation evaluation() const;
  const PropagationStats& stats() const { return stats_; }
  const MaterialState& materials() const { return materials_; }

 private:
  // An estimate and its residual: the main solution, or a pane's basis.
  struct Unknowns {
    std::vector<Rgb> x, r;
    std::vector<std::uint32_t> active;  // patches whose r may be non-zero
    std::vector<std::uint8_t> in_active;
    bool propagating = false;  // started and not yet down to half the tolerance
  };
  struct PaneBasis {
    std::uint32_t material = 0;
    int variable = -1;
    std::vector<std::uint32_t> receivers;  // patches whose direct light passes it
    bool exterior = false;
    bool valid = false;   // built for the current light
    Unknowns u;           // solution per unit τ
    std::vector<Rgb> h0;  // its direct light per unit τ (on `receivers`)
    std::vector<Rgb> s0;  // and the sensors' (all of them)
  };

  void build_columns();
  void classify_panes();
  void set_reflectances();
  // The current estimate of patch i's radiosity: reflected plus emitted (not for panes).
  Rgb radiosity(std::size_t i) const;
  void compute_white();
  void activate(Unknowns& u, std::uint32_t i) const;
  void seed_reflectance(std::uint32_t material, const Rgb& old_rho);
  void seed_glazed_entries(const std::vector<Rgb>& old_mono);
  void seed_direct(const std::vector<Rgb>& h0);
  void apply_pane(PaneBasis& pane, double delta_tau);
  void build_pane(PaneBasis& pane);
  bool propagate_unknowns(Unknowns& u, std::uint64_t entry_budget);
  double unshot_max(Unknowns& u, std::vector<double>* weight) const;
  void mark_row(std::uint32_t i);

  const Model& model_;
  IncrementalOptions options_;
  MaterialState materials_;
  LightState light_;
  std::vector<Rgb> mono_;
  std::vector<Rgb> rho_;      // per patch (0 for glazing)
  Rgb decay_;                 // q per channel
  std::vector<Rgb> row_sum_;  // Σ_j F_ij per patch (μ ≤ 1)
  TransportRows columns_;     // the patch rows transposed: entries name the receiving row
  std::vector<std::pair<std::uint32_t, std::uint64_t>> glazed_entries_;  // (row, entry) μ ≠ 1
  std::vector<std::vector<std::uint32_t>> material_patches_;
  std::vector<Rgb> h0_, s0_;  // direct light of the patches and of the sensors
  Unknowns main_;
  std::vector<PaneBasis> panes_;  // one per glazing material with a τ variable
  double white_ = 0;
  std::vector<std::uint32_t> row_stamp_;
  std::uint32_t stamp_ = 1;
  PropagationStats stats_;
};

}  // namespace ca
