#include "ddmr/base/thread_pool.hpp"

#include <algorithm>

namespace ddmr {

unsigned default_thread_count() { return std::max(1u, std::thread::hardware_concurrency()); }

ThreadPool::ThreadPool(unsigned threads) {
  if (threads == 0) threads = default_thread_count();
  helpers_.reserve(threads - 1);
  for (unsigned w = 1; w < threads; ++w) helpers_.emplace_back([this, w] { helper_loop(w); });
}

ThreadPool::~ThreadPool() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  helpers_.clear();  // joins
}

void ThreadPool::start(const std::function<void(unsigned)>& job) {
  if (helpers_.empty()) return;
  {
    const std::lock_guard lock(mutex_);
    job_ = &job;
    busy_ = static_cast<unsigned>(helpers_.size());
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
}

void ThreadPool::wait() {
  if (helpers_.empty()) return;
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return busy_ == 0; });
  job_ = nullptr;
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void ThreadPool::run(const std::function<void(unsigned)>& job) {
  start(job);
  std::exception_ptr mine;
  try {
    job(0);
  } catch (...) {
    mine = std::current_exception();
  }
  wait();
  if (mine) std::rethrow_exception(mine);
}

void ThreadPool::helper_loop(unsigned worker) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(unsigned)>* job = nullptr;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    std::exception_ptr error;
    try {
      (*job)(worker);
    } catch (...) {
      error = std::current_exception();
    }
    {
      const std::lock_guard lock(mutex_);
      if (error && !error_) error_ = error;
      --busy_;
    }
    done_.notify_all();
  }
}

}  // namespace ddmr
