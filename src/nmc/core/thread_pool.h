// A fixed pool of worker threads with a blocking parallel-for.
#ifndef NMC_CORE_THREAD_POOL_H_
#define NMC_CORE_THREAD_POOL_H_

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace nmc {

class ThreadPool {
 public:
  // num_threads <= 0 means one per hardware core. The calling thread also
  // works during ParallelFor, so a pool of n threads starts n - 1 workers.
  explicit ThreadPool(int num_threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(i, thread_index) for every i in [0, n), spread over the pool,
  // and returns when all calls are done. thread_index is in
  // [0, num_threads()). Not reentrant. The first exception thrown by fn is
  // rethrown here after all work has stopped.
  void ParallelFor(int n, const std::function<void(int, int)>& fn);

 private:
  void WorkerLoop(int thread_index);
  void RunChunks(int thread_index);

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_work_, cv_done_;
  const std::function<void(int, int)>* fn_ = nullptr;
  int n_ = 0;
  int next_ = 0;
  int active_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// Number of hardware threads (at least 1).
int HardwareThreads();

}  // namespace nmc

#endif  // NMC_CORE_THREAD_POOL_H_
