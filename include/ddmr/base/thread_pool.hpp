// One pool of worker threads for every parallel loop of ddmr (simulate_batch, the sweep's blocks):
// the helpers are started once and wait between jobs, and the calling thread is worker 0.
//   (job, N workers) => job(0) ... job(N - 1), all returned
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ddmr {

/// The number of workers `threads = 0` means: the hardware's concurrency, at least 1.
unsigned default_thread_count();

/// A fixed set of worker threads (std::jthread). `start(job)` hands the job to every helper and
/// returns; the caller may do other work, then run its own share and `wait()`. The job is called
/// once per worker with the worker's index (the caller is 0, the helpers 1 .. size() - 1); the
/// job itself shares out the work (e.g. from an atomic counter). Starting a job allocates nothing
/// once the pool exists, apart from what the std::function holding it may need.
class ThreadPool {
 public:
  /// A pool of `threads` workers in all (0: default_thread_count()): threads - 1 helpers.
  explicit ThreadPool(unsigned threads);
  /// Stops and joins the helpers (after the running job, if any).
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Workers in all, the caller included (>= 1).
  unsigned size() const { return static_cast<unsigned>(helpers_.size()) + 1; }

  /// Hands `job` to every helper and returns at once. The job must outlive the matching wait().
  /// One job at a time: start() after wait().
  void start(const std::function<void(unsigned worker)>& job);

  /// Waits until every helper has returned from the job; rethrows the first exception a helper
  /// threw.
  void wait();

  /// start(job), job(0) on the calling thread, wait(): the job on every worker. An exception of
  /// job(0) is rethrown after the helpers are done.
  void run(const std::function<void(unsigned worker)>& job);

 private:
  void helper_loop(unsigned worker);

  std::mutex mutex_;
  std::condition_variable wake_;  // a new job, or the end
  std::condition_variable done_;  // a helper finished the job
  const std::function<void(unsigned)>* job_ = nullptr;
  std::uint64_t generation_ = 0;  // counts jobs; a helper runs each generation once
  unsigned busy_ = 0;             // helpers still in the current job
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::jthread> helpers_;  // last: started after the state above exists
};

}  // namespace ddmr
