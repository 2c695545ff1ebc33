#include "nmc/train/steps.h"

#include <filesystem>
#include <utility>

namespace nmc::train {

void GradientStep(torch::optim::Optimizer& opt, const std::vector<torch::Tensor>& params, double clip,
                  dist::Group* group) {
  if (group) group->AllReduceGradients(params);
  if (clip > 0) torch::nn::utils::clip_grad_norm_(params, clip);
  opt.step();
}

EpochCheckpoints::EpochCheckpoints(std::string out, int every, int epochs, dist::Group* group,
                                   std::function<void(const std::string&)> save)
    : out_(std::move(out)), last_(out_ + ".last"), every_(every), epochs_(epochs), group_(group),
      save_(std::move(save)) {}

void EpochCheckpoints::EndEpoch(int epoch, bool improved) const {
  const bool main = !group_ || group_->main();
  if (!main) return;  // rank 0 writes
  if (improved) save_(out_);
  if (epoch % every_ == 0 || epoch == epochs_) save_(last_);
}

void EpochCheckpoints::Finish() const {
  if ((!group_ || group_->main()) && !std::filesystem::exists(out_)) save_(out_);
  if (group_) group_->Barrier();  // the kept checkpoint is on disk for every rank
}

}  // namespace nmc::train
