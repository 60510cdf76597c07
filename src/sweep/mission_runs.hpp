// A mission as one run of a sweep (docs/sweep.md, "Missions"): its legs summed into the result a
// scenario run gives (so that every result column means the same), and the mission's own totals.
//   (MissionSpec, MissionResult) => (SimulationResult of the totals, MissionTotals)
// Internal to the sweep layer.
#pragma once

#include <optional>

#include "ddmr/mission/mission.hpp"
#include "ddmr/sim/run.hpp"

namespace ddmr::sweep_detail {

/// What only a mission has: the mission columns of sweep.csv.
struct MissionTotals {
  double distance_m = 0.0;         ///< int |v| dt over every leg
  double duration_s = 0.0;         ///< the legs' durations summed (dwell included)
  /// bus_J / distance_m, as summary.json's totals.energy_per_m_J (none below 1 mm driven)
  std::optional<double> energy_per_m_J;
  double cross_track_rms_m = 0.0;  ///< over every leg, each weighted by its duration
  double cross_track_max_m = 0.0;  ///< the largest of the legs
  double rounds = 0.0;             ///< rounds begun
  std::optional<double> soc_end;   ///< with a battery
};

/// The mission's legs as one result: status and cause of the first failed leg; the energy terms,
/// the time saturated and current-limited summed; the peak current and the largest wheel-speed
/// error the largest of the legs; the final pose that of the last leg; the battery's charge and
/// chemical energy summed, its cutoff time from the mission's start. What the sweep's result
/// columns read is filled; the rest (the solver's work, the other peaks) is left at zero.
SimulationResult mission_result_totals(const MissionSpec& mission, const MissionResult& r);

/// The mission columns' values of a finished mission.
MissionTotals mission_totals(const MissionResult& r);

}  // namespace ddmr::sweep_detail
