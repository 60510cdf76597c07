#include "ddmr/sim/batch.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>

namespace ddmr {

void simulate_batch(std::span<const Scenario> scenarios, std::span<SimulationResult> results,
                    unsigned threads) {
  simulate_batch(scenarios, results, threads, RunOptions{.output_clock = false});
}

void simulate_batch(std::span<const Scenario> scenarios, std::span<SimulationResult> results,
                    unsigned threads, const RunOptions& options) {
  if (scenarios.size() != results.size()) {
    throw std::invalid_argument("simulate_batch: as many results as scenarios are needed");
  }
  const std::size_t n = scenarios.size();
  if (threads == 0) threads = default_thread_count();
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(n, 1)));
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) results[i] = simulate(scenarios[i], nullptr, options);
    return;
  }
  // Workers take chunks of consecutive scenarios from a shared counter: runs differ in cost (a
  // stiff one takes 100x longer), so a static split would leave cores idle.
  constexpr std::size_t kChunk = 16;
  std::atomic<std::size_t> next{0};
  ThreadPool pool(threads);
  pool.run([&](unsigned) {
    for (;;) {
      const std::size_t begin = next.fetch_add(kChunk, std::memory_order_relaxed);
      if (begin >= n) return;
      const std::size_t end = std::min(n, begin + kChunk);
      for (std::size_t i = begin; i < end; ++i) {
        results[i] = simulate(scenarios[i], nullptr, options);
      }
    }
  });
}

}  // namespace ddmr
