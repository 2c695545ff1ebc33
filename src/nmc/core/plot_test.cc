// Tests of the charts: LineChart draws every series in its colour, fills
// bands only where asked, keeps a fixed y range, and rejects series whose
// sizes disagree; the bar charts keep their size.

#include "nmc/core/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/image.h"

namespace nmc {
namespace {

bool Same(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

// Pixels exactly of colour c in rows [y0, y1).
int CountColor(const Image& img, Rgb c, int y0 = 0, int y1 = -1) {
  if (y1 < 0) y1 = img.height;
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < img.width; ++x) n += Same(img.Get(x, y), c);
  return n;
}

// Pixels that are c blended over white with a weight in [0.1, 0.6]: the
// band's tint (lines are drawn in the pure colour, the background is white).
int CountTint(const Image& img, Rgb c) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb p = img.Get(x, y);
      const double t = (255.0 - p.r) / std::max(1.0, 255.0 - c.r);
      if (t < 0.1 || t > 0.6) continue;
      auto close = [&](uint8_t v, uint8_t cv) {
        return std::abs(v - (255.0 - t * (255.0 - cv))) < 3;
      };
      n += close(p.g, c.g) && close(p.b, c.b);
    }
  return n;
}

LineSeries Line(const std::string& name, std::vector<double> x,
                std::vector<double> y) {
  LineSeries s;
  s.name = name;
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

LineChartOptions Axes(double y_min, double y_max) {
  LineChartOptions o;
  o.x_label = "env steps";
  o.y_label = "success (%)";
  o.y_min = y_min;
  o.y_max = y_max;
  return o;
}

std::vector<LineSeries> TwoCurves(bool bands) {
  LineSeries a = Line("BC+A3C", {0, 1e5, 2e5, 3e5}, {30, 45, 55, 60});
  LineSeries b = Line("A3C", {0, 1e5, 2e5, 3e5}, {5, 8, 12, 20});
  if (bands) {
    a.lower = {25, 40, 50, 52};
    a.upper = {35, 50, 62, 70};
  }
  LineSeries random = Line("random", {0, 3e5}, {10, 10});
  random.dashed = true;
  return {a, b, random};
}

TEST(PlotTest, LineChartDrawsEverySeriesInItsColour) {
  const Image img = LineChart("fig", TwoCurves(false), Axes(0, 100));
  EXPECT_EQ(img.width, 720);
  EXPECT_EQ(img.height, 420);
  for (int i = 0; i < 3; ++i)
    EXPECT_GT(CountColor(img, SeriesColor(i)), 100) << "series " << i;
  // A colour that no series uses does not appear.
  EXPECT_EQ(CountColor(img, SeriesColor(3)), 0);
}

TEST(PlotTest, LineChartFillsBandsOnlyWhereAsked) {
  const Image plain = LineChart("fig", TwoCurves(false), Axes(0, 100));
  const Image banded = LineChart("fig", TwoCurves(true), Axes(0, 100));
  EXPECT_LT(CountTint(plain, SeriesColor(0)), 50);
  // The band spans about 10 of 100 units over the whole plot width: well
  // over a thousand pixels.
  EXPECT_GT(CountTint(banded, SeriesColor(0)), 2000);
  // The un-banded series gets no band.
  EXPECT_LT(CountTint(banded, SeriesColor(1)), 50);
}

TEST(PlotTest, LineChartHonoursExplicitColours) {
  std::vector<LineSeries> s = TwoCurves(false);
  const Rgb magenta{200, 0, 200};
  s[2].color = magenta;
  const Image img = LineChart("fig", s);
  EXPECT_GT(CountColor(img, magenta), 50);
  EXPECT_EQ(CountColor(img, SeriesColor(2)), 0);
}

TEST(PlotTest, LineChartFixedRangePutsValuesWhereExpected) {
  // y = 100 on a fixed 0..100 axis is the top of the plot, y = 0 the bottom:
  // the top line's pixels lie in the upper quarter, the bottom's in the lower.
  const Rgb top{200, 0, 0}, low{0, 0, 200};
  LineSeries a = Line("top", {0, 1}, {100, 100});
  a.color = top;
  LineSeries b = Line("low", {0, 1}, {0, 0});
  b.color = low;
  const Image img = LineChart("fig", {a, b}, Axes(0, 100));
  EXPECT_GT(CountColor(img, top, 0, img.height / 4), 300);
  EXPECT_GT(CountColor(img, low, img.height / 2, img.height), 300);
}

TEST(PlotTest, LineChartBreaksLinesAtMissingValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Rgb c{0, 160, 0};
  LineSeries whole = Line("", {0, 1, 2}, {1, 1, 1});
  whole.color = c;
  LineSeries gap = Line("", {0, 1, 2}, {1, nan, 1});
  gap.color = c;
  EXPECT_GT(CountColor(LineChart("t", {whole}), c),
            CountColor(LineChart("t", {gap}), c) + 200);
}

TEST(PlotTest, LineChartRejectsSeriesOfMismatchedSizes) {
  EXPECT_THROW(LineChart("t", {Line("a", {0, 1, 2}, {1, 2})}), InternalError);
  LineSeries band = Line("b", {0, 1}, {1, 2});
  band.lower = {0, 1};
  EXPECT_THROW(LineChart("t", {band}), InternalError);
}

TEST(PlotTest, LineChartDrawsEmptyAndSinglePointInputs) {
  EXPECT_EQ(LineChart("empty", {}).width, 720);
  const Image one = LineChart("one", {Line("p", {5}, {3})});
  EXPECT_GT(CountColor(one, SeriesColor(0)), 10);
}

TEST(PlotTest, LineChartIntegerAxisHasNoFractionalTicks) {
  // Over epochs 1..3 a free axis ticks every 0.5, an integer one every 1:
  // fewer vertical grid lines cross a row of the plot (the one at x = 1
  // lies under the y axis).
  LineChartOptions whole;
  whole.x_integer = true;
  const std::vector<LineSeries> s = {Line("loss", {1, 2, 3}, {2, 1, 0.5})};
  const Image free_axis = LineChart("t", s),
              int_axis = LineChart("t", s, whole);
  const Rgb grid{220, 220, 220};
  auto grid_in_row = [&](const Image& img) {
    int n = 0;
    for (int x = 0; x < img.width; ++x) n += Same(img.Get(x, 60), grid);
    return n;
  };
  EXPECT_EQ(grid_in_row(free_axis), 4);  // 1.5, 2, 2.5, 3
  EXPECT_EQ(grid_in_row(int_axis), 2);   // 2, 3
}

TEST(PlotTest, BarChartKeepsItsSize) {
  const Image img = BarChart("bars", {"a", "b"}, {1, 2});
  EXPECT_EQ(img.width, 720);
  EXPECT_EQ(img.height, 420);
}

}  // namespace
}  // namespace nmc
