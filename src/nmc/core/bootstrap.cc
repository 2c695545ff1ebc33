#include "nmc/core/bootstrap.h"

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"
#include "nmc/core/rng.h"

namespace nmc {

const FieldTable<BootstrapConfig>& BootstrapConfigFields() {
  using C = BootstrapConfig;
  static const FieldTable<C> t =
      FieldTable<C>("BootstrapConfig", "bootstrap setting")
          .Int("resamples", &C::resamples, 1, 10000000, "resampled means an interval is drawn from")
          .Real("level", &C::level, Range::Open(0, 1), "two-sided: the (1-level)/2 and (1+level)/2 quantiles")
          .Seed("seed", &C::seed, "the resampling stream (Table 1's intervals pass the evaluation's seed)");
  return t;
}

namespace {

double Quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  const double f = pos - static_cast<double>(i);
  return sorted[i] + f * (sorted[i + 1] - sorted[i]);
}

Interval Resample(const std::vector<double>& x, const BootstrapConfig& c, bool paired) {
  NMC_CHECK(c.resamples > 0 && c.level > 0 && c.level < 1);
  Interval out;
  out.n = static_cast<int>(x.size());
  if (x.empty()) return out;
  double sum = 0;
  for (double v : x) sum += v;
  out.mean = sum / static_cast<double>(x.size());
  Rng rng(c.seed);
  std::vector<double> means(c.resamples);
  const int n = out.n;
  int not_above = 0;
  for (int r = 0; r < c.resamples; ++r) {
    double s = 0;
    for (int i = 0; i < n; ++i) s += x[rng.UniformInt(0, n - 1)];
    means[r] = s / n;
    not_above += means[r] <= 0;
  }
  std::sort(means.begin(), means.end());
  out.lo = Quantile(means, (1 - c.level) / 2);
  out.hi = Quantile(means, (1 + c.level) / 2);
  out.paired = paired;
  if (paired) out.share_not_above = static_cast<double>(not_above) / c.resamples;
  return out;
}

}  // namespace

Json Interval::ToJson() const {
  Json j = {{"n", n}, {"mean", mean}, {"lo", lo}, {"hi", hi}};
  if (paired) j["p_not_above"] = share_not_above;
  return j;
}

Interval BootstrapMean(const std::vector<double>& x, const BootstrapConfig& c) {
  return Resample(x, c, false);
}

Interval PairedBootstrap(const std::vector<double>& a, const std::vector<double>& b,
                         const BootstrapConfig& c) {
  NMC_CHECK(a.size() == b.size());
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return Resample(d, c, true);
}

}  // namespace nmc
