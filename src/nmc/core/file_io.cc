#include "nmc/core/file_io.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nmc/core/check.h"

namespace nmc {

std::string ReadFile(const std::string& path) {
  // A FIFO or device would block the open (or never end): every input is a
  // regular file, checked before it is opened.
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    ThrowInputError(path, "", S_ISDIR(st.st_mode) ? "is a directory, not a regular file"
                                                  : "is not a regular file (a FIFO, socket or device)");
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "", "cannot open for reading");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) ThrowInputError(path, "", "read failed");
  return os.str();
}

void MakeDirs(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) ThrowInputError(dir, "", "cannot create directory: " + ec.message());
}

namespace {

// Removes "<path>.tmp.<pid>" files whose writer process no longer exists.
void RemoveOrphanedTemporaries(const std::filesystem::path& p) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string prefix = p.filename().string() + ".tmp.";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    if (pid == getpid()) continue;
    if (pid > 0 && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(it->path(), ec);
  }
}

}  // namespace

void CheckOutputFile(const std::string& path, const std::string& flag) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    ThrowInputError(flag, path, "exists and is not a regular file; refusing to replace it");
}

void CheckWritableDir(const std::string& dir, const std::string& flag) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    ThrowInputError(flag, dir, "exists and is not a directory");
  try {
    MakeDirs(dir);
  } catch (const InputError& e) {
    ThrowInputError(flag, dir, e.what());
  }
  const std::string probe = dir + "/.nmc_write_probe." + std::to_string(getpid());
  FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) ThrowInputError(flag, dir, std::string("cannot write there: ") + std::strerror(errno));
  std::fclose(f);
  std::remove(probe.c_str());
}

void WriteFileAtomic(const std::string& path, const std::string& data) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) MakeDirs(p.parent_path().string());
  CheckOutputFile(path, path);
  RemoveOrphanedTemporaries(p);
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) ThrowInputError(path, "", std::string("cannot write: ") +
                                        std::strerror(errno));
  const size_t n = std::fwrite(data.data(), 1, data.size(), f);
  const bool ok = n == data.size() && std::fflush(f) == 0 &&
                  fsync(fileno(f)) == 0;
  std::fclose(f);
  if (!ok) {
    std::remove(tmp.c_str());
    ThrowInputError(path, "", "write failed (disk full or file-size limit?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    ThrowInputError(path, "", std::string("cannot rename into place: ") +
                                  std::strerror(errno));
  }
}

bool SameFile(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  const fs::path pa = fs::weakly_canonical(fs::absolute(a), ec);
  const fs::path pb = fs::weakly_canonical(fs::absolute(b), ec);
  return pa.lexically_normal() == pb.lexically_normal();
}

StagingDir::StagingDir(const std::string& dir, const std::vector<std::string>& owned,
                       const std::string& flag)
    : dir_(dir) {
  namespace fs = std::filesystem;
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    if (!fs::is_directory(dir_, ec)) ThrowInputError(flag, dir, "exists and is not a directory");
    for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (std::find(owned.begin(), owned.end(), name) == owned.end())
        ThrowInputError(flag, dir,
                        "holds '" + name +
                            "', which this command does not write; the directory is replaced "
                            "whole, so give an empty one or one this command wrote");
    }
  }
  // A killed run's staging folder (<dir>.tmp.<dead pid>) goes, as a killed
  // writer's temporary file does.
  RemoveOrphanedTemporaries(fs::path(dir_));
  tmp_ = dir_ + ".tmp." + std::to_string(getpid());
  std::filesystem::remove_all(tmp_, ec);
  MakeDirs(tmp_);
}

StagingDir::~StagingDir() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::remove_all(tmp_, ec);
}

void StagingDir::Commit() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string old = dir_ + ".old." + std::to_string(getpid());
  fs::remove_all(old, ec);
  const bool had = fs::exists(dir_, ec);
  if (had && std::rename(dir_.c_str(), old.c_str()) != 0)
    ThrowInputError(dir_, "", std::string("cannot move aside to replace it: ") + std::strerror(errno));
  if (std::rename(tmp_.c_str(), dir_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    if (had) std::rename(old.c_str(), dir_.c_str());
    ThrowInputError(dir_, "", "cannot move the new one into place: " + why);
  }
  committed_ = true;
  if (had) fs::remove_all(old, ec);
}

OutputLock::OutputLock(const std::string& path, const std::string& flag) : lock_path_(path + ".lock") {
  const std::filesystem::path p(lock_path_);
  if (p.has_parent_path()) MakeDirs(p.parent_path().string());
  // Another run may remove the lock file between our open and our flock:
  // then the inode we locked is no longer the path's, and we try again.
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int fd = open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      ThrowInputError(flag, path, std::string("cannot create its lock file: ") + std::strerror(errno));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {0};
      const ssize_t n = pread(fd, buf, sizeof(buf) - 1, 0);
      close(fd);
      const std::string pid = n > 0 ? std::string(buf, static_cast<size_t>(n)) : "?";
      ThrowInputError(flag, path,
                      "is being written by another run (pid " + pid.substr(0, pid.find('\n')) +
                          ", lock " + lock_path_ + "); wait for it or give another output");
    }
    struct stat by_fd {}, by_path {};
    if (fstat(fd, &by_fd) == 0 && stat(lock_path_.c_str(), &by_path) == 0 &&
        by_fd.st_ino == by_path.st_ino && by_fd.st_dev == by_path.st_dev) {
      const std::string pid = std::to_string(getpid()) + "\n";
      if (ftruncate(fd, 0) != 0 || pwrite(fd, pid.data(), pid.size(), 0) < 0) {
        close(fd);
        ThrowInputError(flag, path, std::string("cannot write its lock file: ") + std::strerror(errno));
      }
      fd_ = fd;
      return;
    }
    close(fd);
  }
  ThrowInputError(flag, path, "its lock file keeps changing; is another run starting?");
}

OutputLock::OutputLock(OutputLock&& other) noexcept
    : lock_path_(std::move(other.lock_path_)), fd_(other.fd_) {
  other.fd_ = -1;
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  unlink(lock_path_.c_str());  // still locked: no one else holds this inode
  close(fd_);
}

}  // namespace nmc
