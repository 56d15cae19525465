#include "precompute/distribution.h"

#include <gtest/gtest.h>

#include <vector>

namespace ca {
namespace {

TEST(BalancedRanges, EqualCostsSplitEvenly) {
  const std::vector<double> cost(10, 1.0);
  EXPECT_EQ(balanced_ranges(cost, 2), (std::vector<std::uint32_t>{0, 5, 10}));
  EXPECT_EQ(balanced_ranges(cost, 1), (std::vector<std::uint32_t>{0, 10}));
}

TEST(BalancedRanges, CheapItemsGoTogether) {
  // Four expensive items then eight nearly free ones (glazing): two ranges of two each.
  std::vector<double> cost(4, 1.0);
  cost.insert(cost.end(), 8, 0.01);
  const std::vector<std::uint32_t> starts = balanced_ranges(cost, 2);
  EXPECT_EQ(starts.front(), 0u);
  EXPECT_EQ(starts[1], 2u);
  EXPECT_EQ(starts.back(), 12u);
}

TEST(BalancedRanges, MorePartsThanItemsLeavesEmptyRanges) {
  const std::vector<double> cost(2, 1.0);
  const std::vector<std::uint32_t> starts = balanced_ranges(cost, 4);
  ASSERT_EQ(starts.size(), 5u);
  for (std::size_t r = 1; r < starts.size(); ++r) EXPECT_LE(starts[r - 1], starts[r]);
  EXPECT_EQ(starts.back(), 2u);
}

}  // namespace
}  // namespace ca
