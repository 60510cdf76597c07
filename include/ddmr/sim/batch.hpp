// Many scenarios at once, summaries only: the call a parameter sweep or a planner makes.
#pragma once

#include <span>

#include "ddmr/base/thread_pool.hpp"
#include "ddmr/sim/scenario.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

/// Simulates every scenario summary-only (RunOptions{.output_clock = false}: no time series) and
/// stores its result in results[i]; `threads` workers of a ThreadPool (0: one per core) take the
/// scenarios in chunks. results.size() must equal scenarios.size(). Each result depends only on its scenario,
/// so the output is the same for any thread count. After each worker's first run, the explicit
/// method allocates no memory per run (a failure's message does); results are written in place.
void simulate_batch(std::span<const Scenario> scenarios, std::span<SimulationResult> results,
                    unsigned threads = 1);

/// The same with each run's options (the output clock, the stop predicate) given: a motion
/// scenario keeps its output clock, as `ddmr sweep` runs it (the Python module's simulate_batch).
void simulate_batch(std::span<const Scenario> scenarios, std::span<SimulationResult> results,
                    unsigned threads, const RunOptions& options);

}  // namespace ddmr
