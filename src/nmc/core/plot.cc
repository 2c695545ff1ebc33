#include "nmc/core/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

}  // namespace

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
  std::vector<std::string> labels;
  for (int b = 0; b < bins; ++b) labels.push_back(b % 2 == 0 ? Fmt(lo + (hi - lo) * b / bins) : "");
  Image img = BarChart(title, labels, counts);
  DrawText(&img, kW / 2 - 40, kH - 16, x_label, kInk);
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
