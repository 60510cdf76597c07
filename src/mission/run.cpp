// Running a mission: each leg one simulate() of the robot with the leg's follower driving its
// plan, from the previous leg's actual end pose, payload and state of charge; the rows go on to
// the mission's sink with the time, energy and arc length running on across the legs.
//
// (MissionSpec) => (rows to the sink, one LegResult per leg run, totals, warnings)
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ddmr/base/thread_pool.hpp"
#include "ddmr/mission/mission.hpp"
#include "ddmr/model/battery.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

namespace {

/// Takes one leg's rows: the path's view of each, the leg's cross-track statistics, and the row
/// passed on to the mission's sink with the mission's offsets.
class LegRows final : public SampleSink {
 public:
  /// t_local: the leg's own time at the run's start (the dwell's run starts at the plan's end).
  LegRows(const FollowerMotion& f, MissionSink* out, int leg, double t0, double e0, double s0,
          double t_local, bool skip_first)
      : f_(f), out_(out), t0_(t0), e0_(e0), s0_(s0), t_local_(t_local), skip_first_(skip_first) {
    row_.leg = leg;
  }

  void on_sample(const Sample& s) override {
    const PathProjection p =
        follower_projection(f_, Pose2{s.x_m, s.y_m, s.heading_rad}, t_local_ + s.time_s);
    const double e = std::abs(p.cross_track);
    sum_sq_ += p.cross_track * p.cross_track;
    max_ = std::max(max_, e);
    ++count_;
    if (out_ == nullptr) return;
    if (skip_first_) {  // the previous leg's last row has this time and state
      skip_first_ = false;
      return;
    }
    row_.sample = s;
    row_.sample.time_s += t0_;
    row_.sample.energy_J += e0_;
    row_.s_m = s0_ + p.s;
    row_.cross_track_m = p.cross_track;
    row_.heading_error_rad = p.heading_error;
    out_->on_row(row_);
  }

  /// Takes the statistics of a run that measured them itself: RMS and max over `count` rows.
  void take_statistics(double rms, double max, std::size_t count) {
    sum_sq_ = rms * rms * static_cast<double>(count);
    max_ = max;
    count_ = count;
  }

  /// Takes the statistics of another run of the same leg (its dwell).
  void merge(const LegRows& o) {
    sum_sq_ += o.sum_sq_;
    max_ = std::max(max_, o.max_);
    count_ += o.count_;
  }
  double rms() const { return count_ ? std::sqrt(sum_sq_ / static_cast<double>(count_)) : 0.0; }
  double max() const { return max_; }
  std::size_t count() const { return count_; }

 private:
  const FollowerMotion& f_;
  MissionSink* out_;
  double t0_, e0_, s0_, t_local_;
  bool skip_first_;
  MissionRow row_;
  double sum_sq_ = 0.0, max_ = 0.0;
  std::size_t count_ = 0;
};

/// True if the battery at `soc` is at or below its cutoff already (at rest, V_t = OCV).
bool at_cutoff(const BatteryParams& p, double soc) {
  const BatteryModel m = make_battery_model(p);
  return soc <= 0.0 || (m.cutoff_V > 0.0 && ocv(m, soc) <= m.cutoff_V);
}

}  // namespace

Scenario leg_scenario(const MissionSpec& mission, std::size_t leg, const Pose2& start,
                      double payload_kg, std::optional<double> soc) {
  const MissionLeg& l = mission.legs.at(leg);
  Scenario s = mission.robot;
  const WheelGeometry wheels{s.robot.wheel_radius, 0.5 * s.robot.wheel_separation};
  MotionSpec m;
  m.profile = FollowerMotion{l.plan, l.follower, wheels};
  s.motion = std::move(m);
  s.initial = InitialPose{start.x, start.y, start.heading};
  s.robot.payload_mass = payload_kg;
  s.simulation.duration = l.plan->duration();
  s.simulation.duration_given = true;
  if (s.battery && soc) s.battery->initial_soc = *soc;
  return s;
}

namespace {

/// Adds one run's energy ledger to `into`, the runs taken in time order (a leg's motion and its
/// dwell, the legs of a mission), from the ledger's registries so that no term is forgotten: the
/// dissipated terms and the source fields summed, a stored term's initial value from the first run
/// (`first`) and its final value from the last one, the balance residuals summed.
void add_energy(EnergySummary& into, const EnergySummary& x, bool first) {
  for (const PowerTerm& t : kPowerTerms) {
    if (t.kind == TermKind::dissipated) {
      into.*t.field += x.*t.field;
      continue;
    }
    if (t.initial_field == nullptr) {  // magnetic: each run starts with no current
      into.*t.field = x.*t.field;
      continue;
    }
    // a stored term with a start value: the runs' changes add up (the potential energy is
    // measured from each run's own start; the kinetic energy's changes telescope)
    if (first) {
      into.*t.initial_field = x.*t.initial_field;
      into.*t.field = x.*t.field;
    } else {
      into.*t.field += x.*t.field - x.*t.initial_field;
    }
  }
  for (const SourceField& f : kSourceFields) into.*f.field += x.*f.field;
  into.balance_residual_J += x.balance_residual_J;
}

}  // namespace

Scenario dwell_scenario(const MissionSpec& mission, std::size_t leg, const Pose2& at,
                        double payload_kg, std::optional<double> soc) {
  Scenario s = mission.robot;
  s.motion.reset();
  s.input_right = ConstantSignal{0.0};
  s.input_left = ConstantSignal{0.0};
  s.initial = InitialPose{at.x, at.y, at.heading};
  s.robot.payload_mass = payload_kg;
  s.simulation.duration = mission.legs.at(leg).dwell_s;
  s.simulation.duration_given = true;
  if (s.battery && soc) s.battery->initial_soc = *soc;
  return s;
}

MissionResult run_mission(const MissionSpec& mission, MissionSink* rows, const RunOptions& options) {
  MissionResult res;
  Pose2 pose{mission.robot.initial.x, mission.robot.initial.y, mission.robot.initial.heading};
  double payload = mission.robot.robot.payload_mass;
  std::optional<double> soc;
  if (mission.robot.battery) soc = mission.robot.battery->initial_soc;
  double t0 = 0.0, e0 = 0.0, s0 = 0.0;
  const int rounds = mission.until_cutoff ? MissionSpec::kMaxCutoffRounds : mission.repeat;
  RunOptions opt = options;
  opt.output_clock = true;  // the rows give the cross-track statistics
  bool first_row = true;
  const auto stop = [&](const SimulationResult& r, int n, int round, const char* part) {
    res.status = r.status;
    res.failure = fmt::format("leg[{}] (round {}){}: {}", n, round, part, r.failure_cause);
  };
  const Pose2 route_start = mission.legs.front().plan->path().pose_at(0.0);
  for (int round = 1; round <= rounds && !res.cutoff_reached; ++round) {
    res.rounds = round;
    // the plans are the first round's: a route that does not come back to its start makes every
    // later round drive them from elsewhere (said once)
    if (round == 2) {
      const Pose2 route_end = mission.legs.back().plan->path().end();
      const double gap = std::hypot(route_end.x - route_start.x, route_end.y - route_start.y);
      if (gap > kRouteClosureTolerance)
        res.warnings.push_back(fmt::format(
            "the last leg ends {:.3g} m from the first leg's start ({:.6g}, {:.6g}): the legs "
            "do not come back to where they begin, and each round after the first drives the "
            "first round's plans from where the robot is",
            gap, route_start.x, route_start.y));
    }
    for (std::size_t i = 0; i < mission.legs.size(); ++i) {
      const MissionLeg& leg = mission.legs[i];
      const int n = static_cast<int>(i);
      if (leg.payload_mass) payload = *leg.payload_mass;
      if (soc && at_cutoff(*mission.robot.battery, *soc)) {
        res.cutoff_reached = true;
        if (!mission.until_cutoff)
          res.warnings.push_back(fmt::format(
              "the battery was at its cutoff before leg[{}] (round {}): the mission stopped there", n, round));
        break;
      }
      // the motion: the follower drives the plan
      Scenario s = leg_scenario(mission, i, pose, payload, soc);
      if (rows == nullptr)
        s.simulation.output_interval = std::max(s.simulation.output_interval, kSummaryRowInterval);
      const FollowerMotion& f = std::get<FollowerMotion>(s.motion->profile);
      LegRows sink(f, rows, n, t0, e0, s0, 0.0, !first_row);
      // summary only: the run's own tracking report measures the cross-track error at the same
      // rows (the follower's projection at each), so no row needs to leave the run
      const SimulationResult r = simulate(s, rows == nullptr ? nullptr : &sink, opt);
      if (rows == nullptr && r.ok() && r.tracking)
        sink.take_statistics(r.tracking->rms_cross_track_m, r.tracking->max_cross_track_m,
                             r.solver.samples);
      if (!r.ok()) {
        stop(r, n, round, "");
        return res;
      }
      first_row = false;
      LegResult L;
      L.leg = n;
      L.round = round;
      L.name = leg.name;
      L.start_time_s = t0;
      L.duration_s = r.final.time_s;
      L.planned_s = leg.plan->duration();
      L.path_length_m = leg.plan->path().length();
      L.distance_m = r.distance_m.value_or(L.path_length_m);
      L.payload_mass = payload;
      L.energy = r.energy;
      L.peak_current_A = r.peak.current_A;
      if (r.tracking) {
        L.saturated_s = r.tracking->saturated_time_s;
        L.max_tracking_error_radps = r.tracking->max_wheel_speed_error_radps;
      }
      if (r.power_train) L.current_limited_s = r.power_train->current_limited_s;
      L.end_pose = Pose2{r.final.x_m, r.final.y_m, r.final.heading_rad};
      L.exact = r.solver.exact;
      for (std::string_view k : r.solver.declined.keys()) L.declined_by.emplace_back(k);
      L.declined_reason = r.solver.declined.reason();
      if (r.battery) {
        L.soc_end = r.battery->soc_final;
        soc = r.battery->soc_final;
        L.cutoff = r.battery->cutoff_time_s.has_value();
        L.charge_Ah = r.battery->charge_Ah;
        L.chemical_J = r.battery->chemical_energy_J;
        if (r.battery->cutoff_time_s) L.cutoff_time_s = t0 + *r.battery->cutoff_time_s;
      }
      // the dwell: standing still, the motors at 0 V, the electronics on
      if (leg.dwell_s > 0.0 && !L.cutoff) {
        Scenario d = dwell_scenario(mission, i, L.end_pose, payload, soc);
        if (rows == nullptr)
          d.simulation.output_interval = std::max(d.simulation.output_interval, kSummaryRowInterval);
        LegRows dsink(f, rows, n, t0 + L.duration_s, e0 + r.energy.net_J, s0, L.duration_s, true);
        const SimulationResult w = simulate(d, &dsink, opt);
          if (!w.ok()) {
          stop(w, n, round, " dwell");
          return res;
        }
        add_energy(L.energy, w.energy, false);
        L.duration_s += w.final.time_s;
        // on a slope the motors at 0 V do not hold the robot: it ends where the dwell left it
        L.end_pose = Pose2{w.final.x_m, w.final.y_m, w.final.heading_rad};
        L.distance_m += w.distance_m.value_or(0.0);
        L.peak_current_A = std::max(L.peak_current_A, w.peak.current_A);
        if (w.battery) {
          L.soc_end = w.battery->soc_final;
          soc = w.battery->soc_final;
          L.cutoff = w.battery->cutoff_time_s.has_value();
          L.charge_Ah += w.battery->charge_Ah;
          L.chemical_J += w.battery->chemical_energy_J;
          if (w.battery->cutoff_time_s) L.cutoff_time_s = t0 + r.final.time_s + *w.battery->cutoff_time_s;
        }
        sink.merge(dsink);
      }
      L.cross_track_rms_m = sink.rms();
      L.cross_track_max_m = sink.max();
      L.cross_track_rows = sink.count();
      const Pose2 planned = leg.plan->path().end();
      L.end_position_error_m = std::hypot(r.final.x_m - planned.x, r.final.y_m - planned.y);
      if (L.saturated_s > 0.0)
        res.warnings.push_back(fmt::format(
            "leg[{}] (round {}): the motors sat at the voltage available for {:.4g} s: the plan "
            "asks more than the motors give (end position error {:.3g} m)",
            n, round, L.saturated_s, L.end_position_error_m));
      if (L.current_limited_s > 0.0)
        res.warnings.push_back(fmt::format(
            "leg[{}] (round {}): the driver held a motor current at driver.current_limit for "
            "{:.4g} s",
            n, round, L.current_limited_s));
      t0 += L.duration_s;
      e0 += L.energy.net_J;
      s0 += L.path_length_m;
      pose = L.end_pose;
      res.legs.push_back(L);
      if (L.cutoff) {
        res.cutoff_reached = true;
        if (!mission.until_cutoff)
          res.warnings.push_back(fmt::format(
              "the battery reached its cutoff in leg[{}] (round {}): the mission stopped there", n, round));
        break;
      }
    }
  }
  if (mission.until_cutoff && !res.cutoff_reached)
    res.warnings.push_back(fmt::format("the battery did not reach its cutoff in {} rounds",
                                       MissionSpec::kMaxCutoffRounds));
  return res;
}

void run_mission_batch(std::span<const MissionSpec> missions, std::span<MissionResult> results,
                       unsigned threads, const RunOptions& options) {
  if (missions.size() != results.size())
    throw std::invalid_argument("run_mission_batch: as many results as missions are needed");
  const std::size_t n = missions.size();
  if (threads == 0) threads = default_thread_count();
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(n, 1)));
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) results[i] = run_mission(missions[i], nullptr, options);
    return;
  }
  // one mission at a time from a shared counter: missions differ widely in cost
  std::atomic<std::size_t> next{0};
  ThreadPool pool(threads);
  pool.run([&](unsigned) {
    for (std::size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < n;)
      results[i] = run_mission(missions[i], nullptr, options);
  });
}

double MissionResult::distance_m() const {
  double d = 0.0;
  for (const LegResult& l : legs) d += l.distance_m;
  return d;
}

double MissionResult::duration_s() const {
  double d = 0.0;
  for (const LegResult& l : legs) d += l.duration_s;
  return d;
}

EnergySummary MissionResult::energy() const {
  EnergySummary e;
  for (std::size_t k = 0; k < legs.size(); ++k) add_energy(e, legs[k].energy, k == 0);
  return e;
}

double MissionResult::peak_current_A() const {
  double p = 0.0;
  for (const LegResult& l : legs) p = std::max(p, l.peak_current_A);
  return p;
}

double MissionResult::saturated_s() const {
  double p = 0.0;
  for (const LegResult& l : legs) p += l.saturated_s;
  return p;
}

double MissionResult::cross_track_rms_m() const {
  // each leg's mean square times its rows, summed, over all the rows
  double sum_sq = 0.0;
  std::size_t rows = 0;
  for (const LegResult& l : legs) {
    sum_sq += l.cross_track_rms_m * l.cross_track_rms_m * static_cast<double>(l.cross_track_rows);
    rows += l.cross_track_rows;
  }
  return rows ? std::sqrt(sum_sq / static_cast<double>(rows)) : 0.0;
}

double MissionResult::cross_track_max_m() const {
  double m = 0.0;
  for (const LegResult& l : legs) m = std::max(m, l.cross_track_max_m);
  return m;
}

}  // namespace ddmr
