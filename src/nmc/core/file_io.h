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
// Creates missing parent directories. Refuses (InputError) a `path` that
// exists and is not a regular file (a device, a directory, a FIFO), so that
// writing never replaces one. Removes "<path>.tmp.<pid>" files that killed
// writers left behind (their process is gone). Throws InputError on
// failure, including a full disk or a file-size limit (ulimit -f).
void WriteFileAtomic(const std::string& path, const std::string& data);

// Checks early, before a long job, that files can be written under `dir`
// (created if missing) by creating and removing a probe file there. Throws
// InputError naming `dir` and `flag` (the option that gave it) otherwise.
void CheckWritableDir(const std::string& dir, const std::string& flag);

// Throws InputError naming `flag` if `path` exists and is not a regular
// file (so that writing to it would replace a device or a directory).
void CheckOutputFile(const std::string& path, const std::string& flag);

// Creates `dir` and its parents if missing. Throws InputError on failure.
void MakeDirs(const std::string& dir);

}  // namespace nmc

#endif  // NMC_CORE_FILE_IO_H_
