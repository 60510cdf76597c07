// Internal: the exact path under speed control (docs/exact.md, "Speed control"): a [motion]
// profile followed by the PI loops of control.hpp, solved in closed form while no motor saturates.
//
// (scenario with [motion], sink, options) => (rows, energy ledger, final state, tracking), or
// declines (nullopt)
#pragma once

#include <optional>
#include <string_view>

#include "ddmr/model/drive_model.hpp"
#include "ddmr/sim/drive_terms.hpp"
#include "ddmr/sim/run.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr::exact_detail {

/// Why the closed loop of a [motion] scenario has no closed form here, or empty if it has one.
SolverDecline controlled_decline(const Scenario& s, const DriveModel& c);

/// The speed-controlled run in closed form, or nullopt: a static reason (above), or a motor's
/// controller output reaching the supply voltage during the run (saturation), seen as it happens.
/// With a sink, a summary-only run goes first, so that no row reaches the sink of a declined run.
std::optional<SimulationResult> simulate_controlled_exact(const Scenario& s, const DriveModel& c,
                                                          SampleSink* sink,
                                                          const RunOptions& options,
                                                          SolverDecline* why);

}  // namespace ddmr::exact_detail
