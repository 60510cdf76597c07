#include "ddmr/mission/mission_batch.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>

#include "ddmr/base/thread_pool.hpp"

namespace ddmr {

void run_mission_batch(std::span<const MissionSpec> missions, std::span<MissionResult> results,
                       unsigned threads, const RunOptions& options) {
  if (missions.size() != results.size()) {
    throw std::invalid_argument("run_mission_batch: as many results as missions are needed");
  }
  const std::size_t n = missions.size();
  if (threads == 0) threads = default_thread_count();
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(n, 1)));
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) results[i] = run_mission(missions[i], nullptr, options);
    return;
  }
  // one mission at a time from a shared counter: a mission is many runs, so chunks gain nothing
  // and a static split would leave a core idle behind a long mission
  std::atomic<std::size_t> next{0};
  ThreadPool pool(threads);
  pool.run([&](unsigned) {
    for (;;) {
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      results[i] = run_mission(missions[i], nullptr, options);
    }
  });
}

}  // namespace ddmr
