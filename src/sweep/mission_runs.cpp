// A mission as one run of a sweep: its legs summed into one result, and the mission's totals.
#include "mission_runs.hpp"

#include <algorithm>
#include <cmath>

#include "ddmr/model/drive_model.hpp"

namespace ddmr::sweep_detail {

SimulationResult mission_result_totals(const MissionSpec& mission, const MissionResult& r) {
  SimulationResult t;
  t.status = r.status;
  if (!r.ok()) {
    t.failure_cause = r.failure;
    return t;
  }
  t.energy = r.energy();
  TrackingReport tr;
  PowerTrainReport pt;
  std::optional<BatteryReport> battery;
  double distance = 0.0;
  for (const LegResult& leg : r.legs) {
    const SimulationResult& run = leg.run;
    t.peak.current_A = std::max(t.peak.current_A, run.peak.current_A);
    t.peak.current_right_A = std::max(t.peak.current_right_A, run.peak.current_right_A);
    t.peak.current_left_A = std::max(t.peak.current_left_A, run.peak.current_left_A);
    t.peak.power_W = std::max(t.peak.power_W, run.peak.power_W);
    t.peak.regen_power_W = std::max(t.peak.regen_power_W, run.peak.regen_power_W);
    t.peak.speed_mps = std::max(t.peak.speed_mps, run.peak.speed_mps);
    if (run.tracking) {
      tr.max_wheel_speed_error_radps =
          std::max(tr.max_wheel_speed_error_radps, run.tracking->max_wheel_speed_error_radps);
      tr.saturated_time_s += run.tracking->saturated_time_s;
      tr.kp = run.tracking->kp;
      tr.ki = run.tracking->ki;
      tr.supply_voltage = run.tracking->supply_voltage;
    }
    if (run.power_train) {
      pt.current_limited_s += run.power_train->current_limited_s;
      pt.events += run.power_train->events;
    }
    if (run.battery) {
      if (!battery) {
        battery = *run.battery;
        battery->charge_Ah = battery->chemical_energy_J = 0.0;
        battery->cutoff_time_s.reset();
      }
      battery->charge_Ah += run.battery->charge_Ah;
      battery->chemical_energy_J += run.battery->chemical_energy_J;
      battery->soc_final = run.battery->soc_final;
      battery->min_voltage_V = std::min(battery->min_voltage_V, run.battery->min_voltage_V);
      if (run.battery->cutoff_time_s && !battery->cutoff_time_s)
        battery->cutoff_time_s = leg.start_time_s + *run.battery->cutoff_time_s;
    }
    distance += leg.distance_m;
    t.final = run.final;
    t.final.time_s = leg.start_time_s + run.final.time_s;
  }
  t.tracking = tr;
  if (make_drive_model(mission.robot.robot).is_hybrid()) t.power_train = pt;
  t.battery = battery;
  t.distance_m = distance;
  return t;
}

MissionTotals mission_totals(const MissionResult& r) {
  MissionTotals m;
  m.distance_m = r.distance_m();
  m.duration_s = r.duration_s();
  const double net = r.energy().net_J;
  m.energy_per_m_J = m.distance_m > 0.0 ? net / m.distance_m : 0.0;
  double sq = 0.0, T = 0.0;
  for (const LegResult& leg : r.legs) {
    sq += leg.cross_track_rms_m * leg.cross_track_rms_m * leg.duration_s;
    T += leg.duration_s;
    m.cross_track_max_m = std::max(m.cross_track_max_m, leg.cross_track_max_m);
    if (leg.soc_end) m.soc_end = leg.soc_end;
  }
  m.cross_track_rms_m = T > 0.0 ? std::sqrt(sq / T) : 0.0;
  m.rounds = r.rounds;
  return m;
}

}  // namespace ddmr::sweep_detail
