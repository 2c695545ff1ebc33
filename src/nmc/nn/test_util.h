// Helpers shared by the LibTorch test files (nn_test.cc, checkpoint_test.cc,
// train_test.cc, ...).
#ifndef NMC_NN_TEST_UTIL_H_
#define NMC_NN_TEST_UTIL_H_

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/test_files.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/vqa.h"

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

// Every tensor of `a` equals (bitwise) the tensor of the same name in `b`,
// and the names agree.
inline void ExpectSameTensors(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto ta = Tensors(a), tb = Tensors(b);
  ASSERT_EQ(ta.size(), tb.size());
  for (const auto& [name, t] : ta) {
    auto it = tb.find(name);
    ASSERT_NE(it, tb.end()) << name;
    EXPECT_EQ(t.scalar_type(), it->second.scalar_type()) << name;
    EXPECT_TRUE(torch::equal(t, it->second)) << name << " differs";
  }
}

// True if some tensor of `a` differs from its namesake in `b`.
inline bool AnyTensorDiffers(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto ta = Tensors(a), tb = Tensors(b);
  for (const auto& [name, t] : ta)
    if (!torch::equal(t, tb.at(name))) return true;
  return false;
}

// A small VQA model's configuration (2-layer question LSTM, 32 wide).
inline VqaConfig SmallVqa(int vocab, int64_t image_dim, int answers, double dropout) {
  VqaConfig c;
  c.question.vocab_size = vocab;
  c.question.embed_dim = 32;
  c.question.hidden = 32;
  c.question.layers = 2;
  c.hidden = 32;
  c.image_dim = image_dim;
  c.frames = 5;
  c.num_answers = answers;
  c.dropout = dropout;
  return c;
}

// A test with LibTorch's threads and seed fixed; the suite's scratch
// folder (nmc::testing::ScratchRoot("nmc_nn_test")) is removed after it.
class TorchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::set_num_threads(TorchThreads());
    torch::manual_seed(7);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(nmc::testing::ScratchRoot("nmc_nn_test"), ec);
  }
};

}  // namespace nmc::nn::testing

#endif  // NMC_NN_TEST_UTIL_H_
