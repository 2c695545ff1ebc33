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
#include <cmath>
#include <functional>
#include <limits>
#include <filesystem>
#include <string>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/image.h"
#include "nmc/core/json_util.h"
#include "nmc/core/test_files.h"
#include "nmc/core/thread_pool.h"

#include <atomic>
#include <stdexcept>
#include <vector>

namespace nmc {
namespace {

namespace fs = std::filesystem;

using testing::ErrorOf;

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

// Outputs compared with inputs by file identity (docs/reliability.md).
TEST(FileIoTest, SameFileComparesIdentityNotSpelling) {
  const std::string dir = testing::FreshDir("file_io", "same");
  testing::WriteBytes(dir + "/a", "x");
  testing::WriteBytes(dir + "/b", "x");
  fs::create_symlink("a", dir + "/link");
  EXPECT_TRUE(SameFile(dir + "/a", dir + "/./a"));
  EXPECT_TRUE(SameFile(dir + "/a", dir + "/link"));
  EXPECT_TRUE(SameFile(dir + "/sub/../a", dir + "/a"));
  EXPECT_FALSE(SameFile(dir + "/a", dir + "/b"));            // equal bytes, other files
  EXPECT_TRUE(SameFile(dir + "/new", dir + "/./new"));       // neither exists yet
  EXPECT_FALSE(SameFile(dir + "/new", dir + "/a"));
}

// A second holder is refused naming the first's pid; a lock file that no
// process holds (left by a killed run) is taken over; the holder removes it.
TEST(FileIoTest, OutputLockIsExclusiveAndStaleLocksAreTakenOver) {
  const std::string dir = testing::FreshDir("file_io", "lock");
  const std::string out = dir + "/run.ckpt";
  {
    OutputLock first(out, "--out");
    EXPECT_TRUE(fs::exists(out + ".lock"));
    const std::string e = ErrorOf([&] { OutputLock second(out, "--out"); });
    EXPECT_NE(e.find("--out"), std::string::npos) << e;
    EXPECT_NE(e.find("pid " + std::to_string(getpid())), std::string::npos) << e;
  }
  EXPECT_FALSE(fs::exists(out + ".lock"));
  testing::WriteBytes(out + ".lock", "999999\n");  // no one holds it
  EXPECT_NO_THROW(OutputLock again(out, "--out"));
  EXPECT_FALSE(fs::exists(out + ".lock"));
}

// A staged directory replaces the old one whole, or not at all.
TEST(FileIoTest, StagingDirSwapsInWholeOrLeavesTheOldOne) {
  const std::string dir = testing::FreshDir("file_io", "staging");
  const std::string models = dir + "/models";
  fs::create_directories(models);
  testing::WriteBytes(models + "/old", "old");
  {
    StagingDir staged(models, {"old", "new"}, "--out");
    testing::WriteBytes(staged.path() + "/new", "new");
  }  // not committed: a failure part-way
  EXPECT_EQ(ReadFile(models + "/old"), "old");
  EXPECT_FALSE(fs::exists(models + "/new"));
  {
    StagingDir staged(models + "/", {"old", "new"}, "--out");
    testing::WriteBytes(staged.path() + "/new", "new");
    staged.Commit();
  }
  EXPECT_EQ(ReadFile(models + "/new"), "new");
  EXPECT_FALSE(fs::exists(models + "/old"));
  // A directory holding something the command does not write is refused
  // up front, before any work.
  fs::create_directories(dir + "/home");
  testing::WriteBytes(dir + "/home/notes.txt", "mine");
  const std::string e = ErrorOf([&] { StagingDir s(dir + "/home", {"new"}, "--out"); });
  EXPECT_NE(e.find("notes.txt"), std::string::npos) << e;
  EXPECT_EQ(ReadFile(dir + "/home/notes.txt"), "mine");
  fs::remove_all(dir + "/home");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.exists();
  EXPECT_EQ(entries, 1);  // no .tmp or .old directory left
  // A killed run's staging folder is removed by the next run on the same
  // output (pid 2^22 + 1 is above Linux's pid limit, so never alive).
  fs::create_directories(models + ".tmp.4194305/episodes");
  testing::WriteBytes(models + ".tmp.4194305/episodes/x", "half");
  { StagingDir staged(models, {"old", "new"}, "--out"); }
  EXPECT_FALSE(fs::exists(models + ".tmp.4194305"));
}

// Drawing clips to the image before any pixel coordinate becomes an int, so
// a far or non-finite point neither overflows the fill loop (a hang) nor
// walks billions of line steps.
TEST(ImageTest, DrawingFarOrNonFinitePointsClipsAndReturns) {
  Image img(32, 32, {0, 0, 0});
  const Rgb red{255, 0, 0};
  FillCircle(&img, 53687090.625 * 40, 16, 5, red);
  FillCircle(&img, std::nan(""), 16, 5, red);
  FillCircle(&img, 16, 16, 1e300, red);  // covers the image: every pixel, once
  EXPECT_EQ(img.Get(0, 0).r, 255);
  EXPECT_EQ(img.Get(31, 31).r, 255);
  Image line(32, 32, {0, 0, 0});
  DrawLine(&line, -1e18, 16.2, 1e18, 16.2, red, 1);  // returns (where it ends is rounding)
  DrawLine(&line, -1e6, 16.2, 1e6, 16.2, red, 1);    // crosses the image
  EXPECT_EQ(line.Get(0, 16).r, 255);
  EXPECT_EQ(line.Get(31, 16).r, 255);
  EXPECT_EQ(line.Get(16, 10).r, 0);
  DrawLine(&line, 1e18, 1e18, 2e18, 2e18, red, 3);     // misses it
  DrawLine(&line, 0, 0, std::numeric_limits<double>::infinity(), 0, red, 1);
  Image inside(32, 32, {0, 0, 0});
  DrawLine(&inside, 2.3, 4.1, 20.7, 9.9, red, 1);      // unclipped: both ends drawn
  EXPECT_EQ(inside.Get(2, 4).r, 255);
  EXPECT_EQ(inside.Get(21, 10).r, 255);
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
