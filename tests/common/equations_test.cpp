#include "common/evaluation/equations.h"

#include <gtest/gtest.h>

namespace ca {
namespace {

TEST(Monomial, ProductIsIndependentOfOrder) {
  Monomial a, b;
  ASSERT_TRUE(Monomial().times(3, &a));
  ASSERT_TRUE(a.times(1, &a));
  ASSERT_TRUE(Monomial().times(1, &b));
  ASSERT_TRUE(b.times(3, &b));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.degree(), 2);
}

TEST(Monomial, EvaluatesPerChannel) {
  Monomial m;
  ASSERT_TRUE(Monomial().times(0, &m));
  ASSERT_TRUE(m.times(0, &m));
  ASSERT_TRUE(m.times(1, &m));
  const Rgb v = m.evaluate({Rgb(0.5, 0.25, 1.0), Rgb(0.8, 0.8, 0.8)});
  EXPECT_DOUBLE_EQ(v.r, 0.5 * 0.5 * 0.8);
  EXPECT_DOUBLE_EQ(v.g, 0.25 * 0.25 * 0.8);
  EXPECT_DOUBLE_EQ(v.b, 0.8);
}

TEST(Monomial, DegreeIsCappedAtMaximum) {
  Monomial m;
  for (int k = 0; k < Monomial::kMaxDegree; ++k) ASSERT_TRUE(m.times(k, &m));
  Monomial more;
  EXPECT_FALSE(m.times(0, &more));
}

TEST(Monomial, PrintsPowers) {
  Monomial m;
  ASSERT_TRUE(Monomial().times(0, &m));
  ASSERT_TRUE(m.times(0, &m));
  ASSERT_TRUE(m.times(1, &m));
  EXPECT_EQ(m.str({"wall", "glass"}), "wall^2·glass");
  EXPECT_EQ(Monomial().str({}), "1");
}

TEST(Monomial, MultipliesMonomials) {
  Monomial a, b, ab;
  ASSERT_TRUE(Monomial().times(2, &a));
  ASSERT_TRUE(Monomial().times(0, &b));
  ASSERT_TRUE(b.times(2, &b));
  ASSERT_TRUE(a.times(b, &ab));
  EXPECT_EQ(ab.degree(), 3);
  EXPECT_EQ(ab.factor(0), 0);
  EXPECT_EQ(ab.factor(1), 2);
  EXPECT_EQ(ab.factor(2), 2);
}

}  // namespace
}  // namespace ca
