// Percentile bootstrap intervals for means of per-episode values: one
// sample (an accuracy, a mean distance) and paired differences (two agents
// on the same questions and spawns). Deterministic given the seed.
#ifndef NMC_CORE_BOOTSTRAP_H_
#define NMC_CORE_BOOTSTRAP_H_

#include <cstdint>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"

namespace nmc {

struct BootstrapConfig {
  int resamples = 10000;
  double level = 0.95;  // two-sided: the (1-level)/2 and (1+level)/2 quantiles
  uint64_t seed = 1;
};
const FieldTable<BootstrapConfig>& BootstrapConfigFields();

struct Interval {
  int n = 0;          // values (pairs)
  double mean = 0;    // of the sample itself
  double lo = 0, hi = 0;
  // Paired only: the share of resampled mean differences <= 0 (a one-sided
  // bootstrap p-value for "a > b"); 0 for one sample.
  double share_not_above = 0;
  bool paired = false;
  Json ToJson() const;  // {"n", "mean", "lo", "hi"[, "p_not_above"]}
};

// The mean of `x` with the percentile interval of `resamples` means of
// samples of x drawn with replacement (the quantiles by linear
// interpolation between order statistics). Empty x gives n = 0 and zeros.
Interval BootstrapMean(const std::vector<double>& x, const BootstrapConfig& c = {});

// The mean of a[i] - b[i] with its interval, resampling the index i (the
// pairs stay together). Throws InternalError if the sizes differ.
Interval PairedBootstrap(const std::vector<double>& a, const std::vector<double>& b,
                         const BootstrapConfig& c = {});

}  // namespace nmc

#endif  // NMC_CORE_BOOTSTRAP_H_
