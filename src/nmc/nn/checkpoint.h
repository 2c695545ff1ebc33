// One versioned checkpoint format for every model: a JSON header (model
// kind, architecture config, training state) and every named parameter and
// buffer, with a checksum; written atomically.
//
//   "NMCCKPT1" | u32 version | u64 header bytes | header JSON |
//   u32 tensor count | per tensor: u32 name bytes, name, u8 dtype,
//   u32 rank, i64 dims..., u64 data bytes, data | u64 blob bytes, blob |
//   u64 FNV-1a of everything before
//
// The blob carries optimizer state (torch::serialize archive) for resuming.
#ifndef NMC_NN_CHECKPOINT_H_
#define NMC_NN_CHECKPOINT_H_

#include <torch/torch.h>

#include <string>

#include "nmc/core/json_util.h"

namespace nmc::nn {

inline constexpr uint32_t kCheckpointVersion = 1;

struct Checkpoint {
  std::string kind;       // "cnn", "vqa", ...
  Json config;            // architecture config (to rebuild the model)
  Json state;             // training state: step, epoch, rng, metrics
  std::string optimizer;  // serialized optimizer state ("" if none)
};

// Writes `module`'s parameters and buffers with `meta` to `path` atomically.
void SaveCheckpoint(const std::string& path, const torch::nn::Module& module,
                    const Checkpoint& meta);

// Reads only the header (kind, config, state); throws InputError naming the
// path on a damaged or foreign file.
Checkpoint ReadCheckpointHeader(const std::string& path);

// True when `path` exists and its training state's integer `key` ("step",
// "epoch") is at least `target`: a finished run that resuming would not
// train any further.
bool CheckpointReached(const std::string& path, const std::string& key, int64_t target);

// Loads `path` into `module`: the kind must be `kind` and every parameter
// and buffer must match by name, dtype and shape (else InputError naming the
// path and the tensor). Returns the header.
Checkpoint LoadCheckpoint(const std::string& path, const std::string& kind,
                          torch::nn::Module* module);
// The same from a file's bytes (errors name `source`); ParseCheckpointHeader
// is ReadCheckpointHeader's.
Checkpoint LoadCheckpointFromBytes(const std::string& bytes, const std::string& source,
                                   const std::string& kind, torch::nn::Module* module);
Checkpoint ParseCheckpointHeader(const std::string& bytes, const std::string& source);

// Where a result came from: {"path", "kind", "fnv1a64" (hex checksum of
// the whole file)}. Throws InputError naming the path if it is unreadable.
Json CheckpointRecord(const std::string& path);

// The checkpoint's bytes without its optimizer state (a smaller file that
// loads the same weights; for shipping models). Throws InputError naming
// `source` if the bytes are not a checkpoint.
std::string StripOptimizer(const std::string& bytes, const std::string& source);

// Optimizer state to and from a byte string (for Checkpoint::optimizer).
std::string SerializeOptimizer(const torch::optim::Optimizer& opt);
// Throws InputError naming `source` if the bytes are not such a state.
void DeserializeOptimizer(const std::string& bytes, torch::optim::Optimizer* opt,
                          const std::string& source = "checkpoint");

}  // namespace nmc::nn

#endif  // NMC_NN_CHECKPOINT_H_
