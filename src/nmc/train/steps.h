// What every trainer does at the end of a batch and of an epoch.
#ifndef NMC_TRAIN_STEPS_H_
#define NMC_TRAIN_STEPS_H_

#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "nmc/dist/group.h"

namespace nmc::train {

// The gradient step after a backward pass: in a group the gradients of
// `params` summed over the ranks (each rank's loss is already its share of
// the group's mean), clipped to global norm `clip` (0: not clipped), then
// the optimizer's step.
void GradientStep(torch::optim::Optimizer& opt, const std::vector<torch::Tensor>& params, double clip,
                  dist::Group* group);

// The end-of-epoch checkpoints of BC and VQA training: the best epoch to
// `out`, every `every` epochs and the last to `out`.last; in a group rank 0
// writes (`save` writes one checkpoint to a path).
class EpochCheckpoints {
 public:
  EpochCheckpoints(std::string out, int every, int epochs, dist::Group* group,
                   std::function<void(const std::string&)> save);
  // After epoch `epoch` (1-based): `improved` if it beats every earlier one.
  void EndEpoch(int epoch, bool improved) const;
  // After the last epoch: `out` exists (a run whose epochs never improved
  // keeps its start) and, in a group, is on disk for every rank.
  void Finish() const;
  const std::string& last() const { return last_; }

 private:
  std::string out_, last_;
  int every_, epochs_;
  dist::Group* group_;
  std::function<void(const std::string&)> save_;
};

}  // namespace nmc::train

#endif  // NMC_TRAIN_STEPS_H_
