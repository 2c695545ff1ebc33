// The spawn curriculum (task/curriculum.h): alpha's decay when the success
// rate crosses its threshold, its bounds, the spawn draws and the state's
// JSON round trip.
#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/json_util.h"
#include "nmc/core/rng.h"
#include "nmc/task/curriculum.h"

namespace nmc::task {
namespace {

CurriculumConfig SmallWindow() {
  CurriculumConfig c;
  c.window = 10;
  c.check_every = 1;
  return c;
}

TEST(TaskCurriculumTest, AlphaStaysOneUntilTheWindowIsFull) {
  Curriculum c(SmallWindow());
  EXPECT_EQ(c.alpha(), 1.0);
  EXPECT_EQ(c.Rate(), 0.0);
  for (int i = 0; i < 9; ++i) {
    EXPECT_FALSE(c.Record(true, 100 * (i + 1))) << i;
    EXPECT_EQ(c.alpha(), 1.0) << i;
  }
  EXPECT_DOUBLE_EQ(c.Rate(), 1.0);
  EXPECT_TRUE(c.history().empty());
  EXPECT_EQ(c.episodes(), 9);
}

TEST(TaskCurriculumTest, CrossingDecaysAlphaAndClearsTheWindow) {
  Curriculum c(SmallWindow());
  for (int i = 0; i < 9; ++i) c.Record(true, 10 * (i + 1));
  EXPECT_TRUE(c.Record(true, 100));
  EXPECT_DOUBLE_EQ(c.alpha(), 0.9);
  EXPECT_EQ(c.Rate(), 0.0);  // the window starts empty
  ASSERT_EQ(c.history().size(), 1u);
  EXPECT_EQ(c.history()[0].episodes, 10);
  EXPECT_EQ(c.history()[0].env_steps, 100);
  EXPECT_DOUBLE_EQ(c.history()[0].rate, 1.0);
  EXPECT_DOUBLE_EQ(c.history()[0].alpha, 0.9);
  // The window must fill again before the next crossing: 9 more successes
  // change nothing, the 10th multiplies by 0.9 again.
  for (int i = 0; i < 9; ++i) EXPECT_FALSE(c.Record(true, 200 + i)) << i;
  EXPECT_DOUBLE_EQ(c.alpha(), 0.9);
  EXPECT_TRUE(c.Record(true, 300));
  EXPECT_NEAR(c.alpha(), 0.81, 1e-12);
  ASSERT_EQ(c.history().size(), 2u);
  EXPECT_EQ(c.history()[1].episodes, 20);
  EXPECT_EQ(c.history()[1].env_steps, 300);
}

TEST(TaskCurriculumTest, ExactlyFortyPercentCrosses) {
  Curriculum c(SmallWindow());
  for (int i = 0; i < 6; ++i) EXPECT_FALSE(c.Record(false, i));
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(c.Record(true, 6 + i));
  EXPECT_TRUE(c.Record(true, 9));  // 4 of 10
  EXPECT_DOUBLE_EQ(c.alpha(), 0.9);
  ASSERT_EQ(c.history().size(), 1u);
  EXPECT_DOUBLE_EQ(c.history()[0].rate, 0.4);
}

TEST(TaskCurriculumTest, RateUnderFortyPercentKeepsAlpha) {
  Curriculum c(SmallWindow());
  // 3 of 10, then a sliding window that never holds 4 successes.
  const std::vector<bool> seq = {true, false, false, true, false, false, true, false, false, false,
                                 true, false, false, false, false, false, true, false, false};
  for (size_t i = 0; i < seq.size(); ++i) {
    EXPECT_FALSE(c.Record(seq[i], static_cast<int64_t>(i))) << i;
    EXPECT_EQ(c.alpha(), 1.0) << i;
  }
  EXPECT_LT(c.Rate(), 0.4);
  EXPECT_TRUE(c.history().empty());
  // The window (seq[9..18] = f t f f f f f t f f, 2 of 10) slides:
  EXPECT_FALSE(c.Record(true, 100));  // drops seq[9] = f:  t f f f f f t f f t, 3
  EXPECT_FALSE(c.Record(true, 101));  // drops seq[10] = t: f f f f f t f f t t, 3
  EXPECT_TRUE(c.Record(true, 102));   // drops seq[11] = f: 4 of 10
  EXPECT_DOUBLE_EQ(c.alpha(), 0.9);
}

TEST(TaskCurriculumTest, MinAlphaBoundsTheDecay) {
  CurriculumConfig cfg = SmallWindow();
  cfg.window = 1;
  cfg.min_alpha = 0.7;
  Curriculum c(cfg);
  EXPECT_TRUE(c.Record(true, 1));
  EXPECT_DOUBLE_EQ(c.alpha(), 0.9);
  EXPECT_TRUE(c.Record(true, 2));
  EXPECT_NEAR(c.alpha(), 0.81, 1e-12);
  EXPECT_TRUE(c.Record(true, 3));
  EXPECT_DOUBLE_EQ(c.alpha(), 0.729);
  c.Record(true, 4);
  EXPECT_DOUBLE_EQ(c.alpha(), 0.7);
  c.Record(true, 5);
  EXPECT_DOUBLE_EQ(c.alpha(), 0.7);
}

// Draws `n` indices and returns the set seen; every one must lie in
// [lo, hi].
std::set<int> Draws(const Curriculum& c, int first, int last, int lo, int hi, int n) {
  Rng rng(7);
  std::set<int> seen;
  for (int i = 0; i < n; ++i) {
    const int k = c.SampleIndex(first, last, &rng);
    EXPECT_GE(k, lo);
    EXPECT_LE(k, hi);
    seen.insert(k);
  }
  return seen;
}

TEST(TaskCurriculumTest, SampleIndexRange) {
  Curriculum c(SmallWindow());
  // alpha = 1: [3, 13], both ends drawn.
  std::set<int> seen = Draws(c, 3, 13, 3, 13, 2000);
  EXPECT_EQ(seen.size(), 11u);
  EXPECT_TRUE(seen.count(3));
  EXPECT_TRUE(seen.count(13));
  // alpha = 0.9: [3, 3 + floor(0.9 * 10)] = [3, 12].
  for (int i = 0; i < 10; ++i) c.Record(true, i);
  ASSERT_DOUBLE_EQ(c.alpha(), 0.9);
  seen = Draws(c, 3, 13, 3, 12, 2000);
  EXPECT_TRUE(seen.count(3));
  EXPECT_TRUE(seen.count(12));
  EXPECT_FALSE(seen.count(13));
  // alpha = 0.5 over [0, 7]: [0, floor(3.5)] = [0, 3].
  CurriculumConfig half;
  half.alpha = 0.5;
  seen = Draws(Curriculum(half), 0, 7, 0, 3, 1000);
  EXPECT_EQ(seen, (std::set<int>{0, 1, 2, 3}));
  // A one-state trajectory.
  seen = Draws(Curriculum(half), 5, 5, 5, 5, 10);
  EXPECT_EQ(seen, (std::set<int>{5}));
}

TEST(TaskCurriculumTest, JsonRoundTripKeepsFutureBehaviour) {
  CurriculumConfig cfg;
  cfg.window = 10;
  cfg.check_every = 3;
  Curriculum a(cfg);
  // 23 episodes: one crossing, then a partly filled window.
  for (int i = 0; i < 23; ++i) a.Record(i % 3 != 0, 10 * i);
  ASSERT_FALSE(a.history().empty());
  ASSERT_LT(a.alpha(), 1.0);
  // Through text, as a checkpoint would store it.
  const Json saved = Json::parse(a.ToJson().dump());
  Curriculum b(cfg);
  b.LoadState(JsonReader(saved, "curriculum.json"));
  EXPECT_EQ(b.alpha(), a.alpha());
  EXPECT_EQ(b.episodes(), a.episodes());
  EXPECT_EQ(b.Rate(), a.Rate());
  ASSERT_EQ(b.history().size(), a.history().size());
  EXPECT_EQ(b.history()[0].episodes, a.history()[0].episodes);
  EXPECT_EQ(b.history()[0].env_steps, a.history()[0].env_steps);
  EXPECT_EQ(b.history()[0].rate, a.history()[0].rate);
  EXPECT_EQ(b.history()[0].alpha, a.history()[0].alpha);
  EXPECT_EQ(b.ToJson(), a.ToJson());
  // The same future: every Record answer, alpha and draw agree.
  Curriculum fresh(cfg);  // control: a curriculum without the state differs
  Rng ra(3), rb(3);
  int changes = 0;
  bool fresh_differs = false;
  for (int i = 0; i < 60; ++i) {
    const bool s = (i % 4 != 1);
    const bool ca = a.Record(s, 1000 + i);
    EXPECT_EQ(b.Record(s, 1000 + i), ca) << i;
    changes += ca;
    if (fresh.Record(s, 1000 + i) != ca || fresh.alpha() != a.alpha()) fresh_differs = true;
    EXPECT_EQ(b.alpha(), a.alpha()) << i;
    EXPECT_EQ(b.SampleIndex(0, 40, &rb), a.SampleIndex(0, 40, &ra)) << i;
  }
  EXPECT_GT(changes, 0);
  EXPECT_TRUE(fresh_differs);
  EXPECT_EQ(b.ToJson(), a.ToJson());
}

TEST(TaskCurriculumTest, ConfigJson) {
  CurriculumConfig c;
  c.alpha = 0.8;
  c.window = 30;
  c.check_every = 5;
  const Json j = CurriculumConfigToJson(c);
  const CurriculumConfig back = CurriculumConfigFromJson(JsonReader(j, "test"));
  EXPECT_EQ(back.alpha, 0.8);
  EXPECT_EQ(back.window, 30);
  EXPECT_EQ(back.check_every, 5);
  EXPECT_EQ(back.decay, 0.9);
  const Json bad = {{"window", 0}};
  EXPECT_THROW(CurriculumConfigFromJson(JsonReader(bad, "test")), InputError);
  const Json bad_alpha = {{"alpha", 1.5}};
  EXPECT_THROW(CurriculumConfigFromJson(JsonReader(bad_alpha, "test")), InputError);
}

}  // namespace
}  // namespace nmc::task
