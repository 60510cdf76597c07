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
  // the sums and the peak the mission itself reports (MissionResult), the rest from its legs
  t.peak.current_A = r.peak_current_A();
  t.distance_m = r.distance_m();
  TrackingReport tr;
  tr.saturated_time_s = r.saturated_s();
  PowerTrainReport pt;
  const bool battery = mission.robot.battery.has_value();
  BatteryReport b;
  for (const LegResult& leg : r.legs) {
    tr.max_wheel_speed_error_radps = std::max(tr.max_wheel_speed_error_radps, leg.max_tracking_error_radps);
    pt.current_limited_s += leg.current_limited_s;
    b.charge_Ah += leg.charge_Ah;
    b.chemical_energy_J += leg.chemical_J;
    if (leg.soc_end) b.soc_final = *leg.soc_end;
    if (leg.cutoff_time_s && !b.cutoff_time_s) b.cutoff_time_s = leg.cutoff_time_s;
  }
  if (!r.legs.empty()) {
    const LegResult& last = r.legs.back();
    t.final.time_s = last.start_time_s + last.duration_s;
    t.final.x_m = last.end_pose.x;
    t.final.y_m = last.end_pose.y;
    t.final.heading_rad = last.end_pose.heading;
  }
  if (battery) {
    b.initial_soc = mission.robot.battery->initial_soc;
    t.battery = b;
  }
  t.tracking = tr;
  if (make_drive_model(mission.robot.robot).is_hybrid()) t.power_train = pt;
  return t;
}

MissionTotals mission_totals(const MissionResult& r) {
  MissionTotals m;
  m.distance_m = r.distance_m();
  m.duration_s = r.duration_s();
  // as summary.json's totals: what the bus takes (motors, driver, electronics, brake) per metre
  if (m.distance_m >= 1e-3) m.energy_per_m_J = r.energy().bus_J / m.distance_m;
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
