// One forward simulation of a scenario: the robot's motion from its motor voltages, the motors'
// currents and power, and the energy accounting (docs/models.md sections 2 to 5). The shared run
// types (Sample, SimulationResult, RunOptions, RunAccumulator) are in sim/run.hpp.
//
// (scenario, options) => (rows to the sink, energy ledger, final state, peaks, solver report)
#pragma once

#include "ddmr/sim/run.hpp"

namespace ddmr {

/// Simulates the scenario; each output row goes to `sink` (if any) as it is produced.
/// A scenario that breaks a cross-key rule (validate_scenario, validate.hpp) is not run: the result
/// has status invalid_input and the rule's message as failure_cause. Never throws for numerical
/// trouble: a failure is reported in the result, and no row with a non-finite value reaches the
/// sink. options.stop (by default: a SIGINT or SIGTERM caught by an InterruptScope) stops it as
/// `interrupted`. Linear wheel dynamics with `automatic` take the exact path (exact.hpp).
/// After a thread's first run, a run on the explicit method allocates no memory unless it fails.
SimulationResult simulate(const Scenario& scenario, SampleSink* sink = nullptr,
                          const RunOptions& options = {});

}  // namespace ddmr
