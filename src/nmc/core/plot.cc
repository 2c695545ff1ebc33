#include "nmc/core/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "nmc/core/check.h"

namespace nmc {

namespace {

constexpr int kW = 720, kH = 420, kLeft = 60, kRight = 20, kTop = 40, kBottom = 90;
const Rgb kInk{30, 30, 30}, kGrid{220, 220, 220}, kBar{70, 110, 180};
const Rgb kSeries[] = {{214, 96, 77}, {67, 147, 195}, {90, 174, 97}, {153, 112, 171},
                       {240, 180, 60}, {120, 120, 120}};

std::string Fmt(double v) {
  char b[32];
  if (std::abs(v) >= 100 || v == std::floor(v)) std::snprintf(b, sizeof b, "%.0f", v);
  else std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

Image Frame(const std::string& title, double ymax) {
  Image img(kW, kH, {255, 255, 255});
  DrawText(&img, kLeft, 12, title, kInk, 2);
  const int plot_h = kH - kTop - kBottom;
  for (int t = 0; t <= 4; ++t) {
    const int y = kTop + plot_h - plot_h * t / 4;
    DrawLine(&img, kLeft, y, kW - kRight, y, kGrid);
    DrawText(&img, 4, y - 4, Fmt(ymax * t / 4), kInk);
  }
  DrawLine(&img, kLeft, kTop, kLeft, kTop + plot_h, kInk);
  DrawLine(&img, kLeft, kTop + plot_h, kW - kRight, kTop + plot_h, kInk);
  return img;
}

// Writes a label vertically-ish: characters stacked if it is long.
void XLabel(Image* img, int cx, const std::string& s, int slot) {
  int w, h;
  TextSize(s, 1, &w, &h);
  const int y = kH - kBottom + 6;
  if (w <= slot) {
    DrawText(img, cx - w / 2, y, s, kInk);
    return;
  }
  // Wrap on spaces or underscores into lines that fit.
  std::string line;
  int row = 0;
  for (size_t i = 0; i <= s.size(); ++i) {
    const bool brk = i == s.size() || s[i] == ' ' || s[i] == '_' || s[i] == '[';
    if (brk && !line.empty()) {
      TextSize(line, 1, &w, &h);
      DrawText(img, cx - w / 2, y + row * 9, line, kInk);
      ++row;
      line.clear();
      if (i < s.size() && s[i] == '[') line = "[";
    } else if (!brk) {
      line += s[i];
    }
    if (row > 7) break;
  }
}

// LineChart's layout: the plot area's margins (the bottom one grows with
// the legend's rows), line and band looks.
constexpr int kLineLeft = 64, kLineRight = 24, kLineTop = 44,
              kLineAxisBelow = 40;
constexpr int kLegendRow = 14, kLegendSwatch = 20, kLegendGap = 22;
constexpr int kLineThickness = 2, kDashOn = 7, kDashPeriod = 12, kTickLen = 4;
constexpr float kBandAlpha = 0.25f;
constexpr int kTargetTicks = 5;

// A step of 1, 2 or 5 times a power of ten that cuts `range` into about
// `target` parts.
double NiceStep(double range, int target) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10) * mag;
}

// Tick label of v with `step` between ticks: thousands as "k" and millions
// as "M" once the axis reaches them (env steps), decimals only as needed.
std::string FmtTick(double v, double step, double axis_max) {
  double scale = 1;
  const char* suffix = "";
  if (axis_max >= 1e6)
    scale = 1e6, suffix = "M";
  else if (axis_max >= 1e4)
    scale = 1e3, suffix = "k";
  if (std::abs(v) < step * 1e-6) return "0";
  const int decimals = std::max(
      0, static_cast<int>(-std::floor(std::log10(step / scale) + 1e-9)));
  char b[32];
  std::snprintf(b, sizeof b, "%.*f%s", decimals, v / scale, suffix);
  return b;
}

// The ticks k * step that lie in [lo, hi].
std::vector<double> Ticks(double lo, double hi, double step) {
  std::vector<double> t;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9;
       k += 1)
    t.push_back(k * step);
  return t;
}

// A dashed line; `phase` carries the pattern from one segment to the next.
void DrawDashed(Image* img, double x0, double y0, double x1, double y1, Rgb c,
                int thickness, double* phase) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, static_cast<int>(std::ceil(len)));
  for (int i = 0; i < steps; ++i) {
    const double t0 = static_cast<double>(i) / steps,
                 t1 = static_cast<double>(i + 1) / steps;
    if (std::fmod(*phase, kDashPeriod) < kDashOn)
      DrawLine(img, x0 + (x1 - x0) * t0, y0 + (y1 - y0) * t0,
               x0 + (x1 - x0) * t1, y0 + (y1 - y0) * t1, c, thickness);
    *phase += len / steps;
  }
}

Rgb Tint(Rgb c, float alpha) {
  Image one(1, 1, {255, 255, 255});
  one.Blend(0, 0, c, alpha);
  return one.Get(0, 0);
}

}  // namespace

Rgb SeriesColor(int index) { return kSeries[((index % 6) + 6) % 6]; }

namespace {

// A line chart's data ranges, tick steps and plot area, and the mapping of
// data to pixels.
struct LineFrame {
  double x_lo, x_hi, y_lo, y_hi, x_step, y_step;
  int x0, x1, y0, y1;  // plot area in pixels
  double Px(double x) const { return x0 + (x - x_lo) / (x_hi - x_lo) * (x1 - x0); }
  double Py(double y) const {
    const double v = y1 - (y - y_lo) / (y_hi - y_lo) * (y1 - y0);
    return std::clamp(v, static_cast<double>(y0), static_cast<double>(y1));
  }
};

// The ranges over every finite point and band edge (y forced by options),
// rounded out to whole tick steps.
void DataRanges(const std::vector<LineSeries>& series, const LineChartOptions& options, LineFrame* f) {
  const double inf = std::numeric_limits<double>::infinity();
  double x_lo = inf, x_hi = -inf, y_lo = inf, y_hi = -inf;
  for (const LineSeries& s : series) {
    NMC_CHECK_MSG(s.y.size() == s.x.size(),
                  "series '" << s.name << "': y and x differ in size");
    NMC_CHECK_MSG(s.lower.size() == s.upper.size() &&
                      (s.lower.empty() || s.lower.size() == s.x.size()),
                  "series '"
                      << s.name
                      << "': band edges must both be empty or the size of x");
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i])) continue;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      for (const std::vector<double>* v : {&s.y, &s.lower, &s.upper})
        if (i < v->size() && std::isfinite((*v)[i])) {
          y_lo = std::min(y_lo, (*v)[i]);
          y_hi = std::max(y_hi, (*v)[i]);
        }
    }
  }
  if (x_lo > x_hi) x_lo = 0, x_hi = 1;
  if (x_hi <= x_lo) x_lo -= 0.5, x_hi += 0.5;
  double y_step;
  if (options.y_min < options.y_max) {
    y_lo = options.y_min;
    y_hi = options.y_max;
    y_step = NiceStep(y_hi - y_lo, kTargetTicks);
  } else {
    if (y_lo > y_hi) y_lo = 0, y_hi = 1;
    if (y_hi <= y_lo) y_lo -= 0.5, y_hi += 0.5;
    y_step = NiceStep(y_hi - y_lo, kTargetTicks);
    y_lo = std::floor(y_lo / y_step + 1e-9) * y_step;
    y_hi = std::ceil(y_hi / y_step - 1e-9) * y_step;
  }
  double x_step = NiceStep(x_hi - x_lo, kTargetTicks);
  if (options.x_integer) x_step = std::max(1.0, x_step);
  f->x_lo = x_lo, f->x_hi = x_hi, f->y_lo = y_lo, f->y_hi = y_hi;
  f->x_step = x_step, f->y_step = y_step;
}

struct LegendEntry {
  int series, x, row;
};

// The named series' legend entries, wrapped into rows below the plot.
std::vector<LegendEntry> LayoutLegend(const std::vector<LineSeries>& series) {
  std::vector<LegendEntry> legend;
  int x = kLineLeft, row = 0;
  for (size_t i = 0; i < series.size(); ++i) {
    if (series[i].name.empty()) continue;
    int w, h;
    TextSize(series[i].name, 1, &w, &h);
    const int item = kLegendSwatch + 4 + w + kLegendGap;
    if (x > kLineLeft && x + item > kW - kLineRight) x = kLineLeft, ++row;
    legend.push_back({static_cast<int>(i), x, row});
    x += item;
  }
  return legend;
}

// Title, axis labels, grid and tick labels.
void DrawLineAxes(Image* img, const std::string& title, const LineChartOptions& options, const LineFrame& f) {
  DrawText(img, kLineLeft, 12, title, kInk, 2);
  if (!options.y_label.empty())
    DrawText(img, 4, kLineTop - 14, options.y_label, kInk);
  for (double t : Ticks(f.y_lo, f.y_hi, f.y_step)) {
    const int y = static_cast<int>(std::lround(f.Py(t)));
    DrawLine(img, f.x0, y, f.x1, y, kGrid);
    DrawLine(img, f.x0 - kTickLen, y, f.x0, y, kInk);
    const std::string label =
        FmtTick(t, f.y_step, std::max(std::abs(f.y_lo), std::abs(f.y_hi)));
    int w, h;
    TextSize(label, 1, &w, &h);
    DrawText(img, f.x0 - kTickLen - 3 - w, y - 4, label, kInk);
  }
  for (double t : Ticks(f.x_lo, f.x_hi, f.x_step)) {
    const int x = static_cast<int>(std::lround(f.Px(t)));
    DrawLine(img, x, f.y0, x, f.y1, kGrid);
    DrawLine(img, x, f.y1, x, f.y1 + kTickLen, kInk);
    const std::string label =
        FmtTick(t, f.x_step, std::max(std::abs(f.x_lo), std::abs(f.x_hi)));
    int w, h;
    TextSize(label, 1, &w, &h);
    DrawText(img, x - w / 2, f.y1 + kTickLen + 3, label, kInk);
  }
  if (!options.x_label.empty()) {
    int w, h;
    TextSize(options.x_label, 1, &w, &h);
    DrawText(img, (f.x0 + f.x1) / 2 - w / 2, f.y1 + 22, options.x_label, kInk);
  }
}

// A series' band between its lower and upper edges, blended over the grid.
void DrawBand(Image* img, const LineSeries& s, Rgb c, const LineFrame& f) {
  auto fill_column = [&](int col, double lo, double hi) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) return;
    const int ya = static_cast<int>(std::lround(f.Py(std::max(lo, hi))));
    const int yb = static_cast<int>(std::lround(f.Py(std::min(lo, hi))));
    for (int y = ya; y <= yb; ++y) img->Blend(col, y, c, kBandAlpha);
  };
  if (s.x.size() == 1) {
    const int col = static_cast<int>(std::lround(f.Px(s.x[0])));
    for (int d = -2; d <= 2; ++d)
      fill_column(col + d, s.lower[0], s.upper[0]);
    return;
  }
  for (size_t k = 0; k + 1 < s.x.size(); ++k) {
    const double xa = s.x[k], xb = s.x[k + 1];
    if (!std::isfinite(xa) || !std::isfinite(xb) || xb <= xa) continue;
    // Columns [ceil(px(xa)), ceil(px(xb))) so that shared ends fill once.
    const int c0 = static_cast<int>(std::ceil(f.Px(xa)));
    const int c1 = k + 2 == s.x.size()
                       ? static_cast<int>(std::floor(f.Px(xb))) + 1
                       : static_cast<int>(std::ceil(f.Px(xb)));
    for (int col = c0; col < c1; ++col) {
      const double t = std::clamp(
          (f.x_lo + (col - f.x0) * (f.x_hi - f.x_lo) / (f.x1 - f.x0) -
           xa) /
              (xb - xa),
          0.0, 1.0);
      fill_column(col, s.lower[k] + (s.lower[k + 1] - s.lower[k]) * t,
                  s.upper[k] + (s.upper[k + 1] - s.upper[k]) * t);
    }
  }
}

// A series' line (solid or dashed) and its markers.
void DrawSeriesLine(Image* img, const LineSeries& s, Rgb c, const LineFrame& f) {
  double phase = 0;
  for (size_t k = 0; k + 1 < s.x.size(); ++k) {
    if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k]) ||
        !std::isfinite(s.x[k + 1]) || !std::isfinite(s.y[k + 1]))
      continue;
    if (s.dashed)
      DrawDashed(img, f.Px(s.x[k]), f.Py(s.y[k]), f.Px(s.x[k + 1]), f.Py(s.y[k + 1]),
                 c, kLineThickness, &phase);
    else
      DrawLine(img, f.Px(s.x[k]), f.Py(s.y[k]), f.Px(s.x[k + 1]), f.Py(s.y[k + 1]),
               c, kLineThickness);
  }
  if (s.markers || s.x.size() == 1)
    for (size_t k = 0; k < s.x.size(); ++k)
      if (std::isfinite(s.x[k]) && std::isfinite(s.y[k]))
        FillCircle(img, f.Px(s.x[k]), f.Py(s.y[k]), 3, c);
}

// One legend entry: the swatch (with the band's tint) and the name.
void DrawLegendEntry(Image* img, const LineSeries& s, Rgb c, int x, int y) {
  if (!s.lower.empty())
    FillRect(img, x, y - 1, x + kLegendSwatch, y + 9, Tint(c, kBandAlpha));
  double phase = 0;
  if (s.dashed)
    DrawDashed(img, x, y + 4, x + kLegendSwatch, y + 4, c, kLineThickness, &phase);
  else
    DrawLine(img, x, y + 4, x + kLegendSwatch, y + 4, c, kLineThickness);
  DrawText(img, x + kLegendSwatch + 4, y, s.name, kInk);
}

}  // namespace

Image LineChart(const std::string& title, const std::vector<LineSeries>& series,
                const LineChartOptions& options) {
  LineFrame f;
  DataRanges(series, options, &f);
  // The legend's rows decide how much room the plot leaves at the bottom.
  const std::vector<LegendEntry> legend = LayoutLegend(series);
  const int legend_rows = legend.empty() ? 0 : legend.back().row + 1;
  const int bottom = kLineAxisBelow + legend_rows * kLegendRow + 6;
  f.x0 = kLineLeft, f.x1 = kW - kLineRight;
  f.y0 = kLineTop, f.y1 = kH - bottom;
  auto color = [&](size_t i) {
    return series[i].color ? *series[i].color : SeriesColor(static_cast<int>(i));
  };
  Image img(kW, kH, {255, 255, 255});
  DrawLineAxes(&img, title, options, f);
  // Bands first, blended over the grid, so that every line stays on top.
  for (size_t i = 0; i < series.size(); ++i)
    if (!series[i].lower.empty()) DrawBand(&img, series[i], color(i), f);
  DrawLine(&img, f.x0, f.y0, f.x0, f.y1, kInk);
  DrawLine(&img, f.x0, f.y1, f.x1, f.y1, kInk);
  for (size_t i = 0; i < series.size(); ++i) DrawSeriesLine(&img, series[i], color(i), f);
  for (const LegendEntry& e : legend)
    DrawLegendEntry(&img, series[e.series], color(e.series), e.x, f.y1 + kLineAxisBelow + e.row * kLegendRow);
  return img;
}

Image BarChart(const std::string& title, const std::vector<std::string>& labels,
               const std::vector<double>& values) {
  double ymax = 0;
  for (double v : values) ymax = std::max(ymax, v);
  ymax = ymax > 0 ? ymax * 1.1 : 1;
  Image img = Frame(title, ymax);
  const int n = static_cast<int>(values.size());
  if (n == 0) return img;
  const int plot_w = kW - kLeft - kRight, plot_h = kH - kTop - kBottom;
  const int slot = plot_w / n;
  for (int i = 0; i < n; ++i) {
    const int x0 = kLeft + i * slot + slot / 6, x1 = kLeft + (i + 1) * slot - slot / 6;
    const int y0 = kTop + plot_h - static_cast<int>(plot_h * values[i] / ymax);
    FillRect(&img, x0, y0, x1, kTop + plot_h - 1, kBar);
    DrawText(&img, x0, y0 - 10, Fmt(values[i]), kInk);
    XLabel(&img, (x0 + x1) / 2, i < static_cast<int>(labels.size()) ? labels[i] : "", slot);
  }
  return img;
}

Image HistogramChart(const std::string& title, const std::vector<double>& values,
                     int bins, const std::string& x_label) {
  bins = std::max(1, bins);
  double lo = 0, hi = 1;
  if (!values.empty()) {
    lo = *std::min_element(values.begin(), values.end());
    hi = *std::max_element(values.begin(), values.end());
  }
  if (hi <= lo) hi = lo + 1;
  std::vector<double> counts(bins, 0);
  for (double v : values)
    ++counts[std::min(bins - 1, static_cast<int>((v - lo) / (hi - lo) * bins))];
  // Every other bin labelled with where it starts, at the data's own
  // precision: whole numbers for counts (path lengths in actions), one
  // decimal otherwise ("48.80 actions" read as a fractional action).
  const bool whole = std::all_of(values.begin(), values.end(),
                                 [](double v) { return v == std::floor(v); });
  std::vector<std::string> labels;
  for (int b = 0; b < bins; ++b) {
    char text[32] = "";
    if (b % 2 == 0)
      std::snprintf(text, sizeof text, whole ? "%.0f" : "%.1f", lo + (hi - lo) * b / bins);
    labels.push_back(text);
  }
  Image img = BarChart(title, labels, counts);
  DrawText(&img, kW / 2 - 40, kH - 16, x_label + " (bin start)", kInk);
  return img;
}

Image StackedShareChart(const std::string& title,
                        const std::vector<std::string>& bin_labels,
                        const std::vector<std::string>& series,
                        const std::vector<std::vector<double>>& shares,
                        const std::string& x_label) {
  Image img = Frame(title, 1.0);
  const int n = static_cast<int>(shares.size());
  const int plot_w = kW - kLeft - kRight, plot_h = kH - kTop - kBottom;
  const int slot = n > 0 ? plot_w / n : plot_w;
  for (int i = 0; i < n; ++i) {
    const int x0 = kLeft + i * slot + 1, x1 = kLeft + (i + 1) * slot - 2;
    double acc = 0;
    for (size_t s = 0; s < shares[i].size(); ++s) {
      const int ya = kTop + plot_h - static_cast<int>(plot_h * acc);
      acc += shares[i][s];
      const int yb = kTop + plot_h - static_cast<int>(plot_h * acc);
      FillRect(&img, x0, yb, x1, ya - 1, kSeries[s % 6]);
    }
    if (i < static_cast<int>(bin_labels.size())) XLabel(&img, (x0 + x1) / 2, bin_labels[i], slot);
  }
  for (size_t s = 0; s < series.size(); ++s) {
    const int x = kLeft + 10 + static_cast<int>(s) * 140, y = kH - 34;
    FillRect(&img, x, y, x + 10, y + 8, kSeries[s % 6]);
    DrawText(&img, x + 14, y, series[s], kInk);
  }
  DrawText(&img, kW / 2 - 60, kH - 16, x_label, kInk);
  return img;
}

}  // namespace nmc
