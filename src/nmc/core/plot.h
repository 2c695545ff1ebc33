// Small charts drawn straight into images, for dataset statistics and
// training curves (PNG via image.h). Labels are drawn with stb_easy_font
// (DrawText).
#ifndef NMC_CORE_PLOT_H_
#define NMC_CORE_PLOT_H_

#include <optional>
#include <string>
#include <vector>

#include "nmc/core/image.h"

namespace nmc {

// Vertical bars, one per label, with the value written above each.
Image BarChart(const std::string& title, const std::vector<std::string>& labels,
               const std::vector<double>& values);

// Histogram of `values` in `bins` equal bins over [min, max] of the data.
Image HistogramChart(const std::string& title, const std::vector<double>& values,
                     int bins, const std::string& x_label);

// For each x bin, bars stacked by series share (each bin's shares sum to 1
// or the bin is empty); a legend names the series.
Image StackedShareChart(const std::string& title,
                        const std::vector<std::string>& bin_labels,
                        const std::vector<std::string>& series,
                        const std::vector<std::vector<double>>& shares,
                        const std::string& x_label);

// The palette every chart here draws its series in, by series index
// (wraps around after six).
Rgb SeriesColor(int index);

// One named line of a LineChart: the points (x[i], y[i]) joined in order
// (x ascending). A point whose y is not finite breaks the line there.
// With `lower` and `upper` (both the size of x) a lighter band is filled
// between them, e.g. the min-max spread over seeds. A horizontal reference
// line is a two-point series.
struct LineSeries {
  std::string name;           // legend entry; "" leaves it out of the legend
  std::vector<double> x, y;   // the points
  std::vector<double> lower;  // optional band, lower edge (size of x or empty)
  std::vector<double> upper;  // optional band, upper edge (size of x or empty)
  std::optional<Rgb> color;   // default: SeriesColor(position in the list)
  bool dashed = false;        // dashed line (reference levels)
  bool markers = false;       // a dot at every point
};

// Axes of a LineChart.
struct LineChartOptions {
  std::string x_label;  // written under the x axis
  std::string y_label;  // written above the y axis
  // Fixed y range (e.g. 0..100 for success in percent); when y_min >= y_max
  // the range is taken from the data (lines and bands) and rounded to ticks.
  double y_min = 0;
  double y_max = 0;
  bool x_integer = false;  // x ticks only at whole numbers (epochs)
};

// Lines with optional bands over a grid with "nice" ticks on both axes
// (1, 2 or 5 times a power of ten; thousands as "k", millions as "M"), the
// title on top and a legend under the axes. Throws InternalError if a
// series' y, lower or upper does not match its x in size.
Image LineChart(const std::string& title, const std::vector<LineSeries>& series,
                const LineChartOptions& options = {});

}  // namespace nmc

#endif  // NMC_CORE_PLOT_H_
