// Adamax (Kingma & Ba 2015, sec. 7.1), the optimizer EQA trains PACMAN
// with; LibTorch's C++ API has none. The update, as PyTorch's:
//   g <- g + weight_decay p
//   m <- beta1 m + (1 - beta1) g
//   u <- max(beta2 u, |g| + eps)
//   p <- p - lr / (1 - beta1^t) m / u
// Parameters without a gradient are skipped. State saves and loads with
// the optimizer (nn::SerializeOptimizer), per parameter in order.
#ifndef NMC_NN_ADAMAX_H_
#define NMC_NN_ADAMAX_H_

#include <torch/torch.h>

#include <vector>

namespace nmc::nn {

struct AdamaxOptions : public torch::optim::OptimizerCloneableOptions<AdamaxOptions> {
  explicit AdamaxOptions(double lr = 2e-3) : lr_(lr) {}
  TORCH_ARG(double, lr);
  TORCH_ARG(double, beta1) = 0.9;
  TORCH_ARG(double, beta2) = 0.999;
  TORCH_ARG(double, eps) = 1e-8;
  TORCH_ARG(double, weight_decay) = 0;

 public:
  double get_lr() const override { return lr(); }
  void set_lr(const double lr) override { this->lr(lr); }
};

class Adamax : public torch::optim::Optimizer {
 public:
  Adamax(std::vector<torch::Tensor> params, AdamaxOptions options);
  torch::Tensor step(LossClosure closure = nullptr) override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

 private:
  struct State {
    int64_t step = 0;
    torch::Tensor exp_avg, exp_inf;
  };
  std::vector<State> states_;  // one per parameter, in parameters() order
};

}  // namespace nmc::nn

#endif  // NMC_NN_ADAMAX_H_
