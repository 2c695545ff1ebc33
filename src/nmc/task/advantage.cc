#include "nmc/task/advantage.h"

#include "nmc/core/check.h"

namespace nmc::task {

std::vector<double> DiscountedReturns(const std::vector<double>& rewards, double gamma,
                                      double bootstrap) {
  std::vector<double> out(rewards.size());
  double r = bootstrap;
  for (size_t t = rewards.size(); t-- > 0;) {
    r = rewards[t] + gamma * r;
    out[t] = r;
  }
  return out;
}

std::vector<double> Gae(const std::vector<double>& rewards, const std::vector<double>& values,
                        double bootstrap_value, double gamma, double lambda,
                        std::vector<double>* returns) {
  NMC_CHECK(values.size() == rewards.size());
  return SegmentGae(rewards, values, std::vector<bool>(rewards.size(), false), bootstrap_value,
                    gamma, lambda, returns);
}

std::vector<double> SegmentGae(const std::vector<double>& rewards,
                               const std::vector<double>& values, const std::vector<bool>& ends,
                               double bootstrap_value, double gamma, double lambda,
                               std::vector<double>* returns) {
  NMC_CHECK(values.size() == rewards.size() && ends.size() == rewards.size());
  const size_t n = rewards.size();
  std::vector<double> adv(n);
  double a = 0, next_v = bootstrap_value;
  for (size_t t = n; t-- > 0;) {
    const double go_on = ends[t] ? 0.0 : 1.0;
    const double delta = rewards[t] + gamma * go_on * next_v - values[t];
    a = delta + gamma * lambda * go_on * a;
    adv[t] = a;
    next_v = values[t];
  }
  if (returns) {
    returns->resize(n);
    for (size_t t = 0; t < n; ++t) (*returns)[t] = adv[t] + values[t];
  }
  return adv;
}

}  // namespace nmc::task
