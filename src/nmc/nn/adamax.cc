#include "nmc/nn/adamax.h"

#include <cmath>
#include <string>

#include "nmc/core/check.h"

namespace nmc::nn {

Adamax::Adamax(std::vector<torch::Tensor> params, AdamaxOptions options)
    : torch::optim::Optimizer({torch::optim::OptimizerParamGroup(std::move(params))},
                              std::make_unique<AdamaxOptions>(options)) {
  NMC_CHECK(options.lr() >= 0 && options.eps() >= 0);
  NMC_CHECK(options.beta1() >= 0 && options.beta1() < 1 && options.beta2() >= 0 &&
            options.beta2() < 1);
}

torch::Tensor Adamax::step(LossClosure closure) {
  torch::NoGradGuard no_grad;
  torch::Tensor loss;
  if (closure) {
    torch::AutoGradMode enable(true);
    loss = closure();
  }
  const std::vector<torch::Tensor>& params = parameters();
  states_.resize(params.size());
  const auto& o = static_cast<const AdamaxOptions&>(param_groups_.front().options());
  for (size_t i = 0; i < params.size(); ++i) {
    const torch::Tensor& p = params[i];
    if (!p.grad().defined()) continue;
    torch::Tensor g = p.grad();
    if (o.weight_decay() != 0) g = g.add(p, o.weight_decay());
    State& s = states_[i];
    if (!s.exp_avg.defined()) {
      s.exp_avg = torch::zeros_like(p);
      s.exp_inf = torch::zeros_like(p);
    }
    ++s.step;
    s.exp_avg.mul_(o.beta1()).add_(g, 1 - o.beta1());
    s.exp_inf = torch::maximum(s.exp_inf.mul(o.beta2()), g.abs().add(o.eps()));
    const double clr = o.lr() / (1 - std::pow(o.beta1(), static_cast<double>(s.step)));
    p.addcdiv_(s.exp_avg, s.exp_inf, -clr);
  }
  return loss;
}

void Adamax::save(torch::serialize::OutputArchive& archive) const {
  // Every parameter, stepped or not (step 0: no moments yet), so a state
  // saved before the first step loads too.
  const size_t n = parameters().size();
  archive.write("adamax_params", torch::tensor(static_cast<int64_t>(n)));
  for (size_t i = 0; i < n; ++i) {
    const State s = i < states_.size() ? states_[i] : State{};
    const std::string k = "p" + std::to_string(i);
    archive.write(k + ".step", torch::tensor(s.step));
    if (s.exp_avg.defined()) {
      archive.write(k + ".exp_avg", s.exp_avg, /*is_buffer=*/true);
      archive.write(k + ".exp_inf", s.exp_inf, /*is_buffer=*/true);
    }
  }
}

void Adamax::load(torch::serialize::InputArchive& archive) {
  torch::Tensor n;
  archive.read("adamax_params", n);
  const int64_t count = n.item<int64_t>();
  if (count != static_cast<int64_t>(parameters().size()))
    throw c10::Error({__func__, __FILE__, static_cast<uint32_t>(__LINE__)},
                     "Adamax state holds " + std::to_string(count) + " parameters, the model " +
                         std::to_string(parameters().size()));
  states_.assign(count, State{});
  for (int64_t i = 0; i < count; ++i) {
    State& s = states_[i];
    const std::string k = "p" + std::to_string(i);
    torch::Tensor step;
    archive.read(k + ".step", step);
    s.step = step.item<int64_t>();
    if (s.step > 0) {
      archive.read(k + ".exp_avg", s.exp_avg, /*is_buffer=*/true);
      archive.read(k + ".exp_inf", s.exp_inf, /*is_buffer=*/true);
    }
  }
}

}  // namespace nmc::nn
