#include "nmc/core/file_io.h"

#include <signal.h>
#include <unistd.h>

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
    if (pid > 0 && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove(it->path(), ec);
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

}  // namespace nmc
