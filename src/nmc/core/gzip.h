// gzip (RFC 1952) in memory, through zlib: per-episode sidecars that would
// weigh ten times as much as plain JSON.
#ifndef NMC_CORE_GZIP_H_
#define NMC_CORE_GZIP_H_

#include <cstddef>
#include <string>

namespace nmc {

// `data` as one gzip member at the best compression. The header carries no
// name and no time, so the same bytes in give the same bytes out.
std::string GzipCompress(const std::string& data);

// The most bytes GzipDecompress gives (a small file must not expand to fill
// memory); the largest Table 1 sidecar so far expands to 22 MB.
inline constexpr size_t kMaxGunzipBytes = size_t{1} << 28;

// The bytes of the gzip data `gz` (one or more members). Throws InputError
// naming `source` if it is not gzip, is damaged, is cut short or expands to
// more than `max_bytes`.
std::string GzipDecompress(const std::string& gz, const std::string& source,
                           size_t max_bytes = kMaxGunzipBytes);

}  // namespace nmc

#endif  // NMC_CORE_GZIP_H_
