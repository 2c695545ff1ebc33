// Returns, GAE and segment GAE against hand-worked numbers (task/advantage.h).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/task/advantage.h"

namespace nmc::task {
namespace {

// rewards r = [1, 0, 2], values v = [0.5, 1.0, 1.5], gamma = 0.9.
const std::vector<double> kR = {1, 0, 2};
const std::vector<double> kV = {0.5, 1.0, 1.5};

// `got` equals `want` to 1e-12, element by element.
void ExpectNear(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t t = 0; t < want.size(); ++t) EXPECT_NEAR(got[t], want[t], 1e-12) << "t=" << t;
}

TEST(TaskAdvantageTest, DiscountedReturnsByHand) {
  // Terminal: R2 = 2, R1 = 0 + 0.9 * 2 = 1.8, R0 = 1 + 0.9 * 1.8 = 2.62.
  const std::vector<double> r = DiscountedReturns(kR, 0.9);
  ExpectNear(r, {2.62, 1.8, 2.0});
  // Bootstrap 10: R2 = 2 + 9 = 11, R1 = 0 + 9.9 = 9.9, R0 = 1 + 8.91 = 9.91.
  const std::vector<double> b = DiscountedReturns(kR, 0.9, 10.0);
  ExpectNear(b, {9.91, 9.9, 11.0});
  // gamma = 1: plain suffix sums.
  EXPECT_EQ(DiscountedReturns({1, 2, 3, 4}, 1.0), (std::vector<double>{10, 9, 7, 4}));
  EXPECT_TRUE(DiscountedReturns({}, 0.9, 5.0).empty());
}

TEST(TaskAdvantageTest, GaeByHandTerminal) {
  // lambda = 0.8, gamma * lambda = 0.72, v_3 = 0 (terminal):
  // d2 = 2 + 0.9 * 0   - 1.5 = 0.5
  // d1 = 0 + 0.9 * 1.5 - 1.0 = 0.35
  // d0 = 1 + 0.9 * 1.0 - 0.5 = 1.4
  // A2 = 0.5
  // A1 = 0.35 + 0.72 * 0.5  = 0.71
  // A0 = 1.4  + 0.72 * 0.71 = 1.9112
  // returns = A + v = [2.4112, 1.71, 2.0]
  std::vector<double> ret;
  const std::vector<double> a = Gae(kR, kV, 0.0, 0.9, 0.8, &ret);
  ExpectNear(a, {1.9112, 0.71, 0.5});
  ExpectNear(ret, {2.4112, 1.71, 2.0});
  // Without the returns pointer the advantages are the same.
  EXPECT_EQ(Gae(kR, kV, 0.0, 0.9, 0.8), a);
}

TEST(TaskAdvantageTest, GaeByHandBootstrapped) {
  // v_3 = 2 (a cut rollout):
  // d2 = 2 + 0.9 * 2 - 1.5 = 2.3; d1 = 0.35; d0 = 1.4 (as above)
  // A2 = 2.3
  // A1 = 0.35 + 0.72 * 2.3   = 2.006
  // A0 = 1.4  + 0.72 * 2.006 = 2.84432
  std::vector<double> ret = {99};  // overwritten
  const std::vector<double> a = Gae(kR, kV, 2.0, 0.9, 0.8, &ret);
  ExpectNear(a, {2.84432, 2.006, 2.3});
  ExpectNear(ret, {3.34432, 3.006, 3.8});
}

TEST(TaskAdvantageTest, GaeLambdaOneIsReturnsMinusValues) {
  const std::vector<double> r = {0.3, -0.1, 0.0, 1.0};
  const std::vector<double> v = {0.2, 0.7, -0.4, 0.9};
  for (double boot : {0.0, 1.7}) {
    const std::vector<double> R = DiscountedReturns(r, 0.95, boot);
    std::vector<double> ret;
    const std::vector<double> a = Gae(r, v, boot, 0.95, 1.0, &ret);
    ASSERT_EQ(a.size(), r.size());
    for (size_t t = 0; t < r.size(); ++t) {
      EXPECT_NEAR(a[t], R[t] - v[t], 1e-12) << "t=" << t << " boot=" << boot;
      EXPECT_NEAR(ret[t], R[t], 1e-12) << "t=" << t << " boot=" << boot;
    }
  }
}

TEST(TaskAdvantageTest, GaeLambdaZeroIsOneStepTdErrors) {
  // delta_t = r_t + 0.9 * v_{t+1} - v_t with v_3 = 2: [1.4, 0.35, 2.3].
  const std::vector<double> a = Gae(kR, kV, 2.0, 0.9, 0.0);
  ExpectNear(a, {1.4, 0.35, 2.3});
  EXPECT_THROW(Gae({1, 2}, {1}, 0, 0.9, 0.9), InternalError);
}

TEST(TaskAdvantageTest, SegmentGaeAcrossAnEpisodeBoundaryByHand) {
  // One environment's n-step segment of 5 decisions: the last 3 of episode
  // A (kR, kV; it ends with step 2), then the first 2 of episode B, cut
  // there with the critic's value 3 at the cut (gamma 0.9, lambda 0.8).
  // A: as GaeByHandTerminal (no bootstrap from B across the terminal):
  //   A = [1.9112, 0.71, 0.5].
  // B: d4 = -1  + 0.9 * 3   - 0.4 = 1.3
  //    d3 = 0.5 + 0.9 * 0.4 - 0.2 = 0.66
  //    A4 = 1.3; A3 = 0.66 + 0.72 * 1.3 = 1.596; returns A + v = [1.796, 1.7]
  const std::vector<double> r = {1, 0, 2, 0.5, -1};
  const std::vector<double> v = {0.5, 1.0, 1.5, 0.2, 0.4};
  const std::vector<bool> ends = {false, false, true, false, false};
  std::vector<double> ret;
  const std::vector<double> a = SegmentGae(r, v, ends, 3.0, 0.9, 0.8, &ret);
  const std::vector<double> want = {1.9112, 0.71, 0.5, 1.596, 1.3};
  const std::vector<double> want_ret = {2.4112, 1.71, 2.0, 1.796, 1.7};
  ExpectNear(a, want);
  ExpectNear(ret, want_ret);
  // A segment that ends with its episode takes nothing from the bootstrap.
  EXPECT_EQ(SegmentGae(kR, kV, {false, false, true}, 123.0, 0.9, 0.8), Gae(kR, kV, 0.0, 0.9, 0.8));
  // Without ends it is Gae with the bootstrap.
  EXPECT_EQ(SegmentGae(kR, kV, {false, false, false}, 2.0, 0.9, 0.8), Gae(kR, kV, 2.0, 0.9, 0.8));
  EXPECT_THROW(SegmentGae({1, 2}, {1, 2}, {false}, 0, 0.9, 0.9), InternalError);
}

}  // namespace
}  // namespace nmc::task
