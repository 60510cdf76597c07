// Internal: the battery on the closed forms' path (docs/exact.md, "The battery beside the closed
// form"). While the driver does not clamp at the pack's terminal voltage, the drive does not depend
// on the battery: the closed form gives the bus power P(tau) of each interval exactly, and the pack
// is integrated beside it, over that power, by an error-controlled Dormand-Prince 5(4) stepper
// (Boost.Odeint), not inside the drive's equations:
//
//   V_t I = P  (battery_operating_point),   s' = -I_chem / Q,   v_k' = (I - v_k / R_k) / C_k
//   and the pack's ledger: int OCV I_chem, int R0 I^2, int sum v_k^2 / R_k, int (1 - eta_c) OCV |I|
//   on charge, int V_t I, int I, int (regenerated power the pack cannot take)
//
// The caller stops the closed form where the pack would change the drive: a controller output or
// a requested voltage reaching the terminal voltage (the clamp), the cutoff, an empty pack, a
// power beyond the pack's maximum (`advance` returns the reason).
//
// (battery model, bus power of an interval) => (the pack's state and ledger, its lowest voltage)
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include <boost/numeric/odeint.hpp>

#include "ddmr/model/battery.hpp"
#include "ddmr/sim/drive_terms.hpp"
#include "ddmr/sim/run.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr::exact_detail {

class PackBeside {
 public:
  /// Why `advance` stopped short.
  enum class Stop { none, clamp, cutoff, empty, beyond_power };

  explicit PackBeside(const BatteryModel& m) : m_(m) {
    const BatteryState b = initial_battery_state(m);
    x_[kSoc] = b.soc;
    for (std::size_t k = 0; k < kMaxRcPairs; ++k) x_[kV + k] = b.v[k];
  }

  /// Starts an interval at tau = 0.
  void begin_interval() { tau_ = 0.0; }

  /// Integrates the pack from the interval's current tau to `to`, with the bus power P(tau) (W,
  /// the bus's: with the electronics; without regeneration its positive part). `limit` is the
  /// largest |voltage| the driver is asked for on the interval: the terminal voltage must stay
  /// above it. Stop::none, or the reason and the time `at` (from the interval's start).
  template <class BusPower>
  Stop advance(double to, BusPower&& P, double limit, double& at) {
    namespace oi = boost::numeric::odeint;
    if (!(to > tau_)) return check(P(tau_), tau_, limit, at);
    auto rhs = [&](const State& x, State& dx, double tau) { rates(x, P(tau), dx); };
    auto stepper = oi::make_controlled(kAtol, kRtol, oi::runge_kutta_dopri5<State>());
    double tau = tau_;
    if (!(dt_ > 0.0)) dt_ = to - tau;
    while (tau < to) {
      double dt = std::min(dt_, to - tau);
      const bool last = dt >= to - tau;
      State x = x_;
      double t = tau;
      const oi::controlled_step_result res = stepper.try_step(rhs, x, t, dt);
      if (res == oi::fail) {
        dt_ = dt;  // the smaller step the stepper proposes
        if (!(dt_ > 1e-14 * (1.0 + to))) return Stop::beyond_power;  // no step succeeds
        continue;
      }
      x_ = x;
      tau = last ? to : t;
      dt_ = dt;  // the next step it proposes
      const Stop s = check(P(tau), tau, limit, at);
      if (s != Stop::none) {
        tau_ = tau;
        return s;
      }
    }
    tau_ = to;
    return Stop::none;
  }

  /// `advance` from the interval starting at run time ta, once the pack has not stopped the closed
  /// form before: false if it stops it (now or earlier; `decline` then says why and when).
  template <class BusPower>
  bool to(double ta, double tau, BusPower&& P, double limit) {
    if (stop_ != Stop::none) return false;
    double at = 0.0;
    stop_ = advance(tau, P, limit, at);
    stop_t_ = ta + at;
    return stop_ == Stop::none;
  }

  /// Why the pack stopped the closed form, named by the battery's keys (empty if it did not).
  SolverDecline decline(const Scenario& s, const DriveModel& c) const {
    const double t = stop_t_;
    switch (stop_) {
      case Stop::none:
        return {};
      case Stop::clamp:
        return run_decline("the pack's terminal voltage limits a motor's voltage at t = {:g} s "
                           "(the coupled clamp mode is not in the closed form yet)",
                           {t}, s, c, {"battery"});
      case Stop::cutoff:
        return run_decline("the pack reaches its cutoff voltage at t = {:g} s (the cut supply is "
                           "not in the closed form yet)",
                           {t}, s, c, {"battery"});
      case Stop::empty:
        return run_decline("the pack is empty at t = {:g} s (the cut supply is not in the closed "
                           "form yet)",
                           {t}, s, c, {"battery"});
      case Stop::beyond_power:
        break;
    }
    return run_decline("the bus asks more than the pack's maximum power at t = {:g} s", {t}, s, c,
                       {"battery"});
  }

  /// The terminal voltage and current at the last point (after `advance`), for the rows.
  double terminal_V() const { return last_.terminal_V; }
  double current_A() const { return last_.current_A; }
  double soc() const { return x_[kSoc]; }
  /// The lowest terminal voltage at the steps and rows, V.
  double min_voltage_V() const { return min_V_; }
  /// The lowest terminal voltage of the current interval so far, V.
  double interval_min_V() const { return interval_min_V_; }
  void reset_interval_min() { interval_min_V_ = std::numeric_limits<double>::infinity(); }

  /// The pack's report at the end of the run (its energy chain and its own balance).
  BatteryReport report(double initial_soc) const {
    BatteryReport b;
    b.initial_soc = initial_soc;
    b.soc_final = x_[kSoc];
    b.charge_Ah = x_[kCharge] / 3600.0;
    b.chemical_energy_J = x_[kChemical];
    b.terminal_energy_J = x_[kTerminal];
    b.r0_loss_J = x_[kR0];
    b.rc_loss_J = x_[kRc];
    b.coulombic_loss_J = x_[kCoulombic];
    b.rc_stored_J = rc_stored_energy(m_, state());
    b.loss_J = b.r0_loss_J + b.rc_loss_J + b.coulombic_loss_J;
    b.charge_limited_J = x_[kBrake];
    b.min_voltage_V = min_V_;
    b.balance_residual_J = b.chemical_energy_J - (b.terminal_energy_J + b.loss_J + b.rc_stored_J);
    return b;
  }

  bool finite() const {
    for (double v : x_) {
      if (!std::isfinite(v)) return false;
    }
    return true;
  }

 private:
  // the state: s, the RC voltages, then the ledger's integrals
  static constexpr std::size_t kSoc = 0, kV = 1, kChemical = kV + kMaxRcPairs,
                               kR0 = kChemical + 1, kRc = kR0 + 1, kCoulombic = kRc + 1,
                               kTerminal = kCoulombic + 1, kCharge = kTerminal + 1,
                               kBrake = kCharge + 1, kSize = kBrake + 1;
  using State = std::array<double, kSize>;
  // the stepper's tolerances: the pack's ledger to about 1e-10 of itself, far below the ODE
  // path's default rtol of 1e-8 (its states are smooth between the closed form's events)
  static constexpr double kRtol = 1e-10, kAtol = 1e-12;

  BatteryState state() const { return state_of(x_); }
  static BatteryState state_of(const State& x) {
    BatteryState b;
    b.soc = x[kSoc];
    for (std::size_t k = 0; k < kMaxRcPairs; ++k) b.v[k] = x[kV + k];
    return b;
  }
  void rates(const State& x, double P, State& dx) const {
    const BatteryState b = state_of(x);
    const BatteryOperatingPoint op = battery_operating_point(m_, b, P);
    const BatteryRates r = battery_rates(m_, b, op.current_A);
    dx[kSoc] = r.soc_rate;
    for (std::size_t k = 0; k < kMaxRcPairs; ++k) dx[kV + k] = r.v_rate[k];
    dx[kChemical] = r.chemical_W;
    dx[kR0] = r.r0_loss_W;
    dx[kRc] = r.rc_loss_W;
    dx[kCoulombic] = r.coulombic_loss_W;
    dx[kTerminal] = op.terminal_V * op.current_A;
    dx[kCharge] = op.current_A;
    dx[kBrake] = op.brake_power_W;
  }
  /// The operating point at the current state with power P at tau: the lowest voltages, and
  /// whether the pack still supplies the drive unchanged.
  Stop check(double P, double tau, double limit, double& at) {
    last_ = battery_operating_point(m_, state(), P);
    at = tau;
    if (last_.status == BatteryDelivery::beyond_max_power) return Stop::beyond_power;
    min_V_ = std::min(min_V_, last_.terminal_V);
    interval_min_V_ = std::min(interval_min_V_, last_.terminal_V);
    if (x_[kSoc] <= 0.0) return Stop::empty;
    if (m_.cutoff_V > 0.0 && last_.terminal_V <= m_.cutoff_V) return Stop::cutoff;
    if (!(limit < last_.terminal_V)) return Stop::clamp;
    return Stop::none;
  }

  BatteryModel m_;
  State x_{};
  Stop stop_ = Stop::none;  // where `to` stopped the closed form, and when (run time, s)
  double stop_t_ = 0.0;
  double tau_ = 0.0;
  double dt_ = 0.0;  // the stepper's proposed step, carried across intervals
  BatteryOperatingPoint last_{};
  double min_V_ = std::numeric_limits<double>::infinity();
  double interval_min_V_ = std::numeric_limits<double>::infinity();
};

}  // namespace ddmr::exact_detail
