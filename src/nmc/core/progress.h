// A terminal progress bar with rate and ETA, written to stderr.
#ifndef NMC_CORE_PROGRESS_H_
#define NMC_CORE_PROGRESS_H_

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace nmc {

// Thread-safe. Redraws at most 10 times a second; prints nothing when
// disabled (tests, benchmarks) or when stderr is not a terminal and
// `force` is false, except a final summary line.
class ProgressBar {
 public:
  ProgressBar(std::string label, int64_t total, bool enabled = true);
  ~ProgressBar();
  // Adds n completed units.
  void Add(int64_t n = 1);
  // Prints the final line (called by the destructor if not yet done).
  void Finish();

 private:
  void Draw(bool final_line);
  std::string label_;
  int64_t total_;
  int64_t done_ = 0;
  bool enabled_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mu_;
};

}  // namespace nmc

#endif  // NMC_CORE_PROGRESS_H_
