// The thread pool: every worker runs each job once with its own index, the pool is reused from
// job to job, the caller can work between start() and wait(), and a helper's exception reaches
// the caller.
#include "ddmr/base/thread_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace ddmr {
namespace {

TEST(ThreadPool, EveryWorkerRunsEachJobOnceWithItsIndex) {
  for (unsigned n : {1u, 2u, 3u, 5u}) {
    ThreadPool pool(n);
    ASSERT_EQ(pool.size(), n);
    for (int job = 0; job < 50; ++job) {  // the same helpers serve every job
      std::vector<std::atomic<int>> calls(n);
      pool.run([&](unsigned w) { calls.at(w).fetch_add(1); });
      for (unsigned w = 0; w < n; ++w) EXPECT_EQ(calls[w].load(), 1) << "n " << n << " worker " << w;
    }
  }
}

TEST(ThreadPool, ZeroMeansOneWorkerPerCore) {
  const ThreadPool pool(0);
  EXPECT_EQ(pool.size(), default_thread_count());
  EXPECT_GE(pool.size(), 1u);
}

TEST(ThreadPool, SharesACounterAndLetsTheCallerWorkBeforeJoining) {
  ThreadPool pool(3);
  constexpr int kItems = 10000;
  std::vector<int> hits(kItems, 0);
  std::atomic<int> next{0};
  const std::function<void(unsigned)> job = [&](unsigned) {
    for (int i = next.fetch_add(1); i < kItems; i = next.fetch_add(1)) ++hits[static_cast<std::size_t>(i)];
  };
  pool.start(job);
  int caller_side = 0;
  for (int i = 0; i < 1000; ++i) caller_side += i;  // the caller's own work meanwhile
  job(0);
  pool.wait();
  EXPECT_EQ(caller_side, 499500);
  for (int i = 0; i < kItems; ++i) ASSERT_EQ(hits[static_cast<std::size_t>(i)], 1) << i;
}

TEST(ThreadPool, AHelpersExceptionReachesTheCallerAndThePoolStaysUsable) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.run([](unsigned w) {
                 if (w == 1) throw std::runtime_error("helper failed");
               }),
               std::runtime_error);
  EXPECT_THROW(pool.run([](unsigned w) {
                 if (w == 0) throw std::logic_error("caller failed");
               }),
               std::logic_error);
  std::atomic<int> calls{0};
  pool.run([&](unsigned) { calls.fetch_add(1); });
  EXPECT_EQ(calls.load(), 2);
}

}  // namespace
}  // namespace ddmr
