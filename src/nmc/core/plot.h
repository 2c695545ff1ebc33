// Small charts drawn straight into images, for dataset statistics and
// training curves (PNG via image.h).
#ifndef NMC_CORE_PLOT_H_
#define NMC_CORE_PLOT_H_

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

}  // namespace nmc

#endif  // NMC_CORE_PLOT_H_
