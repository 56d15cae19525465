#include "precompute/symbolic_exchange.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "common/error.h"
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

double total_contribution(const SymbolicSum& sum, const std::vector<double>& light_value) {
  double total = 0;
  for (const SymbolicTerm& t : sum) total += contribution(t, light_value);
  return total;
}

struct ReceiverOutcome {
  double kept_bound = 0;
  double pruned_bound = 0;
  std::uint64_t kept = 0;
  std::uint64_t pruned = 0;
  std::uint64_t over_degree = 0;
};

// One bounce for one receiver: gathers the previous bounce of the patches its row reaches.
SymbolicSum gather(const TransferRow& row, const std::vector<SymbolicSum>& previous,
                   const std::vector<Reflector>& reflectors, TermTable* table,
                   std::uint64_t* over_degree) {
  table->clear();
  for (const TransferEntry& e : row) {
    const Reflector& r = reflectors[e.source];
    Monomial factor = e.glazing;
    std::array<double, 3> scale = e.factor;
    if (r.variable >= 0) {
      if (!factor.times(r.variable, &factor)) {
        *over_degree += previous[e.source].size();
        continue;
      }
    } else {
      if (r.fixed.max_component() <= 0) continue;
      scale = {scale[0] * r.fixed.r, scale[1] * r.fixed.g, scale[2] * r.fixed.b};
    }
    for (const SymbolicTerm& t : previous[e.source]) {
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
// typical total; the kept and pruned energies are counted at typical light values.
void prune(SymbolicSum* sum, double* running_typical, double tolerance, const ExchangeInput& in,
           ReceiverOutcome* outcome) {
  *running_typical += total_contribution(*sum, in.light_typical);
  const double threshold = tolerance * *running_typical;
  std::size_t kept = 0;
  for (const SymbolicTerm& t : *sum) {
    const double bound = contribution(t, in.light_bound);
    const double typical = contribution(t, in.light_typical);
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
  const std::size_t n_patches = input.patch_direct.size();
  const std::size_t n_sensors = input.sensor_direct.size();
  CA_CHECK_EQ(input.patch_rows.size(), n_patches);
  CA_CHECK_EQ(input.sensor_rows.size(), n_sensors);
  CA_CHECK_EQ(input.reflectors.size(), n_patches);
  CA_CHECK_EQ(input.patch_area.size(), n_patches);
  CA_CHECK_EQ(input.light_bound.size(), input.light_typical.size());
  CA_CHECK_GE(settings.max_bounces, 0);

  ExchangeResult result;
  result.patches.resize(n_patches);
  result.sensors.resize(n_sensors);

  std::vector<SymbolicSum> previous(n_patches);
  std::vector<double> patch_bound(n_patches), sensor_bound(n_sensors);
  double energy0 = 0;
  for (std::size_t i = 0; i < n_patches; ++i) {
    previous[i] = input.patch_direct[i];
    canonicalize(&previous[i]);
    patch_bound[i] = total_contribution(previous[i], input.light_typical);
    energy0 += input.patch_area[i] * patch_bound[i];
    result.patches[i].push_back(previous[i]);
  }
  for (std::size_t s = 0; s < n_sensors; ++s) {
    SymbolicSum direct = input.sensor_direct[s];
    canonicalize(&direct);
    sensor_bound[s] = total_contribution(direct, input.light_typical);
    result.sensors[s].push_back(std::move(direct));
  }
  ExchangeStats& stats = result.stats;
  stats.bounce_energy.push_back(energy0 > 0 ? 1.0 : 0.0);
  double pruned_energy = 0;

  const std::size_t receivers = n_patches + n_sensors;
  std::vector<ReceiverOutcome> outcomes(receivers);
  for (int d = 1; d <= settings.max_bounces; ++d) {
    std::vector<SymbolicSum> next(n_patches);
    std::fill(outcomes.begin(), outcomes.end(), ReceiverOutcome{});
    parallel_for(receivers, settings.threads, 64, [&](std::size_t begin, std::size_t end) {
      TermTable table;
      for (std::size_t r = begin; r < end; ++r) {
        ReceiverOutcome& o = outcomes[r];
        if (r < n_patches) {
          next[r] = gather(input.patch_rows[r], previous, input.reflectors, &table, &o.over_degree);
          prune(&next[r], &patch_bound[r], settings.tolerance, input, &o);
        } else {
          const std::size_t s = r - n_patches;
          SymbolicSum sum =
              gather(input.sensor_rows[s], previous, input.reflectors, &table, &o.over_degree);
          prune(&sum, &sensor_bound[s], settings.tolerance, input, &o);
          result.sensors[s].push_back(std::move(sum));
        }
      }
    });
    double energy = 0, total = 0;
    for (std::size_t i = 0; i < n_patches; ++i) {
      energy += input.patch_area[i] * outcomes[i].kept_bound;
      total += input.patch_area[i] * patch_bound[i];
      pruned_energy += input.patch_area[i] * outcomes[i].pruned_bound;
    }
    for (const ReceiverOutcome& o : outcomes) {
      stats.terms_pruned += o.pruned;
      stats.terms_over_degree += o.over_degree;
    }
    for (std::size_t i = 0; i < n_patches; ++i) result.patches[i].push_back(next[i]);
    previous = std::move(next);
    stats.bounces = d;
    const double relative = energy0 > 0 ? energy / energy0 : 0.0;
    stats.bounce_energy.push_back(relative);
    if (progress) {
      char line[160];
      std::snprintf(line, sizeof line, "bounce %d: energy bound %.3g of direct, %.3g of total\n", d,
                    relative, total > 0 ? energy / total : 0.0);
      *progress << line << std::flush;
    }
    if (settings.auto_depth && (total <= 0 || energy / total < settings.tolerance)) break;
  }

  double total_energy = 0;
  for (std::size_t i = 0; i < n_patches; ++i) total_energy += input.patch_area[i] * patch_bound[i];
  stats.pruned_fraction = total_energy > 0 ? pruned_energy / total_energy : 0.0;
  for (const auto& bounces : result.patches)
    for (const SymbolicSum& s : bounces) stats.terms_kept += s.size();
  for (const auto& bounces : result.sensors)
    for (const SymbolicSum& s : bounces) stats.terms_kept += s.size();
  return result;
}

}  // namespace ca
