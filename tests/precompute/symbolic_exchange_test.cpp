#include "precompute/symbolic_exchange.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace ca {
namespace {

// n patches that all see each other equally (F_ij = 1/n, self included): an idealised
// closed enclosure where every bounce multiplies by ρ.
ExchangeInput uniform_enclosure(int n, const Reflector& reflector) {
  ExchangeInput in;
  for (int i = 0; i < n; ++i) {
    in.patch_direct.push_back({{0, Monomial(), {1.0, 1.0, 1.0}}});
    TransferRow row;
    for (int j = 0; j < n; ++j) row.push_back({static_cast<std::uint32_t>(j), Monomial(), {1.0 / n, 1.0 / n, 1.0 / n}});
    in.patch_rows.push_back(row);
    in.reflectors.push_back(reflector);
    in.patch_area.push_back(1.0);
  }
  in.light_bound = {1.0};
  in.light_typical = {1.0};
  return in;
}

TEST(SymbolicExchange, EditableReflectanceRaisesMonomialDegreePerBounce) {
  ExchangeInput in = uniform_enclosure(4, Reflector{0, {}});
  ExchangeSettings settings;
  settings.max_bounces = 3;
  settings.tolerance = 0;
  const ExchangeResult r = run_exchange(in, settings, nullptr);
  ASSERT_EQ(r.patches[0].size(), 4u);
  for (int d = 0; d <= 3; ++d) {
    ASSERT_EQ(r.patches[2][d].size(), 1u) << "bounce " << d;
    EXPECT_EQ(r.patches[2][d][0].monomial.degree(), d);
    EXPECT_NEAR(r.patches[2][d][0].coefficient[1], 1.0, 1e-12);
  }
}

TEST(SymbolicExchange, FixedReflectanceIsFoldedIntoCoefficientsPerChannel) {
  ExchangeInput in = uniform_enclosure(3, Reflector{-1, Rgb(0.5, 0.25, 0.1)});
  ExchangeSettings settings;
  settings.max_bounces = 2;
  settings.tolerance = 0;
  const ExchangeResult r = run_exchange(in, settings, nullptr);
  const SymbolicTerm& t = r.patches[1][2][0];
  EXPECT_EQ(t.monomial.degree(), 0);
  EXPECT_NEAR(t.coefficient[0], 0.25, 1e-12);
  EXPECT_NEAR(t.coefficient[1], 0.0625, 1e-12);
  EXPECT_NEAR(t.coefficient[2], 0.01, 1e-12);
}

TEST(SymbolicExchange, TermsWithEqualKeysMerge) {
  // Two lights reaching patch 0 by two routes each still give one term per light.
  ExchangeInput in;
  in.patch_direct = {{}, {{0, Monomial(), {1, 1, 1}}, {1, Monomial(), {2, 2, 2}}},
                     {{0, Monomial(), {3, 3, 3}}}};
  in.patch_rows = {{{1, Monomial(), {0.2, 0.2, 0.2}}, {2, Monomial(), {0.3, 0.3, 0.3}}}, {}, {}};
  in.reflectors = {Reflector{0, {}}, Reflector{0, {}}, Reflector{0, {}}};
  in.patch_area = {1, 1, 1};
  in.light_bound = {1, 1};
  in.light_typical = {1, 1};
  ExchangeSettings settings;
  settings.max_bounces = 1;
  settings.tolerance = 0;
  const ExchangeResult r = run_exchange(in, settings, nullptr);
  ASSERT_EQ(r.patches[0][1].size(), 2u);
  EXPECT_NEAR(r.patches[0][1][0].coefficient[0], 0.2 * 1 + 0.3 * 3, 1e-12);
  EXPECT_NEAR(r.patches[0][1][1].coefficient[0], 0.2 * 2, 1e-12);
}

TEST(SymbolicExchange, SmallTermsArePrunedAndCounted) {
  ExchangeInput in;
  in.patch_direct = {{{0, Monomial(), {1, 1, 1}}}, {{0, Monomial(), {1, 1, 1}}, {1, Monomial(), {1e-9, 1e-9, 1e-9}}}};
  in.patch_rows = {{{1, Monomial(), {0.5, 0.5, 0.5}}}, {}};
  in.reflectors = {Reflector{0, {}}, Reflector{0, {}}};
  in.patch_area = {1, 1};
  in.light_bound = {1, 1};
  in.light_typical = {1, 1};
  ExchangeSettings settings;
  settings.max_bounces = 1;
  settings.tolerance = 1e-4;
  const ExchangeResult r = run_exchange(in, settings, nullptr);
  ASSERT_EQ(r.patches[0][1].size(), 1u);
  EXPECT_EQ(r.patches[0][1][0].light, 0u);
  EXPECT_EQ(r.stats.terms_pruned, 1u);
  EXPECT_GT(r.stats.pruned_fraction, 0.0);
}

TEST(SymbolicExchange, EachLightGroupIsPrunedAgainstItsOwnTotal) {
  // A bright sky and a dim emitter reach patch 0 through patch 1: the emitter's term is far
  // below the tolerance of the sum, but not of its own group, and must stay.
  ExchangeInput in;
  in.patch_direct = {{}, {{0, Monomial(), {1, 1, 1}}, {1, Monomial(), {1e-7, 1e-7, 1e-7}}}};
  in.patch_rows = {{{1, Monomial(), {0.5, 0.5, 0.5}}}, {}};
  in.reflectors = {Reflector{0, {}}, Reflector{0, {}}};
  in.patch_area = {1, 1};
  in.light_bound = {1, 1};
  in.light_typical = {1, 1};
  ExchangeSettings settings;
  settings.max_bounces = 1;
  settings.tolerance = 1e-4;
  EXPECT_EQ(run_exchange(in, settings, nullptr).patches[0][1].size(), 1u);
  in.light_group = {0, 1};
  in.light_groups = 2;
  EXPECT_EQ(run_exchange(in, settings, nullptr).patches[0][1].size(), 2u);
}

TEST(SymbolicExchange, AutomaticDepthStopsWhenBounceEnergyIsBelowTolerance) {
  ExchangeInput in = uniform_enclosure(4, Reflector{-1, Rgb::gray(0.1)});
  ExchangeSettings settings;
  settings.max_bounces = 20;
  settings.auto_depth = true;
  settings.tolerance = 1e-3;
  const ExchangeResult r = run_exchange(in, settings, nullptr);
  // 0.1^d of the direct energy: below 1e-3 of the total from d = 3 on.
  EXPECT_EQ(r.stats.bounces, 3);
}

TEST(SymbolicExchange, ResultDoesNotDependOnThreadCount) {
  ExchangeInput in = uniform_enclosure(200, Reflector{0, {}});
  for (std::size_t i = 0; i < in.patch_rows.size(); ++i)
    for (auto& e : in.patch_rows[i]) e.factor[0] *= 1.0 + 1e-3 * static_cast<double>((i * 7 + e.source) % 13);
  ExchangeSettings one;
  one.max_bounces = 3;
  one.threads = 1;
  ExchangeSettings two = one;
  two.threads = 2;
  const ExchangeResult a = run_exchange(in, one, nullptr);
  const ExchangeResult b = run_exchange(in, two, nullptr);
  for (std::size_t i = 0; i < a.patches.size(); ++i)
    for (int d = 0; d <= 3; ++d) {
      ASSERT_EQ(a.patches[i][d].size(), b.patches[i][d].size());
      for (std::size_t k = 0; k < a.patches[i][d].size(); ++k)
        EXPECT_EQ(a.patches[i][d][k].coefficient, b.patches[i][d][k].coefficient);
    }
}

}  // namespace
// Keeps the bounces in memory, as the checkpoint keeps them on disk.
struct MemoryKeeper : BounceKeeper {
  bool load(int bounce, std::size_t patches, std::size_t sensors,
            ExchangeBounce* out) const override {
    const auto it = kept.find(bounce);
    if (it == kept.end() || it->second.patches.size() != patches ||
        it->second.sensors.size() != sensors)
      return false;
    *out = it->second;
    return true;
  }
  void save(int bounce, const ExchangeBounce& b) const override { kept[bounce] = b; }
  void after_bounce() const override { ++after; }
  mutable std::map<int, ExchangeBounce> kept;
  mutable int after = 0;
};

void expect_same_sums(const std::vector<std::vector<SymbolicSum>>& a,
                      const std::vector<std::vector<SymbolicSum>>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size()) << "receiver " << i;
    for (std::size_t d = 0; d < a[i].size(); ++d) {
      ASSERT_EQ(a[i][d].size(), b[i][d].size()) << "receiver " << i << " bounce " << d;
      for (std::size_t k = 0; k < a[i][d].size(); ++k) {
        EXPECT_EQ(a[i][d][k].light, b[i][d][k].light);
        EXPECT_EQ(a[i][d][k].monomial, b[i][d][k].monomial);
        EXPECT_EQ(a[i][d][k].coefficient, b[i][d][k].coefficient);
      }
    }
  }
}

TEST(SymbolicExchange, ResumedAfterKeptBouncesGivesTheSameResult) {
  // Two light groups, a sensor, pruning at every bounce: the running totals matter.
  ExchangeInput in = uniform_enclosure(12, Reflector{0, {}});
  for (std::size_t i = 0; i < in.patch_rows.size(); ++i) {
    in.patch_direct[i].push_back({1, Monomial(), {1e-3 * double(i % 5), 2e-4, 1e-5}});
    for (auto& e : in.patch_rows[i]) e.factor[1] *= 1.0 + 0.1 * double((i * 5 + e.source) % 7);
    if (i % 3 == 0) in.reflectors[i] = Reflector{-1, Rgb(0.4, 0.5, 0.6)};
  }
  in.sensor_direct = {{{0, Monomial(), {2, 2, 2}}}};
  in.sensor_rows = {in.patch_rows[4]};
  in.light_bound = {1, 1};
  in.light_typical = {1, 0.5};
  in.light_group = {0, 1};
  in.light_groups = 2;
  ExchangeSettings settings;
  settings.max_bounces = 5;
  settings.tolerance = 2e-3;
  const std::uint32_t n = static_cast<std::uint32_t>(in.patch_direct.size());
  const ExchangeResult whole = run_exchange(in, settings, nullptr);
  ASSERT_GT(whole.stats.terms_pruned, 0u);

  MemoryKeeper keeper;
  const ExchangeResult kept = run_exchange(in, settings, nullptr, {0, n, nullptr, &keeper});
  EXPECT_EQ(keeper.kept.size(), 5u);
  EXPECT_EQ(keeper.after, 5);
  expect_same_sums(whole.patches, kept.patches);
  // Killed after bounce 2: the rerun reads 1..2 and forms 3..5.
  keeper.kept.erase(3);
  keeper.kept.erase(4);
  keeper.kept.erase(5);
  keeper.after = 0;
  const ExchangeResult resumed = run_exchange(in, settings, nullptr, {0, n, nullptr, &keeper});
  EXPECT_EQ(keeper.after, 3);
  expect_same_sums(whole.patches, resumed.patches);
  expect_same_sums(whole.sensors, resumed.sensors);
  EXPECT_EQ(resumed.stats.bounces, whole.stats.bounces);
  EXPECT_EQ(resumed.stats.bounce_energy, whole.stats.bounce_energy);
  EXPECT_EQ(resumed.stats.pruned_fraction, whole.stats.pruned_fraction);
  EXPECT_EQ(resumed.stats.terms_pruned, whole.stats.terms_pruned);
  EXPECT_EQ(resumed.stats.terms_kept, whole.stats.terms_kept);
}

}  // namespace ca
