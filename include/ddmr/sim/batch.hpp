// Many scenarios at once, summaries only: the call a parameter sweep or a planner makes.
#pragma once

#include <span>

#include "ddmr/sim/scenario.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

/// Simulates every scenario summary-only (RunOptions{.output_clock = false}: no time series) and
/// stores its result in results[i]; `threads` workers (0: one per core) take the scenarios in
/// chunks. results.size() must equal scenarios.size(). Each result depends only on its scenario,
/// so the output is the same for any thread count. After each worker's first run, the explicit
/// method allocates no memory per run (a failure's message does); results are written in place.
void simulate_batch(std::span<const Scenario> scenarios, std::span<SimulationResult> results,
                    unsigned threads = 1);

/// The number of workers `threads = 0` means: the hardware's concurrency, at least 1.
unsigned default_thread_count();

}  // namespace ddmr
