// Returns and advantages of one episode's (or rollout's) rewards: the
// discounted return and Schulman et al.'s generalized advantage estimator
// (GAE). LibTorch-free, so the math is tested on its own.
#ifndef NMC_TASK_ADVANTAGE_H_
#define NMC_TASK_ADVANTAGE_H_

#include <vector>

namespace nmc::task {

// R_t = r_t + gamma * R_{t+1}, with R_n = bootstrap (0 after a terminal
// step).
std::vector<double> DiscountedReturns(const std::vector<double>& rewards, double gamma,
                                      double bootstrap = 0.0);

// GAE over steps 0..n-1: delta_t = r_t + gamma * v_{t+1} - v_t (v_n =
// bootstrap_value, 0 if the last step ended the episode), A_t = delta_t +
// gamma * lambda * A_{t+1}. `returns` (may be null) gets A_t + v_t, the
// critic's regression target. Requires values.size() == rewards.size().
std::vector<double> Gae(const std::vector<double>& rewards, const std::vector<double>& values,
                        double bootstrap_value, double gamma, double lambda,
                        std::vector<double>* returns = nullptr);

// GAE over one environment's n-step segment, which may hold the end of one
// episode and the start of the next: ends[t] is true where the episode
// ended with step t (a terminal: no bootstrap and no advantage flow across
// it); after the last step the segment was cut mid-episode unless
// ends.back(), and v_n = bootstrap_value is the critic at the cut.
// delta_t = r_t + gamma * (1 - end_t) v_{t+1} - v_t,
// A_t = delta_t + gamma * lambda * (1 - end_t) A_{t+1}. With ends only at
// episode ends this equals Gae per episode (bootstrap 0 after a terminal).
std::vector<double> SegmentGae(const std::vector<double>& rewards,
                               const std::vector<double>& values, const std::vector<bool>& ends,
                               double bootstrap_value, double gamma, double lambda,
                               std::vector<double>* returns = nullptr);

}  // namespace nmc::task

#endif  // NMC_TASK_ADVANTAGE_H_
