// Whole-file reading and atomic writing.
#ifndef NMC_CORE_FILE_IO_H_
#define NMC_CORE_FILE_IO_H_

#include <string>
#include <vector>

namespace nmc {

// Returns the bytes of `path`. Throws InputError naming the path if it cannot
// be read or is not a regular file (a FIFO would block for ever). Every
// input file of the project is read through here.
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

// True iff `a` and `b` name the same file: the same inode when both exist
// (so links, "./x" and "x" compare equal), else the same normalised
// absolute path.
bool SameFile(const std::string& a, const std::string& b);

// A directory written whole or not at all: files go into a temporary
// directory beside `dir` ("<dir>.tmp.<pid>"), which Commit() swaps in for
// `dir` (the old one, if any, is removed after the swap). Destroyed without
// Commit(), it removes the temporary directory and leaves `dir` as it was.
class StagingDir {
 public:
  // `owned` names the entries (files or folders) the command writes in
  // `dir`. Throws InputError naming `flag` at once if `dir` exists and is
  // not a directory, or holds anything else: replacing it would delete
  // what the command did not write (a user's --out . or --out ~).
  StagingDir(const std::string& dir, const std::vector<std::string>& owned,
             const std::string& flag);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  // Where to write.
  const std::string& path() const { return tmp_; }
  // Replaces `dir` by the staged directory. Throws InputError on failure,
  // leaving `dir` as it was.
  void Commit();

 private:
  std::string dir_, tmp_;
  bool committed_ = false;
};

// An exclusive lock on an output, held while a command writes it: the file
// "<path>.lock" holds the holder's pid under flock(2). The kernel drops the
// lock when its holder dies, so a lock file left by a killed run is stale
// and taken over; the holder removes it when done.
class OutputLock {
 public:
  // Takes the lock or throws InputError naming `flag`, `path` and the pid
  // of the run that holds it.
  OutputLock(const std::string& path, const std::string& flag);
  ~OutputLock();
  OutputLock(OutputLock&& other) noexcept;
  OutputLock& operator=(OutputLock&&) = delete;
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  std::string lock_path_;
  int fd_ = -1;
};

}  // namespace nmc

#endif  // NMC_CORE_FILE_IO_H_
