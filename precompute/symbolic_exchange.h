// Symbolic light exchange (docs/method.md): the irradiance of every receiver expanded bounce by
// bounce into terms (light variable, monomial, coefficient), merged after every bounce and
// pruned against a tolerance.
//
//   H_i^(d+1) = Σ_j F_ij · τ(path) · ρ_j · H_j^(d)
//
// ρ_j is a variable (the monomial gains a factor) when j's material is editable, and a
// number folded into the per-channel coefficient when it is fixed. Each receiver's sum is
// formed in a fixed order (its form-factor row in target order, the source's terms in key
// order) into a scratch table, then sorted: the result does not depend on threads or ranks.
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "common/base/types.h"
#include "common/evaluation/equations.h"

namespace ca {

// One term while the exchange runs; double coefficients per channel.
struct SymbolicTerm {
  std::uint32_t light = 0;
  Monomial monomial;
  std::array<double, 3> coefficient{};
};

// A receiver's terms of one bounce: sorted by (light, monomial), keys unique.
using SymbolicSum = std::vector<SymbolicTerm>;

// Sorts by key and sums terms with equal keys (in their incoming order).
void canonicalize(SymbolicSum* sum);

// One entry of a receiver's transport row: the fraction of its hemisphere that reaches
// patch `source`, the editable glazing crossed on the way as a monomial, and any fixed
// glazing transmittance already multiplied into `factor` (per channel).
struct TransferEntry {
  std::uint32_t source = 0;  // PatchId value
  Monomial glazing;
  std::array<double, 3> factor{};
};
using TransferRow = std::vector<TransferEntry>;  // sorted by (source, glazing)

// How a patch reflects what reaches it: an editable variable or a fixed reflectance. Glazing
// patches do not reflect (rays pass through them) and have fixed = 0.
struct Reflector {
  int variable = -1;  // index into the variables, or -1 for fixed
  Rgb fixed;
};

struct ExchangeSettings {
  int max_bounces = 4;     // D: bounces 1..D are formed
  bool auto_depth = false; // stop earlier once the energy of a bounce is below the tolerance
  double tolerance = 1e-4; // relative, see prune()
  int threads = 0;         // 0: all hardware threads
};

struct ExchangeStats {
  int bounces = 0;                   // bounces actually formed
  double pruned_fraction = 0;        // area-weighted bound of pruned energy / total bound
  std::vector<double> bounce_energy; // per bounce d = 0..D: area-weighted bound, relative to d = 0
  std::uint64_t terms_kept = 0;
  std::uint64_t terms_pruned = 0;
  std::uint64_t terms_over_degree = 0;  // dropped because the monomial degree cap was reached
};

// The result: for every receiver, its terms per bounce d = 0..D (d = 0 is the direct input).
struct ExchangeResult {
  std::vector<std::vector<SymbolicSum>> patches;  // [patch][bounce]
  std::vector<std::vector<SymbolicSum>> sensors;  // [sensor][bounce]
  ExchangeStats stats;
};

struct ExchangeInput {
  std::vector<SymbolicSum> patch_direct;   // bounce 0 per patch, in transfer light variables
  std::vector<SymbolicSum> sensor_direct;  // bounce 0 per sensor
  std::vector<TransferRow> patch_rows;
  std::vector<TransferRow> sensor_rows;
  std::vector<Reflector> reflectors;  // per patch
  std::vector<double> patch_area;     // m², weights the energy measures
  // Per light variable: the largest value it can take (a sky node holding the sun), and a
  // typical one (the sun spread over the whole sky). A term is pruned when even its largest
  // contribution is below the tolerance times the receiver's typical total, so a light that
  // can take large values in one place (the sun in one node) does not make every other
  // light look negligible.
  std::vector<double> light_bound;
  std::vector<double> light_typical;
  // Lights that are scaled together at evaluation share a group (the daylight: sky nodes and
  // ground; each emitter; each point light). Terms are pruned against their own group's
  // total only: an emitter must keep its terms when it is far dimmer than the sky, because
  // the sky can be switched off.
  std::vector<std::uint32_t> light_group;  // per light; empty: one group
  std::uint32_t light_groups = 1;
};

// Value a term contributes with all variables at 1 and its light at `light_value`.
double contribution(const SymbolicTerm& term, const std::vector<double>& light_value);

// Runs bounces 1..D. `progress` (may be null) gets one line per bounce.
ExchangeResult run_exchange(const ExchangeInput& input, const ExchangeSettings& settings,
                            std::ostream* progress);

// The other ranks, as seen by a run_exchange that holds only a range of the patches
// (precompute/mpi_exchange.h implements it over MPI). Every call is collective.
class ExchangePeers {
 public:
  virtual ~ExchangePeers() = default;
  // Once, before bounce 1: the patches owned elsewhere that the local rows read (sorted,
  // unique global ids).
  virtual void set_needed(std::vector<std::uint32_t> remote_ids) = 0;
  // Once per bounce: hands the local patches' sums (local[k] is patch first_patch + k) to
  // the ranks that need them; sets `remote` to the needed remote sums, in set_needed's order
  // (its sums' storage is reused from the previous bounce).
  virtual void fetch(const std::vector<SymbolicSum>& local, std::vector<SymbolicSum>* remote) = 0;
  // Every rank's values concatenated in rank order, i.e. in global patch order.
  virtual std::vector<double> gather_all(const std::vector<double>& local) = 0;
  virtual std::uint64_t sum(std::uint64_t local) = 0;
};

// A completed bounce d as a checkpoint keeps it: the sums of this run's receivers and the
// totals over all ranks that the statistics continue from.
struct ExchangeBounce {
  std::vector<SymbolicSum> patches;  // this range's patches, in order
  std::vector<SymbolicSum> sensors;  // this run's sensors
  // Each receiver's running typical totals per light group after the bounce (what prune()
  // compares with; they count the pruned terms too), patches then sensors.
  std::vector<double> patch_totals, sensor_totals;
  double energy = 0;         // area-weighted bound of the bounce
  double total = 0;          // area-weighted bound of all light at the receivers
  double pruned_energy = 0;  // pruned in this bounce
  std::uint64_t terms_pruned = 0, terms_over_degree = 0;
};

// Where run_exchange keeps each bounce the moment it is complete and finds the bounces an
// earlier run of the same inputs kept (precompute/checkpoint.h), so that a run killed in the
// exchange resumes after its last complete bounce.
class BounceKeeper {
 public:
  virtual ~BounceKeeper() = default;
  // Bounce d (1-based) as kept, with `patches` and `sensors` receivers; false if it is not
  // kept or does not match.
  virtual bool load(int bounce, std::size_t patches, std::size_t sensors,
                    ExchangeBounce* out) const = 0;
  virtual void save(int bounce, const ExchangeBounce& kept) const = 0;
  // Called after each bounce is kept: may end the run (a stop signal).
  virtual void after_bounce() const {}
};

// Which receivers this run holds. The input then has the range's patches (patch_direct,
// patch_rows, patch_area: count entries, entry k = patch first_patch + k), its own sensors,
// and reflectors for all total_patches. The statistics are formed from the per-patch values
// of all ranks summed in global patch order, so they do not depend on the split.
struct ExchangeRange {
  std::uint32_t first_patch = 0;
  std::uint32_t total_patches = 0;
  ExchangePeers* peers = nullptr;  // null: this process holds every patch
  // Keeps the bounces (may be null). With peers, every rank resumes after the last bounce
  // that all ranks kept.
  const BounceKeeper* keeper = nullptr;
};

ExchangeResult run_exchange(const ExchangeInput& input, const ExchangeSettings& settings,
                            std::ostream* progress, const ExchangeRange& range);

}  // namespace ca
