// Whole-file reading and atomic writing.
#ifndef NMC_CORE_FILE_IO_H_
#define NMC_CORE_FILE_IO_H_

#include <string>

namespace nmc {

// Returns the bytes of `path`. Throws InputError naming the path if it cannot
// be read.
std::string ReadFile(const std::string& path);

// Writes `data` to `path` atomically: to "<path>.tmp.<pid>" first, flushed,
// then renamed over `path`, so a crash never leaves a half-written file.
// Creates missing parent directories. Throws InputError on failure.
void WriteFileAtomic(const std::string& path, const std::string& data);

// Creates `dir` and its parents if missing. Throws InputError on failure.
void MakeDirs(const std::string& dir);

}  // namespace nmc

#endif  // NMC_CORE_FILE_IO_H_
