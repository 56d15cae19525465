#include <gtest/gtest.h>

#include <cmath>

#include "precompute/symbolic_exchange.h"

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
}  // namespace ca
