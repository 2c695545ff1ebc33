// A group of ranks on LibTorch's c10d: a TCPStore hosted by rank 0 and a
// ProcessGroupGloo over it (docs/distributed.md, "More machines"). Every
// collective waits at most the config's timeout; when one fails (a rank
// died, or hangs), the error names the ranks that stopped answering, found
// from the heartbeats every rank writes to the store each second.
#ifndef NMC_DIST_GROUP_H_
#define NMC_DIST_GROUP_H_

#include <torch/torch.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "nmc/dist/config.h"

namespace nmc::dist {

// A collective that failed or timed out; what() names the rank(s).
class DistError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Group;
// This rank's seed for `seed` (RankSeed; the seed itself without a group).
uint64_t RankSeed(uint64_t seed, const Group* group);

class Group {
 public:
  // Joins the group (every rank of c.world_size must join within the
  // timeout). c is checked first.
  explicit Group(const DistConfig& c);
  ~Group();
  Group(const Group&) = delete;
  Group& operator=(const Group&) = delete;

  int rank() const;
  int size() const;
  bool main() const { return rank() == 0; }

  // In place, from `root`.
  void Broadcast(std::vector<torch::Tensor> tensors, int root = 0);
  // Parameters and buffers of `m` from rank 0.
  void BroadcastModule(torch::nn::Module& m);
  // The floating buffers of `m` (BatchNorm's running statistics): their
  // mean over ranks, in one all-reduce.
  void AverageBuffers(torch::nn::Module& m);
  // In place: the sum over ranks.
  void AllReduceSum(torch::Tensor t);
  // Element-wise sums over ranks (in double precision).
  std::vector<double> SumDoubles(const std::vector<double>& x);
  double Sum(double x) { return SumDoubles({x})[0]; }
  // Every rank's vector, in rank order (lengths may differ).
  std::vector<std::vector<double>> AllGather(const std::vector<double>& x);
  // Sums the gradients of `params` over ranks, in buckets of a few MB. A
  // parameter without a gradient on every rank keeps none (so optimizers
  // skip it, as in a single process); one with a gradient on some ranks
  // gets the sum of those.
  void AllReduceGradients(const std::vector<torch::Tensor>& params);
  // Every rank's rows ([n_r, ...] float tensors, n_r may differ, the other
  // sizes may not), concatenated in rank order, on every rank.
  torch::Tensor AllGatherRows(const torch::Tensor& mine);
  // Rank 0 gets every rank's bytes in rank order; the others get {}.
  std::vector<std::string> GatherToMain(const std::string& bytes);
  void Barrier();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nmc::dist

#endif  // NMC_DIST_GROUP_H_
