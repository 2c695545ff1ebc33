// Bootstrap intervals against answers known in closed form.
#include "nmc/core/bootstrap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace nmc {
namespace {

TEST(BootstrapTest, TwoValuesGiveTheWholeRange) {
  // Resampled means of {0, 1}: 0 (1/4), 0.5 (1/2), 1 (1/4), so the 2.5% and
  // 97.5% quantiles are 0 and 1.
  const Interval i = BootstrapMean({0, 1});
  EXPECT_EQ(i.n, 2);
  EXPECT_DOUBLE_EQ(i.mean, 0.5);
  EXPECT_DOUBLE_EQ(i.lo, 0);
  EXPECT_DOUBLE_EQ(i.hi, 1);
}

TEST(BootstrapTest, ConstantSampleHasNoWidthAndEmptyIsZero) {
  const Interval i = BootstrapMean(std::vector<double>(50, 3.25));
  EXPECT_DOUBLE_EQ(i.mean, 3.25);
  EXPECT_DOUBLE_EQ(i.lo, 3.25);
  EXPECT_DOUBLE_EQ(i.hi, 3.25);
  const Interval e = BootstrapMean({});
  EXPECT_EQ(e.n, 0);
  EXPECT_EQ(e.lo, 0);
}

TEST(BootstrapTest, HalfOfFourHundredMatchesTheNormalInterval) {
  // 200 successes in 400: the normal approximation gives 0.5 +- 1.96 x
  // sqrt(0.25 / 400) = [0.451, 0.549].
  std::vector<double> x(400, 0.0);
  for (int i = 0; i < 200; ++i) x[2 * i] = 1;
  const Interval i = BootstrapMean(x);
  const double half = 1.959964 * std::sqrt(0.25 / 400);
  EXPECT_NEAR(i.lo, 0.5 - half, 0.006);
  EXPECT_NEAR(i.hi, 0.5 + half, 0.006);
  // The 90% interval is narrower: 1.645 instead of 1.96.
  BootstrapConfig c;
  c.level = 0.9;
  const Interval n90 = BootstrapMean(x, c);
  EXPECT_NEAR(n90.hi - n90.lo, 2 * 1.644854 * std::sqrt(0.25 / 400), 0.008);
}

TEST(BootstrapTest, DeterministicGivenTheSeed) {
  std::vector<double> x;
  for (int i = 0; i < 97; ++i) x.push_back(std::fmod(i * 0.37, 1.0));
  const Interval a = BootstrapMean(x), b = BootstrapMean(x);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  BootstrapConfig c;
  c.seed = 2;
  const Interval d = BootstrapMean(x, c);
  EXPECT_NE(a.lo, d.lo);
  EXPECT_NEAR(a.lo, d.lo, 0.02);
}

TEST(BootstrapTest, PairsStayTogether) {
  // b varies from 0 to 1 but a is always b + 0.25: the paired difference
  // is exactly 0.25 (no width), and it is never <= 0.
  std::vector<double> a, b;
  for (int i = 0; i < 60; ++i) {
    b.push_back(i % 2);
    a.push_back(b.back() + 0.25);
  }
  const Interval p = PairedBootstrap(a, b);
  EXPECT_TRUE(p.paired);
  EXPECT_DOUBLE_EQ(p.mean, 0.25);
  EXPECT_DOUBLE_EQ(p.lo, 0.25);
  EXPECT_DOUBLE_EQ(p.hi, 0.25);
  EXPECT_EQ(p.share_not_above, 0);
  EXPECT_TRUE(p.ToJson().contains("p_not_above"));
  // Identical agents: difference 0 everywhere, every resample <= 0.
  const Interval same = PairedBootstrap(b, b);
  EXPECT_EQ(same.hi, 0);
  EXPECT_EQ(same.share_not_above, 1);
  // Unpaired, the two means' intervals would overlap widely.
  const Interval ia = BootstrapMean(a), ib = BootstrapMean(b);
  EXPECT_LT(ia.lo, ib.hi);
  EXPECT_FALSE(BootstrapMean(a).ToJson().contains("p_not_above"));
}

}  // namespace
}  // namespace nmc
