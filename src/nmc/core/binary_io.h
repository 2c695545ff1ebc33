// Little helpers for the project's binary files (paths.bin, checkpoints):
// appending plain values, a bounds-checked reader that names the file and
// field on truncation, and the FNV-1a checksum they end with.
#ifndef NMC_CORE_BINARY_IO_H_
#define NMC_CORE_BINARY_IO_H_

#include <cstdint>
#include <cstring>
#include <string>

#include "nmc/core/check.h"

namespace nmc {

// 64-bit FNV-1a of data[0, n).
uint64_t Fnv1a64(const char* data, size_t n);
// Fnv1a64 of `bytes` as 16 lower-case hex digits (checksums in JSON).
std::string HexChecksum(const std::string& bytes);

// Appends the bytes of a trivially copyable value (host byte order).
template <typename T>
void AppendPod(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

// Reads values from bytes[0, end); a read past `end` throws InputError
// "<source>: field '<what>': file is truncated".
class ByteReader {
 public:
  ByteReader(const std::string& bytes, size_t end, const std::string& source)
      : b_(bytes), end_(end), src_(source) {}
  template <typename T>
  T Get(const char* what) {
    Need(sizeof(T), what);
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string Bytes(size_t n, const char* what) {
    Need(n, what);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  void Skip(size_t n, const char* what) {
    Need(n, what);
    pos_ += n;
  }
  size_t pos() const { return pos_; }

 private:
  void Need(size_t n, const char* what) {
    if (n > end_ - pos_) ThrowInputError(src_, what, "file is truncated");
  }
  const std::string& b_;
  size_t end_;
  const std::string& src_;
  size_t pos_ = 0;
};

}  // namespace nmc

#endif  // NMC_CORE_BINARY_IO_H_
