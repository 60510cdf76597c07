#include "ddmr/sim/compare.hpp"
#include "ddmr/sim/validate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "ddmr/model/battery.hpp"

namespace ddmr {
namespace {

/// Integrates one velocity-driven model along the rows: trapezoid rule on R i^2 + K_e' w i and on
/// max(P, 0), plus the magnetic term L (i^2 - i0^2) / 2.
class ModelAccumulator {
 public:
  ModelAccumulator(EnergyModel model, const DriveModel& c, const std::optional<BatteryModel>& pack)
      : model_(model), c_(c), pack_(pack) {
    if (pack_) cell_ = initial_battery_state(*pack_);
  }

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
    if (pack_) add_pack_node(t, p);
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
    if (pack_) {
      PackEnergy e;
      e.chemical_J = chemical_energy_between(*pack_, pack_->initial_soc, cell_.soc);
      e.loss_J = pack_loss_;
      e.soc_final = cell_.soc;
      e.min_voltage_V = min_voltage_;
      e.cutoff_time_s = cutoff_time_;
      m.pack = e;
    }
    return m;
  }

 private:
  /// The bus power of motor power p: with the electronics, and without regeneration its
  /// negative part burnt in the brake resistor (docs/models.md, "Driver").
  double bus_power(double p) const {
    const double bus = p + c_.electronics;
    return c_.regeneration ? bus : std::max(bus, 0.0);
  }

  /// The pack from the last node to t: its ODE (s' = -I_chem / Q, v_k' = (I - v_k / R_k) / C_k
  /// with V_t I = P) by the classical Runge-Kutta method, the bus power linear between the nodes
  /// as the energy quadrature takes it. The nodes are at most an output interval apart (1 ms by
  /// default), far below the pack's time constants (RC pairs of seconds, the OCV over hours).
  void add_pack_node(double t, double p) {
    const BatteryModel& m = *pack_;
    const double P1 = bus_power(p);
    if (started_pack_ && !(t > t_prev_)) return;  // a node at the same time adds nothing
    if (started_pack_) {
      const double P0 = bus_power(p_prev_), h = t - t_prev_;
      using State = std::array<double, 1 + kMaxRcPairs>;
      auto rates = [&](const State& x, double tau) {
        BatteryState b;
        b.soc = x[0];
        for (std::size_t k = 0; k < m.pairs; ++k) b.v[k] = x[1 + k];
        const double P = P0 + (P1 - P0) * tau / h;
        const BatteryRates r = battery_rates(m, b, battery_operating_point(m, b, P).current_A);
        State dx{};
        dx[0] = r.soc_rate;
        for (std::size_t k = 0; k < m.pairs; ++k) dx[1 + k] = r.v_rate[k];
        return dx;
      };
      State x{};
      x[0] = cell_.soc;
      for (std::size_t k = 0; k < m.pairs; ++k) x[1 + k] = cell_.v[k];
      auto axpy = [](const State& a, double f, const State& d) {
        State o = a;
        for (std::size_t k = 0; k < o.size(); ++k) o[k] += f * d[k];
        return o;
      };
      const State k1 = rates(x, 0.0), k2 = rates(axpy(x, 0.5 * h, k1), 0.5 * h),
                  k3 = rates(axpy(x, 0.5 * h, k2), 0.5 * h), k4 = rates(axpy(x, h, k3), h);
      for (std::size_t k = 0; k < x.size(); ++k)
        x[k] += h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
      cell_.soc = x[0];
      for (std::size_t k = 0; k < m.pairs; ++k) cell_.v[k] = x[1 + k];
    }
    const BatteryOperatingPoint op = battery_operating_point(m, cell_, P1);
    const BatteryRates r = battery_rates(m, cell_, op.current_A);
    const double loss = r.r0_loss_W + r.rc_loss_W + r.coulombic_loss_W;
    if (started_pack_) pack_loss_ += 0.5 * (t - t_prev_) * (loss + loss_prev_);
    loss_prev_ = loss;
    min_voltage_ = started_pack_ ? std::min(min_voltage_, op.terminal_V) : op.terminal_V;
    if (!cutoff_time_ && below_cutoff(m, op.terminal_V, cell_.soc)) cutoff_time_ = t;
    started_pack_ = true;
  }

  EnergyModel model_;
  DriveModel c_;
  std::optional<BatteryModel> pack_;
  BatteryState cell_;
  bool started_pack_ = false;
  double pack_loss_ = 0.0, loss_prev_ = 0.0, min_voltage_ = 0.0;
  std::optional<double> cutoff_time_;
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
        pack_(s.battery ? std::optional<BatteryModel>(make_battery_model(*s.battery))
                        : std::nullopt),
        mixed_(EnergyModel::mixed, c_, pack_),
        motor_(EnergyModel::motor, c_, pack_),
        out_(out) {
    heading_ = s.initial.heading;
    if (s.motion) {
      // corners up to and including the end of the run (one that falls on the end still closes
      // the last interval with its left limit)
      const double t_end = s.simulation.duration;
      append_motion_breakpoints(s.motion->profile, 2.0 * t_end + 1.0, corners_);
      std::erase_if(corners_, [t_end](double t) { return t > t_end; });
      std::sort(corners_.begin(), corners_.end());
      // a corner twice (a triangular trapezoid, a sequence without rest) is one node
      corners_.erase(std::unique(corners_.begin(), corners_.end()), corners_.end());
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
                               full.peak.current_A, acc_end_ ? acc_full_ : e.net_J, std::nullopt};
    if (full.battery) {
      const BatteryReport& b = *full.battery;
      r.full_model.pack = PackEnergy{b.chemical_energy_J, b.loss_J, b.soc_final, b.min_voltage_V,
                                     b.cutoff_time_s};
    }
    r.max_mixed_power_error_relative = max_full_power_ > 0.0 ? max_power_diff_ / max_full_power_ : 0.0;
    r.full_quadrature_error_J = full_quadrature_ - e.net_J;
    r.full_at_rest_J = at_rest_;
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
    // the reference at rest (profile-driven) at both ends of the interval: the mixed and motor
    // models see no motion there; what the full model spends is its controller settling and
    // holding a current against static friction
    const bool rest = scenario_.motion && w.w_right == 0.0 && w.w_left == 0.0 && w.a_right == 0.0 &&
                      w.a_left == 0.0;
    if (rows_ > 0 && rest && last_at_rest_)
      at_rest_ += 0.5 * (s.time_s - last_row_time_) * (s.power_W + last_full_power_);
    last_at_rest_ = rest;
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
  std::optional<BatteryModel> pack_;
  ModelAccumulator mixed_, motor_;
  CompareSink* out_;
  std::vector<double> corners_;
  std::size_t next_corner_ = 0;
  double heading_ = 0.0, yaw_prev_ = 0.0;  ///< the reference heading at the last node, rad
  double last_time_ = -1.0, last_row_time_ = 0.0, last_full_power_ = 0.0, full_quadrature_ = 0.0;
  double max_power_diff_ = 0.0, max_full_power_ = 0.0, peak_accel_ = 0.0;
  double at_rest_ = 0.0;       ///< the full model's energy while it and the reference are at rest
  bool last_at_rest_ = false;
  bool acc_end_ = false;
  double acc_end_time_ = 0.0, acc_full_ = 0.0, acc_mixed_ = 0.0, acc_motor_ = 0.0;
  std::uint64_t rows_ = 0;
};

}  // namespace

CompareResult compare_models(const Scenario& scenario, CompareSink* sink,
                             const RunOptions& options) {
  CompareRunner runner(scenario, sink);
  SimulationResult full = simulate(scenario, &runner, options);
  return runner.finish(std::move(full));
}

std::string compare_protocol_name(CompareProtocol p) {
  return p == CompareProtocol::voltage_driven ? "voltage-driven" : "profile-driven";
}

}  // namespace ddmr
