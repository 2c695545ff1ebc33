// Fuzzes the checkpoint reader (nn::ParseCheckpointHeader and
// LoadCheckpointFromBytes, what ReadCheckpointHeader and LoadCheckpoint
// read) against a small multitask CNN. The checksum is recomputed over the
// fuzzed body half of the time, so the parser behind it is reached.
#include <torch/torch.h>

#include "fuzz/fuzz_common.h"
#include "nmc/core/binary_io.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/cnn.h"

namespace {

nmc::nn::CnnConfig SmallConfig() {
  nmc::nn::CnnConfig c;
  c.image_size = 16;
  c.channels = {2, 2, 4, 4};
  c.num_classes = 3;
  return c;
}

nmc::nn::MultitaskCnn* g_model = nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  torch::set_num_threads(1);
  g_model = new nmc::nn::MultitaskCnn(SmallConfig());
  const std::string seeds = nmc::fuzz::SeedDir();
  if (!seeds.empty()) {
    nmc::nn::Checkpoint c;
    c.kind = "cnn";
    c.config = nmc::nn::CnnConfigToJson(SmallConfig());
    c.state = {{"step", 3}};
    const std::string dir = nmc::fuzz::Scratch();
    nmc::nn::SaveCheckpoint(dir + "/cnn.ckpt", **g_model, c);
    nmc::fuzz::WriteSeed(seeds, "cnn.ckpt", nmc::ReadFile(dir + "/cnn.ckpt"));
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (size > 8 && (data[size - 1] & 1)) {  // reseal: a valid checksum over the fuzzed body
    const uint64_t sum = nmc::Fnv1a64(bytes.data(), size - 8);
    std::memcpy(&bytes[size - 8], &sum, 8);
  }
  nmc::fuzz::ExpectOnlyInputErrors([&] {
    nmc::nn::ParseCheckpointHeader(bytes, "fuzz");
    nmc::nn::LoadCheckpointFromBytes(bytes, "fuzz", "cnn", g_model->ptr().get());
  });
  return 0;
}
