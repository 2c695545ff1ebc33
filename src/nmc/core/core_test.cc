// Unit tests of core's input guarantees: integers that would wrap, numbers
// out of range, and atomic writes that must not replace devices or
// directories, must clean up after killed writers and must report a
// file-size limit.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <sys/wait.h>

#include <csignal>
#include <functional>
#include <filesystem>
#include <string>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/json_util.h"
#include "nmc/core/test_files.h"
#include "nmc/core/thread_pool.h"

#include <atomic>
#include <stdexcept>
#include <vector>

namespace nmc {
namespace {

namespace fs = std::filesystem;

std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonUtilTest, IntegersThatWouldWrapAreRefusedNamingTheField) {
  const Json j = ParseJson(R"({"max_actions": 4294967297, "seed": -1, "big": 18446744073709551615,
                               "ok": 7, "size": 100000})", "cfg");
  const JsonReader r(j, "cfg");
  EXPECT_EQ(r.Int32("ok"), 7);
  EXPECT_NE(ErrorOf([&] { r.Int32("max_actions"); }).find("max_actions"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Field("seed").GetUint64(); }).find("non-negative"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Int("big"); }).find("out of range"), std::string::npos);
  EXPECT_EQ(r.Field("big").GetUint64(), 18446744073709551615ull);
  const std::string e = ErrorOf([&] { r.IntIn("size", 8, 1024); });
  EXPECT_NE(e.find("'size'"), std::string::npos) << e;
  EXPECT_NE(e.find("[8, 1024]"), std::string::npos) << e;
}

TEST(JsonUtilTest, NumberOverflowIsAnInputErrorNamingTheSource) {
  const std::string e = ErrorOf([] { ParseJson(R"({"x": 1e400})", "house.json"); });
  EXPECT_NE(e.find("house.json"), std::string::npos) << e;
}

TEST(FileIoTest, WritingRefusesToReplaceADirectoryOrAFifo) {
  const std::string dir = testing::FreshDir("file_io", "refuse");
  fs::create_directories(dir + "/a_dir");
  EXPECT_NE(ErrorOf([&] { WriteFileAtomic(dir + "/a_dir", "x"); }).find("not a regular file"),
            std::string::npos);
  EXPECT_TRUE(fs::is_directory(dir + "/a_dir"));
  ASSERT_EQ(mkfifo((dir + "/fifo").c_str(), 0600), 0);
  EXPECT_NE(ErrorOf([&] { WriteFileAtomic(dir + "/fifo", "x"); }).find("fifo"), std::string::npos);
  EXPECT_TRUE(fs::is_fifo(dir + "/fifo"));
  EXPECT_NE(ErrorOf([&] { CheckOutputFile("/dev/null", "--out"); }).find("--out"), std::string::npos);
  // A regular file is replaced as before.
  WriteFileAtomic(dir + "/f.json", "1");
  WriteFileAtomic(dir + "/f.json", "2");
  EXPECT_EQ(ReadFile(dir + "/f.json"), "2");
}

TEST(FileIoTest, TemporariesOfDeadWritersAreRemovedOnTheNextWrite) {
  const std::string dir = testing::FreshDir("file_io", "orphans");
  // A pid that does not exist (beyond pid_max) and one that does (ours'
  // parent): only the dead writer's file goes.
  const std::string dead = dir + "/out.json.tmp.2147483646";
  const std::string alive = dir + "/out.json.tmp." + std::to_string(getppid());
  testing::WriteBytes(dead, "half");
  testing::WriteBytes(alive, "in progress");
  WriteFileAtomic(dir + "/out.json", "done");
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_EQ(ReadFile(dir + "/out.json"), "done");
}

TEST(FileIoTest, AFileSizeLimitIsAClearErrorWithNothingLeftBehind) {
  const std::string dir = testing::FreshDir("file_io", "ulimit");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // the limit in a child, so the test process keeps none
    std::signal(SIGXFSZ, SIG_IGN);  // as apps/nmc/main.cc
    rlimit lim{4096, 4096};
    setrlimit(RLIMIT_FSIZE, &lim);
    const std::string e = ErrorOf([&] { WriteFileAtomic(dir + "/big.bin", std::string(1 << 20, 'x')); });
    const bool ok = e.find("big.bin") != std::string::npos &&
                    e.find("file-size limit") != std::string::npos && !fs::exists(dir + "/big.bin");
    bool leftovers = false;
    for (const auto& f : fs::directory_iterator(dir)) leftovers = leftovers || f.exists();
    _exit(ok && !leftovers ? 0 : 1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

TEST(FileIoTest, CheckWritableDirFailsEarlyNamingTheFlag) {
  const std::string dir = testing::FreshDir("file_io", "writable");
  EXPECT_NO_THROW(CheckWritableDir(dir + "/new/sub", "--out"));
  EXPECT_TRUE(fs::is_directory(dir + "/new/sub"));
  EXPECT_TRUE(fs::is_empty(dir + "/new/sub"));  // the probe is gone
  testing::WriteBytes(dir + "/file", "x");
  EXPECT_NE(ErrorOf([&] { CheckWritableDir(dir + "/file", "--out"); }).find("--out"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { CheckWritableDir("/proc/nmc_no_such_dir", "--out"); }).find("--out"),
            std::string::npos);
}

// The pool every parallel part uses (also run under ThreadSanitizer by
// scripts/sanitize.sh): each index exactly once, thread indices in range,
// reuse across calls, and the first exception rethrown after all work
// stopped.
TEST(ThreadPoolTest, EveryIndexOnceAcrossReusedCalls) {
  ThreadPool pool(3);
  for (int round = 0; round < 50; ++round) {
    const int n = 1 + round * 7;
    std::vector<std::atomic<int>> hits(n);
    std::atomic<int> bad_thread{0};
    pool.ParallelFor(n, [&](int i, int t) {
      hits[i].fetch_add(1);
      if (t < 0 || t >= pool.num_threads()) bad_thread.fetch_add(1);
    });
    for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "round " << round << " i " << i;
    ASSERT_EQ(bad_thread.load(), 0);
  }
  pool.ParallelFor(0, [](int, int) { FAIL(); });
}

TEST(ThreadPoolTest, TheFirstExceptionIsRethrownAndThePoolStaysUsable) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.ParallelFor(100, [](int i, int) {
    if (i == 37) throw std::runtime_error("boom");
  }), std::runtime_error);
  std::atomic<int> sum{0};
  pool.ParallelFor(10, [&](int i, int) { sum += i; });
  EXPECT_EQ(sum.load(), 45);
}

}  // namespace
}  // namespace nmc
