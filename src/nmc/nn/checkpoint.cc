#include "nmc/nn/checkpoint.h"

#include <filesystem>

#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>

#include "nmc/core/binary_io.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"

namespace nmc::nn {

namespace {

constexpr char kMagic[8] = {'N', 'M', 'C', 'C', 'K', 'P', 'T', '1'};

void PutBytes(std::string* out, const std::string& s) {
  AppendPod<uint64_t>(out, s.size());
  out->append(s);
}

enum DType : uint8_t { kF32 = 0, kF64 = 1, kI64 = 2, kI32 = 3, kU8 = 4 };

DType ToDType(torch::ScalarType t) {
  switch (t) {
    case torch::kFloat: return kF32;
    case torch::kDouble: return kF64;
    case torch::kLong: return kI64;
    case torch::kInt: return kI32;
    case torch::kByte: return kU8;
    default: NMC_CHECK_MSG(false, "unsupported tensor dtype " << t);
  }
  return kF32;
}

torch::ScalarType FromDType(DType d) {
  switch (d) {
    case kF32: return torch::kFloat;
    case kF64: return torch::kDouble;
    case kI64: return torch::kLong;
    case kI32: return torch::kInt;
    case kU8: return torch::kByte;
  }
  return torch::kFloat;
}

// Every parameter and buffer by name.
std::map<std::string, torch::Tensor> NamedTensors(const torch::nn::Module& m) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : m.named_parameters(true)) out[p.key()] = p.value();
  for (const auto& b : m.named_buffers(true)) out[b.key()] = b.value();
  return out;
}

constexpr uint32_t kMaxRank = 8;
constexpr uint64_t kDTypeBytes[] = {4, 8, 8, 4, 1};  // by DType

std::string ShapeString(const std::vector<int64_t>& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

struct Parsed {
  Checkpoint meta;
  struct Entry {
    DType dtype;
    std::vector<int64_t> shape;
    size_t offset, bytes;
  };
  std::map<std::string, Entry> tensors;
};

Parsed Parse(const std::string& bytes, const std::string& path) {
  if (bytes.size() < sizeof kMagic + 8 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    ThrowInputError(path, "magic", "not an nmc checkpoint");
  const size_t body = bytes.size() - 8;
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + body, 8);
  if (stored != Fnv1a64(bytes.data(), body))
    ThrowInputError(path, "checksum", "the checkpoint is damaged or truncated");
  ByteReader in(bytes, body, path);
  in.Skip(sizeof kMagic, "magic");
  const uint32_t version = in.Get<uint32_t>("version");
  if (version != kCheckpointVersion)
    ThrowInputError(path, "version", "unsupported checkpoint version " + std::to_string(version));
  Parsed p;
  const Json header = ParseJson(in.Bytes(in.Get<uint64_t>("header"), "header"), path);
  const JsonReader hr(header, path, "header");
  p.meta.kind = hr.String("kind");
  p.meta.config = hr.Field("config").json();
  p.meta.state = hr.Field("state").json();
  const uint32_t n = in.Get<uint32_t>("tensor count");
  for (uint32_t i = 0; i < n; ++i) {
    const std::string name = in.Bytes(in.Get<uint32_t>("tensor name"), "tensor name");
    Parsed::Entry e;
    e.dtype = static_cast<DType>(in.Get<uint8_t>("dtype"));
    if (e.dtype > kU8) ThrowInputError(path, name, "unknown dtype");
    const uint32_t rank = in.Get<uint32_t>("rank");
    if (rank > kMaxRank) ThrowInputError(path, name, "rank " + std::to_string(rank) + " > 8");
    // The element count, checked against overflow, must match the bytes
    // stored: a short tensor would be read past its end.
    uint64_t numel = 1;
    for (uint32_t r = 0; r < rank; ++r) {
      const int64_t d = in.Get<int64_t>("shape");
      if (d < 0 || (d > 0 && numel > (uint64_t{1} << 40) / static_cast<uint64_t>(d)))
        ThrowInputError(path, name, "shape entry " + std::to_string(d) + " out of range");
      numel *= static_cast<uint64_t>(d);
      e.shape.push_back(d);
    }
    e.bytes = in.Get<uint64_t>("tensor bytes");
    if (e.bytes != numel * kDTypeBytes[e.dtype])
      ThrowInputError(path, name, "holds " + std::to_string(e.bytes) + " bytes but its shape " +
                                      ShapeString(e.shape) + " needs " +
                                      std::to_string(numel * kDTypeBytes[e.dtype]));
    e.offset = in.pos();
    in.Skip(e.bytes, "tensor data");
    if (!p.tensors.emplace(name, e).second) ThrowInputError(path, name, "tensor stored twice");
  }
  p.meta.optimizer = in.Bytes(in.Get<uint64_t>("optimizer"), "optimizer");
  if (in.pos() != body) ThrowInputError(path, "optimizer", "bytes after the optimizer state");
  return p;
}


}  // namespace

void SaveCheckpoint(const std::string& path, const torch::nn::Module& module,
                    const Checkpoint& meta) {
  std::string out(kMagic, sizeof kMagic);
  AppendPod<uint32_t>(&out, kCheckpointVersion);
  const Json header = {{"kind", meta.kind}, {"config", meta.config}, {"state", meta.state}};
  PutBytes(&out, header.dump());
  const auto tensors = NamedTensors(module);
  AppendPod<uint32_t>(&out, static_cast<uint32_t>(tensors.size()));
  for (const auto& [name, t] : tensors) {
    const torch::Tensor c = t.detach().cpu().contiguous();
    AppendPod<uint32_t>(&out, static_cast<uint32_t>(name.size()));
    out.append(name);
    AppendPod<uint8_t>(&out, ToDType(c.scalar_type()));
    AppendPod<uint32_t>(&out, static_cast<uint32_t>(c.dim()));
    for (int64_t d : c.sizes()) AppendPod<int64_t>(&out, d);
    const size_t bytes = c.numel() * c.element_size();
    AppendPod<uint64_t>(&out, bytes);
    out.append(static_cast<const char*>(c.data_ptr()), bytes);
  }
  PutBytes(&out, meta.optimizer);
  AppendPod<uint64_t>(&out, Fnv1a64(out.data(), out.size()));
  WriteFileAtomic(path, out);
}

Json CheckpointRecord(const std::string& path) {
  return {{"path", path},
          {"kind", ReadCheckpointHeader(path).kind},
          {"fnv1a64", HexChecksum(ReadFile(path))}};
}

std::string StripOptimizer(const std::string& bytes, const std::string& source) {
  const Parsed p = Parse(bytes, source);
  // The blob and its length sit just before the trailing checksum.
  const size_t blob_at = bytes.size() - 8 - p.meta.optimizer.size() - 8;
  std::string out = bytes.substr(0, blob_at);
  AppendPod<uint64_t>(&out, 0);
  AppendPod<uint64_t>(&out, Fnv1a64(out.data(), out.size()));
  return out;
}

Checkpoint ReadCheckpointHeader(const std::string& path) {
  return Parse(ReadFile(path), path).meta;
}

bool CheckpointReached(const std::string& path, const std::string& key, int64_t target) {
  if (!std::filesystem::exists(path)) return false;
  const Json& state = ReadCheckpointHeader(path).state;
  return state.contains(key) && state[key].is_number_integer() && state[key].get<int64_t>() >= target;
}

Checkpoint ParseCheckpointHeader(const std::string& bytes, const std::string& source) {
  return Parse(bytes, source).meta;
}

Checkpoint LoadCheckpoint(const std::string& path, const std::string& kind,
                          torch::nn::Module* module) {
  return LoadCheckpointFromBytes(ReadFile(path), path, kind, module);
}

Checkpoint LoadCheckpointFromBytes(const std::string& bytes, const std::string& path,
                                   const std::string& kind, torch::nn::Module* module) {
  const Parsed p = Parse(bytes, path);
  if (p.meta.kind != kind)
    ThrowInputError(path, "kind", "holds a '" + p.meta.kind + "' model, expected '" + kind + "'");
  auto tensors = NamedTensors(*module);
  for (const auto& [name, e] : p.tensors)
    if (!tensors.count(name))
      ThrowInputError(path, name, "tensor not in this model (different architecture?)");
  // Check every tensor before copying any, so a rejected file leaves the
  // model untouched.
  for (auto& [name, t] : tensors) {
    auto it = p.tensors.find(name);
    if (it == p.tensors.end())
      ThrowInputError(path, name, "the model's tensor is missing from the checkpoint (different architecture?)");
    const Parsed::Entry& e = it->second;
    const std::vector<int64_t> want(t.sizes().begin(), t.sizes().end());
    if (e.shape != want)
      ThrowInputError(path, name, "shape " + ShapeString(e.shape) + " but the model has " +
                                      ShapeString(want) + " (different architecture?)");
    if (FromDType(e.dtype) != t.scalar_type())
      ThrowInputError(path, name, "dtype differs from the model's");
  }
  torch::NoGradGuard no_grad;
  for (auto& [name, t] : tensors) {
    const Parsed::Entry& e = p.tensors.at(name);
    t.copy_(torch::from_blob(const_cast<char*>(bytes.data() + e.offset), e.shape,
                             torch::TensorOptions().dtype(FromDType(e.dtype))));
  }
  return p.meta;
}

std::string SerializeOptimizer(const torch::optim::Optimizer& opt) {
  torch::serialize::OutputArchive archive;
  opt.save(archive);
  std::ostringstream os;
  archive.save_to(os);
  return os.str();
}

void DeserializeOptimizer(const std::string& bytes, torch::optim::Optimizer* opt,
                          const std::string& source) {
  if (bytes.empty()) return;
  try {
    torch::serialize::InputArchive archive;
    std::istringstream is(bytes);
    archive.load_from(is);
    opt->load(archive);
  } catch (const c10::Error& e) {
    ThrowInputError(source, "optimizer",
                    std::string("unreadable optimizer state: ") + e.what_without_backtrace());
  }
}

}  // namespace nmc::nn
