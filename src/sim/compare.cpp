#include "ddmr/sim/compare.hpp"
#include "ddmr/sim/validate.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ddmr {
namespace {

/// Integrates one velocity-driven model along the rows: trapezoid rule on R i^2 + K_e' w i and on
/// max(P, 0), plus the magnetic term L (i^2 - i0^2) / 2.
class ModelAccumulator {
 public:
  ModelAccumulator(EnergyModel model, const DriveModel& c) : model_(model), c_(c) {}

  /// Adds the node (t, w) at heading phi (rad); returns the model's electrical state there.
  const ModelElectrical& add(double t, const WheelMotion& w, double phi) {
    // the power train's inverse too (docs/models.md): the same forward laws solved for V
    last_ = evaluate_energy_model(model_, c_, w, InverseTerms::power_train, phi);
    const Electrical& e = last_.e;
    // int (R i^2 + K_e' w i) dt and int max(P, 0) dt
    const double q = c_.R * (e.current_right * e.current_right + e.current_left * e.current_left) +
                     c_.Ke * (w.w_right * e.current_right + w.w_left * e.current_left);
    const double p = e.power_right() + e.power_left();
    const double i2 = e.current_right * e.current_right + e.current_left * e.current_left;
    if (!started_) {
      started_ = true;
      i2_initial_ = i2;
    } else {
      const double dt = t - t_prev_;
      resistive_ += 0.5 * dt * (q + q_prev_);
      drawn_ += 0.5 * dt * (std::max(p, 0.0) + std::max(p_prev_, 0.0));
    }
    t_prev_ = t;
    q_prev_ = q;
    p_prev_ = p;
    i2_ = i2;
    peak_power_ = std::max(peak_power_, p);
    peak_current_ = std::max({peak_current_, std::abs(e.current_right), std::abs(e.current_left)});
    return last_;
  }

  /// Net energy up to the last node, J.
  double energy() const { return resistive_ + 0.5 * c_.L * (i2_ - i2_initial_); }

  ModelEnergy result(double regen_efficiency, double acceleration_J) const {
    ModelEnergy m;
    m.net_J = energy();
    m.drawn_J = drawn_;
    m.returned_J = std::max(0.0, drawn_ - m.net_J);  // never below 0 (rounding)
    m.source_J = m.drawn_J - regen_efficiency * m.returned_J;
    m.peak_power_W = peak_power_;
    m.peak_current_A = peak_current_;
    m.acceleration_J = acceleration_J;
    return m;
  }

 private:
  EnergyModel model_;
  DriveModel c_;
  ModelElectrical last_;
  bool started_ = false;
  double t_prev_ = 0.0, q_prev_ = 0.0, p_prev_ = 0.0, i2_ = 0.0, i2_initial_ = 0.0;
  double resistive_ = 0.0, drawn_ = 0.0, peak_power_ = 0.0, peak_current_ = 0.0;
};

/// Runs alongside the full model's simulation: evaluates the other two models at each row.
class CompareRunner : public SampleSink {
 public:
  CompareRunner(const Scenario& s, CompareSink* out)
      : scenario_(s),
        c_(make_drive_model(s.robot)),
        mixed_(EnergyModel::mixed, c_),
        motor_(EnergyModel::motor, c_),
        out_(out) {
    heading_ = s.initial.heading;
    if (s.motion) {
      // corners up to and including the end of the run (one that falls on the end still closes
      // the last interval with its left limit)
      const double t_end = s.simulation.duration;
      append_motion_breakpoints(s.motion->profile, 2.0 * t_end + 1.0, corners_);
      std::erase_if(corners_, [t_end](double t) { return t > t_end; });
      std::sort(corners_.begin(), corners_.end());
    }
  }

  bool wants_motion() const override { return !scenario_.motion; }

  void on_sample(const Sample& s) override {
    // profile-driven: the models see the profile; corners between rows are extra nodes, each as
    // its left limit (just before) and its value
    const MotionProfile& p = scenario_.motion->profile;
    while (next_corner_ < corners_.size() && corners_[next_corner_] <= s.time_s) {
      const double tc = corners_[next_corner_++];
      if (tc <= last_time_) continue;
      const double left = tc - 1e-12 * std::max(1.0, tc);
      add_nodes(left, wheel_motion(p, left, c_.r, c_.b));
      if (tc < s.time_s) add_nodes(tc, wheel_motion(p, tc, c_.r, c_.b));
    }
    row(s, wheel_motion(p, s.time_s, c_.r, c_.b));
  }

  void on_sample_with_motion(const Sample& s, const WheelMotion& w) override { row(s, w); }

  CompareResult finish(SimulationResult full) {
    CompareResult r;
    r.protocol = scenario_.motion ? CompareProtocol::profile_driven : CompareProtocol::voltage_driven;
    r.rows = rows_;
    const double eta = scenario_.supply.regen_efficiency;
    const double t_acc = acc_end_ ? acc_end_time_ : last_time_;
    r.acceleration_end_s = t_acc;
    r.mixed_model = mixed_.result(eta, acc_end_ ? acc_mixed_ : mixed_.energy());
    r.motor_model = motor_.result(eta, acc_end_ ? acc_motor_ : motor_.energy());
    const EnergySummary& e = full.energy;
    r.full_model = ModelEnergy{e.net_J, e.drawn_J, e.returned_J, e.source_J, full.peak.power_W,
                               full.peak.current_A, acc_end_ ? acc_full_ : e.net_J};
    r.max_mixed_power_error_relative = max_full_power_ > 0.0 ? max_power_diff_ / max_full_power_ : 0.0;
    r.full_quadrature_error_J = full_quadrature_ - e.net_J;
    r.full = std::move(full);
    return r;
  }

 private:
  void add_nodes(double t, const WheelMotion& w) {
    const double phi = advance_heading(t, w);
    mixed_.add(t, w, phi);
    motor_.add(t, w, phi);
    last_time_ = t;
  }

  /// The heading at node t: the reference's, by the trapezoid rule on the yaw rate between nodes
  /// (exact where the wheel speeds are piecewise linear with their corners as nodes: trapezoids).
  double advance_heading(double t, const WheelMotion& w) {
    const double yaw = body_yaw_rate(c_, w.w_right, w.w_left);
    if (last_time_ >= 0.0) heading_ += 0.5 * (t - last_time_) * (yaw + yaw_prev_);
    yaw_prev_ = yaw;
    return heading_;
  }

  void row(const Sample& s, const WheelMotion& w) {
    CompareRow r;
    r.time_s = s.time_s;
    r.wheel_speed_right_radps = w.w_right;
    r.wheel_speed_left_radps = w.w_left;
    r.wheel_speed_full_right_radps = s.wheel_speed_right_radps;
    r.wheel_speed_full_left_radps = s.wheel_speed_left_radps;
    r.full = Electrical{s.voltage_right_V, s.voltage_left_V, s.current_right_A, s.current_left_A};
    // voltage-driven: the full model's own heading; profile-driven: the reference's
    const double phi = scenario_.motion ? advance_heading(s.time_s, w) : s.heading_rad;
    r.mixed = mixed_.add(s.time_s, w, phi).e;
    r.motor = motor_.add(s.time_s, w, phi).e;
    r.energy_full_J = s.energy_J;
    r.energy_mixed_J = mixed_.energy();
    r.energy_motor_J = motor_.energy();
    // the full model's power integrated by the same rule, to measure the quadrature's error
    if (rows_ > 0) full_quadrature_ += 0.5 * (s.time_s - last_row_time_) * (s.power_W + last_full_power_);
    last_full_power_ = s.power_W;
    last_time_ = last_row_time_ = s.time_s;
    ++rows_;
    const double p_mixed = r.mixed.power_right() + r.mixed.power_left();
    max_power_diff_ = std::max(max_power_diff_, std::abs(p_mixed - s.power_W));
    max_full_power_ = std::max(max_full_power_, std::abs(s.power_W));
    // acceleration phase: until the mean wheel acceleration falls below 0.1 % of its peak
    const double a = 0.5 * (w.a_right + w.a_left);
    peak_accel_ = std::max(peak_accel_, a);
    if (!acc_end_ && peak_accel_ > 0.0 && a <= 1e-3 * peak_accel_) {
      acc_end_ = true;
      acc_end_time_ = s.time_s;
      acc_full_ = r.energy_full_J;
      acc_mixed_ = r.energy_mixed_J;
      acc_motor_ = r.energy_motor_J;
    }
    if (out_ != nullptr) out_->on_row(r);
  }

  const Scenario& scenario_;
  DriveModel c_;
  ModelAccumulator mixed_, motor_;
  CompareSink* out_;
  std::vector<double> corners_;
  std::size_t next_corner_ = 0;
  double heading_ = 0.0, yaw_prev_ = 0.0;  ///< the reference heading at the last node, rad
  double last_time_ = -1.0, last_row_time_ = 0.0, last_full_power_ = 0.0, full_quadrature_ = 0.0;
  double max_power_diff_ = 0.0, max_full_power_ = 0.0, peak_accel_ = 0.0;
  bool acc_end_ = false;
  double acc_end_time_ = 0.0, acc_full_ = 0.0, acc_mixed_ = 0.0, acc_motor_ = 0.0;
  std::uint64_t rows_ = 0;
};

}  // namespace

CompareResult compare_models(const Scenario& scenario, CompareSink* sink,
                             const RunOptions& options) {
  if (scenario.battery) {
    // the mixed and motor models give the voltage an ideal supply would apply; on a battery the
    // driver applies at most V_t, which they cannot know
    CompareResult refused;
    refused.full = invalid_input_result(ValidationIssue{
        ValidationRule::battery, "battery", "ddmr compare's mixed and motor models assume an ideal supply",
        "a scenario without [battery]", "a [battery] section",
        "run ddmr simulate for the robot on its battery"});
    return refused;
  }
  CompareRunner runner(scenario, sink);
  SimulationResult full = simulate(scenario, &runner, options);
  return runner.finish(std::move(full));
}

std::string compare_protocol_name(CompareProtocol p) {
  return p == CompareProtocol::voltage_driven ? "voltage-driven" : "profile-driven";
}

}  // namespace ddmr
