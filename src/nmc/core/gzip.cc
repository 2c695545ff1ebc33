#include "nmc/core/gzip.h"

#include <zlib.h>

#include <sstream>

#include "nmc/core/check.h"

namespace nmc {
namespace {

constexpr int kGzipWindow = 15 + 16;  // zlib's window bits with a gzip wrapper
constexpr size_t kChunk = 1 << 16;

}  // namespace

std::string GzipCompress(const std::string& data) {
  z_stream z{};
  NMC_CHECK(deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, kGzipWindow, 9, Z_DEFAULT_STRATEGY) == Z_OK);
  std::string out(deflateBound(&z, data.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  NMC_CHECK_MSG(rc == Z_STREAM_END, "deflate: " << rc);
  return out;
}

std::string GzipDecompress(const std::string& gz, const std::string& source, size_t max_bytes) {
  if (gz.size() < 2 || static_cast<unsigned char>(gz[0]) != 0x1f ||
      static_cast<unsigned char>(gz[1]) != 0x8b)
    ThrowInputError(source, "gzip", "is not gzip data");
  std::string out;
  size_t at = 0;
  while (at < gz.size()) {  // one member after another (cat a.gz b.gz)
    z_stream z{};
    NMC_CHECK(inflateInit2(&z, kGzipWindow) == Z_OK);
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gz.data() + at));
    z.avail_in = static_cast<uInt>(gz.size() - at);
    int rc = Z_OK;
    while (rc == Z_OK) {
      const size_t had = out.size();
      out.resize(had + kChunk);
      z.next_out = reinterpret_cast<Bytef*>(out.data() + had);
      z.avail_out = static_cast<uInt>(kChunk);
      rc = inflate(&z, Z_NO_FLUSH);
      out.resize(had + kChunk - z.avail_out);
      if (out.size() > max_bytes) {
        inflateEnd(&z);
        ThrowInputError(source, "gzip", "expands to more than " + std::to_string(max_bytes) + " bytes");
      }
      if (rc == Z_BUF_ERROR && z.avail_in == 0) break;  // input ends mid-stream
    }
    const size_t used = z.total_in;
    inflateEnd(&z);
    if (rc != Z_STREAM_END)
      ThrowInputError(source, "gzip",
                      rc == Z_BUF_ERROR ? std::string("is cut short") : "is damaged (zlib: " + std::to_string(rc) + ")");
    at += used;
  }
  return out;
}

}  // namespace nmc
