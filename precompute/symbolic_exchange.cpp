#include "precompute/symbolic_exchange.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "common/base/error.h"
#include "precompute/ray_scene.h"

namespace ca {

namespace {

bool key_less(const SymbolicTerm& a, const SymbolicTerm& b) {
  if (a.light != b.light) return a.light < b.light;
  return a.monomial < b.monomial;
}

bool key_equal(const SymbolicTerm& a, const SymbolicTerm& b) {
  return a.light == b.light && a.monomial == b.monomial;
}

std::uint64_t mix(std::uint64_t x) {
  // splitmix64 finaliser: spreads nearby keys over the table.
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

// Scratch sum of one receiver: open addressing on (light, monomial). Reused across
// receivers; clear() costs the number of keys used, not the table size.
class TermTable {
 public:
  void clear() {
    for (std::uint32_t slot : used_) slots_[slot] = kEmpty;
    used_.clear();
    terms_.clear();
  }

  void add(std::uint32_t light, Monomial monomial, const std::array<double, 3>& c) {
    if ((terms_.size() + 1) * 2 > slots_.size()) grow();
    std::uint32_t slot = find(light, monomial);
    if (slots_[slot] == kEmpty) {
      slots_[slot] = static_cast<std::uint32_t>(terms_.size());
      used_.push_back(slot);
      terms_.push_back({light, monomial, c});
      return;
    }
    auto& t = terms_[slots_[slot]].coefficient;
    t[0] += c[0];
    t[1] += c[1];
    t[2] += c[2];
  }

  // The sum, sorted by key.
  SymbolicSum take_sorted() {
    SymbolicSum out(terms_.begin(), terms_.end());
    std::sort(out.begin(), out.end(), key_less);
    return out;
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xffffffffu;

  std::uint32_t find(std::uint32_t light, Monomial monomial) const {
    const std::size_t mask = slots_.size() - 1;
    std::size_t slot = mix(monomial.key() ^ (static_cast<std::uint64_t>(light) << 40) ^ light) & mask;
    while (slots_[slot] != kEmpty) {
      const SymbolicTerm& t = terms_[slots_[slot]];
      if (t.light == light && t.monomial == monomial) break;
      slot = (slot + 1) & mask;
    }
    return static_cast<std::uint32_t>(slot);
  }

  void grow() {
    const std::size_t size = slots_.empty() ? 1024 : slots_.size() * 2;
    slots_.assign(size, kEmpty);
    used_.clear();
    for (std::uint32_t k = 0; k < terms_.size(); ++k) {
      const std::uint32_t slot = find(terms_[k].light, terms_[k].monomial);
      slots_[slot] = k;
      used_.push_back(slot);
    }
  }

  std::vector<std::uint32_t> slots_;
  std::vector<std::uint32_t> used_;
  std::vector<SymbolicTerm> terms_;
};

std::uint32_t group_of(const ExchangeInput& in, std::uint32_t light) {
  return in.light_group.empty() ? 0 : in.light_group[light];
}

// A receiver's running typical totals, one per light group (see ExchangeInput::light_group).
class GroupTotals {
 public:
  GroupTotals(std::size_t receivers, std::uint32_t groups)
      : groups_(std::max<std::uint32_t>(groups, 1)), totals_(receivers * groups_, 0.0) {}
  double* of(std::size_t receiver) { return &totals_[receiver * groups_]; }
  std::vector<double>& values() { return totals_; }  // receiver-major
  double sum(std::size_t receiver) const {
    double s = 0;
    for (std::uint32_t g = 0; g < groups_; ++g) s += totals_[receiver * groups_ + g];
    return s;
  }

 private:
  std::uint32_t groups_;
  std::vector<double> totals_;
};

void add_typical(const SymbolicSum& sum, const ExchangeInput& in, double* totals) {
  for (const SymbolicTerm& t : sum) totals[group_of(in, t.light)] += contribution(t, in.light_typical);
}

struct ReceiverOutcome {
  double kept_bound = 0;
  double pruned_bound = 0;
  std::uint64_t kept = 0;
  std::uint64_t pruned = 0;
  std::uint64_t over_degree = 0;
};

// One bounce for one receiver: gathers the previous bounce of the patches its row reaches.
SymbolicSum gather(const TransferRow& row, const std::vector<const SymbolicSum*>& previous,
                   const std::vector<Reflector>& reflectors, TermTable* table,
                   std::uint64_t* over_degree) {
  table->clear();
  for (const TransferEntry& e : row) {
    const Reflector& r = reflectors[e.source];
    Monomial factor = e.glazing;
    std::array<double, 3> scale = e.factor;
    if (r.variable >= 0) {
      if (!factor.times(r.variable, &factor)) {
        *over_degree += previous[e.source]->size();
        continue;
      }
    } else {
      if (r.fixed.max_component() <= 0) continue;
      scale = {scale[0] * r.fixed.r, scale[1] * r.fixed.g, scale[2] * r.fixed.b};
    }
    for (const SymbolicTerm& t : *previous[e.source]) {
      Monomial m;
      if (!t.monomial.times(factor, &m)) {
        ++*over_degree;
        continue;
      }
      table->add(t.light, m,
                 {t.coefficient[0] * scale[0], t.coefficient[1] * scale[1],
                  t.coefficient[2] * scale[2]});
    }
  }
  return table->take_sorted();
}

// Drops terms whose largest contribution is below tolerance × the receiver's running
// typical total of the term's light group; the kept and pruned energies are counted at
// typical light values.
void prune(SymbolicSum* sum, double* group_totals, double tolerance, const ExchangeInput& in,
           ReceiverOutcome* outcome) {
  add_typical(*sum, in, group_totals);
  std::size_t kept = 0;
  for (const SymbolicTerm& t : *sum) {
    const double bound = contribution(t, in.light_bound);
    const double typical = contribution(t, in.light_typical);
    const double threshold = tolerance * group_totals[group_of(in, t.light)];
    if (bound >= threshold && bound > 0) {
      (*sum)[kept++] = t;
      outcome->kept_bound += typical;
    } else {
      outcome->pruned_bound += typical;
      ++outcome->pruned;
    }
  }
  sum->resize(kept);
  outcome->kept += kept;
}

}  // namespace

void canonicalize(SymbolicSum* sum) {
  std::stable_sort(sum->begin(), sum->end(), key_less);
  std::size_t out = 0;
  for (std::size_t k = 0; k < sum->size(); ++k) {
    if (out > 0 && key_equal((*sum)[out - 1], (*sum)[k])) {
      for (int c = 0; c < 3; ++c) (*sum)[out - 1].coefficient[c] += (*sum)[k].coefficient[c];
    } else {
      (*sum)[out++] = (*sum)[k];
    }
  }
  sum->resize(out);
}

double contribution(const SymbolicTerm& term, const std::vector<double>& light_value) {
  const auto& c = term.coefficient;
  return std::max({std::abs(c[0]), std::abs(c[1]), std::abs(c[2])}) * light_value[term.light];
}

ExchangeResult run_exchange(const ExchangeInput& input, const ExchangeSettings& settings,
                            std::ostream* progress) {
  return run_exchange(input, settings, progress,
                      {0, static_cast<std::uint32_t>(input.patch_direct.size()), nullptr});
}

namespace {

// The remote patches that the rows of this range read, sorted and unique. Glazing and black
// patches reflect nothing, so their state is never needed.
std::vector<std::uint32_t> remote_sources(const ExchangeInput& input, const ExchangeRange& range) {
  const std::uint32_t first = range.first_patch;
  const std::uint32_t end = first + static_cast<std::uint32_t>(input.patch_direct.size());
  std::vector<std::uint32_t> ids;
  auto add = [&](const std::vector<TransferRow>& rows) {
    for (const TransferRow& row : rows)
      for (const TransferEntry& e : row) {
        const Reflector& r = input.reflectors[e.source];
        if (r.variable < 0 && r.fixed.max_component() <= 0) continue;
        if (e.source < first || e.source >= end) ids.push_back(e.source);
      }
  };
  add(input.patch_rows);
  add(input.sensor_rows);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

// Per-patch values of all ranks, in global order.
std::vector<double> all_values(ExchangePeers* peers, std::vector<double> local) {
  return peers ? peers->gather_all(local) : local;
}

// The bounces 1..n an earlier run kept, n the same on every rank: the most that every rank
// has, each bounce matching this run's receivers.
std::vector<ExchangeBounce> kept_bounces(const ExchangeSettings& settings,
                                         const ExchangeRange& range, std::size_t n_patches,
                                         std::size_t n_sensors, std::size_t groups) {
  std::vector<ExchangeBounce> kept;
  if (!range.keeper) return kept;
  for (int d = 1; d <= settings.max_bounces; ++d) {
    ExchangeBounce b;
    if (!range.keeper->load(d, n_patches, n_sensors, &b) ||
        b.patch_totals.size() != n_patches * groups || b.sensor_totals.size() != n_sensors * groups)
      break;
    kept.push_back(std::move(b));
  }
  if (range.peers) {
    double common = static_cast<double>(kept.size());
    for (double n : range.peers->gather_all({common})) common = std::min(common, n);
    kept.resize(static_cast<std::size_t>(common));
  }
  return kept;
}

}  // namespace

ExchangeResult run_exchange(const ExchangeInput& input, const ExchangeSettings& settings,
                            std::ostream* progress, const ExchangeRange& range) {
  const std::size_t n_patches = input.patch_direct.size();
  const std::size_t n_sensors = input.sensor_direct.size();
  CA_CHECK_EQ(input.patch_rows.size(), n_patches);
  CA_CHECK_EQ(input.sensor_rows.size(), n_sensors);
  CA_CHECK_EQ(input.reflectors.size(), range.total_patches);
  CA_CHECK_EQ(input.patch_area.size(), n_patches);
  CA_CHECK_LE(range.first_patch + n_patches, range.total_patches);
  CA_CHECK(range.peers || n_patches == range.total_patches);
  CA_CHECK_EQ(input.light_bound.size(), input.light_typical.size());
  CA_CHECK(input.light_group.empty() || input.light_group.size() == input.light_bound.size());
  CA_CHECK_GE(settings.max_bounces, 0);

  ExchangeResult result;
  result.patches.resize(n_patches);
  result.sensors.resize(n_sensors);

  // Where gather() finds every patch's previous bounce: local ones, then the fetched ones.
  std::vector<std::uint32_t> remote_ids;
  if (range.peers) {
    remote_ids = remote_sources(input, range);
    range.peers->set_needed(remote_ids);
  }
  std::vector<SymbolicSum> remote;
  std::vector<const SymbolicSum*> lookup(range.total_patches, nullptr);
  const SymbolicSum nothing;
  auto point_lookup = [&](const std::vector<SymbolicSum>& local) {
    std::fill(lookup.begin(), lookup.end(), &nothing);
    for (std::size_t i = 0; i < n_patches; ++i) lookup[range.first_patch + i] = &local[i];
    for (std::size_t k = 0; k < remote_ids.size(); ++k) lookup[remote_ids[k]] = &remote[k];
  };

  std::vector<SymbolicSum> previous(n_patches);
  GroupTotals patch_bound(n_patches, input.light_groups), sensor_bound(n_sensors, input.light_groups);
  std::vector<double> weighted(n_patches);
  for (std::size_t i = 0; i < n_patches; ++i) {
    previous[i] = input.patch_direct[i];
    canonicalize(&previous[i]);
    add_typical(previous[i], input, patch_bound.of(i));
    weighted[i] = input.patch_area[i] * patch_bound.sum(i);
    result.patches[i].push_back(previous[i]);
  }
  double energy0 = 0;
  for (double w : all_values(range.peers, weighted)) energy0 += w;
  double total_energy = energy0;
  for (std::size_t s = 0; s < n_sensors; ++s) {
    SymbolicSum direct = input.sensor_direct[s];
    canonicalize(&direct);
    add_typical(direct, input, sensor_bound.of(s));
    result.sensors[s].push_back(std::move(direct));
  }
  ExchangeStats& stats = result.stats;
  stats.bounce_energy.push_back(energy0 > 0 ? 1.0 : 0.0);
  double pruned_energy = 0;

  const std::size_t receivers = n_patches + n_sensors;
  std::vector<ExchangeBounce> resume = kept_bounces(settings, range, n_patches, n_sensors,
                                                    std::max<std::uint32_t>(input.light_groups, 1));
  const int resumed = static_cast<int>(resume.size());
  if (progress && resumed > 0)
    *progress << "exchange: bounces 1.." << resumed << " from the checkpoint\n";
  std::vector<ReceiverOutcome> outcomes(receivers);
  std::vector<double> per_patch(3 * n_patches);
  for (int d = 1; d <= settings.max_bounces; ++d) {
    ExchangeBounce b;
    if (d <= resumed) {
      b = std::move(resume[static_cast<std::size_t>(d - 1)]);
      patch_bound.values() = b.patch_totals;
      sensor_bound.values() = b.sensor_totals;
    } else {
      if (range.peers) range.peers->fetch(previous, &remote);
      point_lookup(previous);
      b.patches.resize(n_patches);
      b.sensors.resize(n_sensors);
      std::fill(outcomes.begin(), outcomes.end(), ReceiverOutcome{});
      parallel_for(receivers, settings.threads, 64, [&](std::size_t begin, std::size_t end) {
        TermTable table;
        for (std::size_t r = begin; r < end; ++r) {
          ReceiverOutcome& o = outcomes[r];
          if (r < n_patches) {
            SymbolicSum& sum = b.patches[r];
            sum = gather(input.patch_rows[r], lookup, input.reflectors, &table, &o.over_degree);
            prune(&sum, patch_bound.of(r), settings.tolerance, input, &o);
          } else {
            const std::size_t s = r - n_patches;
            SymbolicSum& sum = b.sensors[s];
            sum = gather(input.sensor_rows[s], lookup, input.reflectors, &table, &o.over_degree);
            prune(&sum, sensor_bound.of(s), settings.tolerance, input, &o);
          }
        }
      });
      b.patch_totals = patch_bound.values();
      b.sensor_totals = sensor_bound.values();
      for (std::size_t i = 0; i < n_patches; ++i) {
        per_patch[3 * i] = input.patch_area[i] * outcomes[i].kept_bound;
        per_patch[3 * i + 1] = input.patch_area[i] * patch_bound.sum(i);
        per_patch[3 * i + 2] = input.patch_area[i] * outcomes[i].pruned_bound;
      }
      const std::vector<double> all = all_values(range.peers, per_patch);
      b.pruned_energy = pruned_energy;
      for (std::size_t k = 0; k + 2 < all.size(); k += 3) {
        b.energy += all[k];
        b.total += all[k + 1];
        b.pruned_energy += all[k + 2];
      }
      std::uint64_t pruned = 0, over_degree = 0;
      for (const ReceiverOutcome& o : outcomes) {
        pruned += o.pruned;
        over_degree += o.over_degree;
      }
      b.terms_pruned = range.peers ? range.peers->sum(pruned) : pruned;
      b.terms_over_degree = range.peers ? range.peers->sum(over_degree) : over_degree;
      if (range.keeper) range.keeper->save(d, b);
    }
    pruned_energy = b.pruned_energy;
    total_energy = b.total;
    stats.terms_pruned += b.terms_pruned;
    stats.terms_over_degree += b.terms_over_degree;
    for (std::size_t i = 0; i < n_patches; ++i) result.patches[i].push_back(b.patches[i]);
    for (std::size_t s = 0; s < n_sensors; ++s)
      result.sensors[s].push_back(std::move(b.sensors[s]));
    previous = std::move(b.patches);
    stats.bounces = d;
    const double relative = energy0 > 0 ? b.energy / energy0 : 0.0;
    stats.bounce_energy.push_back(relative);
    if (progress && d > resumed) {
      char line[160];
      std::snprintf(line, sizeof line, "bounce %d: energy bound %.3g of direct, %.3g of total\n", d,
                    relative, b.total > 0 ? b.energy / b.total : 0.0);
      *progress << line << std::flush;
    }
    if (settings.auto_depth && (b.total <= 0 || b.energy / b.total < settings.tolerance)) break;
    if (range.keeper && d > resumed) range.keeper->after_bounce();
  }

  stats.pruned_fraction = total_energy > 0 ? pruned_energy / total_energy : 0.0;
  std::uint64_t kept = 0;
  for (const auto& bounces : result.patches)
    for (const SymbolicSum& s : bounces) kept += s.size();
  for (const auto& bounces : result.sensors)
    for (const SymbolicSum& s : bounces) kept += s.size();
  stats.terms_kept = range.peers ? range.peers->sum(kept) : kept;
  return result;
}

}  // namespace ca
