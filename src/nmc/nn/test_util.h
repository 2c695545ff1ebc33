// Helpers shared by the LibTorch test files (nn_test.cc, train_test.cc).
#ifndef NMC_NN_TEST_UTIL_H_
#define NMC_NN_TEST_UTIL_H_

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/nn/cnn.h"

namespace nmc::nn::testing {

// LibTorch threads for the tests: 1 unless NMC_TEST_TORCH_THREADS says
// otherwise. On the shared 2-core build machine, 2 OpenMP threads next to
// another busy process spin against each other (libgomp's active wait) and
// made a small CNN step about 90x slower (4.4 s instead of 50 ms).
inline int TorchThreads() {
  const char* v = std::getenv("NMC_TEST_TORCH_THREADS");
  return v && std::atoi(v) > 0 ? std::atoi(v) : 1;
}

// `fn` throws InputError whose message holds every one of `parts`.
inline void ExpectInputError(const std::function<void()>& fn,
                             const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts)
      EXPECT_NE(msg.find(p), std::string::npos)
          << "'" << p << "' not in: " << msg;
  }
}

// Every named parameter and buffer of `m`.
inline std::map<std::string, torch::Tensor> Tensors(
    const torch::nn::Module& m) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : m.named_parameters(true)) out[p.key()] = p.value();
  for (const auto& b : m.named_buffers(true)) out[b.key()] = b.value();
  return out;
}

// A small padded CNN (channels 4, 8, 8, 8; 128 features at 64x64) in eval
// mode, for tests that need features, not a trained encoder.
inline MultitaskCnn SmallEvalCnn() {
  CnnConfig c;
  c.channels = {4, 8, 8, 8};
  MultitaskCnn cnn(c);
  cnn->eval();
  return cnn;
}

}  // namespace nmc::nn::testing

#endif  // NMC_NN_TEST_UTIL_H_
