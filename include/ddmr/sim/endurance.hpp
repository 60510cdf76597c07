// Endurance: the scenario's run repeated as a cycle until the battery's cutoff (or SoC 0 when no
// cutoff is set), each cycle starting from the previous one's end state; cycles whose state
// repeats are stepped over instead of simulated (docs/endurance.md).
//
// (scenario with a [battery], options) => (time to cutoff, distance, cycles, per-cycle rows)
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>
#include "ddmr/base/interrupt.hpp"
#include "ddmr/numerics/integrator_types.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// One cycle of an endurance run (a row of cycles.csv).
struct EnduranceCycle {
  std::uint64_t cycle = 0;     ///< 1-based
  double start_time_s = 0.0;   ///< time at the cycle's start, s
  double soc_start = 0.0, soc_end = 0.0;
  double min_voltage_V = 0.0;  ///< the lowest terminal voltage in the cycle, V
  double chemical_J = 0.0;     ///< int OCV I_chem dt over the cycle, J
  double bus_J = 0.0;          ///< int V_t I dt over the cycle (the bus energy), J
  double distance_m = 0.0;     ///< path length over the cycle, m
  double mean_current_A = 0.0; ///< int I dt / cycle time, A
  bool simulated = true;       ///< false: stepped over (interpolated, docs/endurance.md)
};

/// Why the endurance run ended.
enum class EnduranceEnd {
  cutoff_voltage,  ///< the terminal voltage reached battery.cutoff_voltage
  empty,           ///< the state of charge reached 0
};

struct EnduranceOptions {
  /// false: simulate every cycle (the reference stepping is measured against)
  bool stepping = true;
  /// bound on the relative local error of each step's SoC drop (docs/endurance.md)
  double tolerance = 1e-7;
  /// most cycles; more is an error (a battery that does not discharge)
  std::uint64_t max_cycles = 100'000'000;
  /// polled between steps; true stops the run as interrupted
  bool (*stop)() = &interrupt_requested;
  /// called after each cycle with the fraction of the state of charge used so far, [0, 1]
  std::function<void(double)> progress;
};

struct EnduranceResult {
  IntegrationStatus status = IntegrationStatus::ok;
  std::string failure;   ///< when not ok: what went wrong
  std::string warning;   ///< non-empty: the drive was not at rest at the end of a cycle
  double cycle_time_s = 0.0;
  double time_to_cutoff_s = 0.0;
  double distance_m = 0.0;
  double cycles = 0.0;   ///< whole cycles plus the fraction of the last
  std::uint64_t whole_cycles = 0;
  double first_chemical_J = 0.0, last_chemical_J = 0.0, mean_chemical_J = 0.0;
  double first_bus_J = 0.0, last_bus_J = 0.0, mean_bus_J = 0.0;  ///< per whole cycle
  double chemical_energy_J = 0.0;  ///< over the whole endurance run
  double bus_energy_J = 0.0;
  EnduranceEnd end = EnduranceEnd::cutoff_voltage;
  double soc_initial = 0.0, soc_final = 0.0;
  double min_voltage_V = 0.0;
  std::uint64_t simulated_cycles = 0;  ///< rows simulated
  std::uint64_t stepped_cycles = 0;    ///< rows stepped over
  std::uint64_t cycle_runs = 0;        ///< cycle integrations, the predictors included
  std::vector<EnduranceCycle> rows;
  bool ok() const { return status == IntegrationStatus::ok; }
};

/// The endurance of the scenario (which must have a battery; else status invalid_input).
EnduranceResult run_endurance(const Scenario& scenario, const EnduranceOptions& options = {});

const char* endurance_end_name(EnduranceEnd e);  ///< "cutoff_voltage" | "empty"

}  // namespace ddmr
