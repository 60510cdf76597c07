// Many missions at once, summaries only: the call a planner comparing routes, or a designer
// sweeping a robot over one route, makes from C++ (the Python module's ddmr.run_missions).
//   (missions, threads) => one MissionResult each, the same for any thread count
#pragma once

#include <span>

#include "ddmr/mission/mission.hpp"

namespace ddmr {

/// Runs every mission summary-only (run_mission without a row sink) and stores its result in
/// results[i]; `threads` workers (0: one per core) take the missions one at a time from a shared
/// counter. results.size() must equal missions.size() (else std::invalid_argument). Each result
/// depends only on its mission. `options` reaches every leg's run (its stop predicate: a SIGINT
/// stops the batch's running missions as `interrupted`).
void run_mission_batch(std::span<const MissionSpec> missions, std::span<MissionResult> results,
                       unsigned threads = 1, const RunOptions& options = {});

}  // namespace ddmr
