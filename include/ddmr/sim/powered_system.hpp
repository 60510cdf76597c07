// A drive powered by a battery (docs/models.md, "Battery", "The power train"): the inner system
// (the open-loop drive or the speed-controlled drive) asks for motor voltages; the driver applies
// at most the battery's terminal voltage; the bus power closes the loop V_t I = P exactly; the
// battery's state and its energy chain are integrated with the motion.
//
// (inner system, battery model, state, t) => (x', bus operating point, events, cutoff)
//
//   request     u_j (the input signal or the speed controller's output)
//   applied     V_j = clamp(u_j, -V_t, V_t)          (open circuit, V_j = K_e' w_j, once cut off)
//   bus         P = V_R i_R + V_L i_L + P_e,  without regeneration max(P, 0)
//   battery     V_t = OCV(s) - R0 I - sum v_k,  V_t I = P  (battery_operating_point)
//   loop        V_t is the root of G(V) = V - V_t(P(V)); without a clamp in force P does not
//               depend on V and one evaluation solves it; with one, G is increasing in V and a
//               bracketed Illinois iteration finds the root to 1e-13 V.
//
// Compiled as C++17 too (the Rosenbrock translation unit).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "ddmr/model/battery.hpp"
#include "ddmr/sim/drive_system.hpp"

namespace ddmr {

/// The battery's block of the state, after the inner system's states.
namespace bslot {
enum : std::size_t {
  soc,             ///< state of charge s
  v_first,         ///< RC pair voltages v_0 .. v_{kMaxRcPairs-1}, V
  chemical = v_first + kMaxRcPairs,  ///< int OCV I_chem dt, J
  r0_loss,         ///< int R0 I^2 dt, J
  rc_loss,         ///< int sum v_k^2 / R_k dt, J
  coulombic_loss,  ///< int (1 - eta_c) OCV |I| dt on charge, J
  terminal,        ///< int V_t I dt, J
  charge,          ///< int I dt, A*s
  charge_brake,    ///< int (regenerated power the battery cannot take) dt, J
  count
};
}  // namespace bslot

/// The bus at one instant.
struct BusPoint {
  double VR = 0.0, VL = 0.0;  ///< applied motor voltages, V
  double terminal_V = 0.0;    ///< V_t, V
  double current_A = 0.0;     ///< I, A (> 0 discharge)
  double brake_W = 0.0;       ///< regenerated power the battery cannot take, W
  bool clamped = false;       ///< a motor voltage is held at +-V_t
};

/// The inner system with a battery; N is the inner state's size.
template <class Inner, std::size_t N>
class PoweredSystem {
 public:
  static constexpr std::size_t kOffset = N;
  static constexpr std::size_t kSize = N + bslot::count;
  using State = std::array<double, kSize>;

  PoweredSystem(const Inner& inner, const BatteryModel& battery, bool stop_at_cutoff)
      : inner_(inner), bm_(battery), stop_at_cutoff_(stop_at_cutoff) {}

  const Inner& inner() const { return inner_; }
  const DriveModel& model() const { return inner_.model(); }
  const BatteryModel& battery() const { return bm_; }
  bool has_inductance() const { return model().has_inductance(); }
  void set_segment(double ta, double tb) { inner_.set_segment(ta, tb); }
  /// A sampled follower's hold at a segment's start (control.hpp), when the inner system has one.
  template <class S, class I = Inner>
  auto hold(const S& x, double t) -> decltype(std::declval<I&>().hold(x, t)) {
    inner_.hold(x, t);
  }

  /// The battery's initial state into x.
  template <class S>
  void set_initial_state(S& x) {
    inner_.set_initial_state(x);
    const BatteryState b = initial_battery_state(bm_);
    x[N + bslot::soc] = b.soc;
    for (std::size_t k = 0; k < kMaxRcPairs; ++k) x[N + bslot::v_first + k] = b.v[k];
  }

  template <class S>
  BatteryState battery_state(const S& x) const {
    BatteryState b;
    b.soc = x[N + bslot::soc];
    for (std::size_t k = 0; k < kMaxRcPairs; ++k) b.v[k] = x[N + bslot::v_first + k];
    return b;
  }

  /// The bus operating point at x, t: applied voltages, terminal voltage, current.
  template <class S>
  BusPoint bus(const S& x, double t) const {
    BusPoint p;
    const DriveModel& c = model();
    if (cut_) {  // the supply is cut: the driver is open, no current is driven
      p.VR = c.Ke * x[slot::omega_right];
      p.VL = c.Ke * x[slot::omega_left];
      return p;
    }
    double uR = 0.0, uL = 0.0;
    inner_.requested_voltages(x, t, uR, uL);
    const BatteryState b = battery_state(x);
    // the operating point with the motor voltages clamped at `limit`; false: beyond the
    // battery's maximum power
    auto at = [&](double limit, BusPoint& q) {
      q.VR = std::clamp(uR, -limit, limit);
      q.VL = std::clamp(uL, -limit, limit);
      const Electrical e = inner_.electrical_with(x, q.VR, q.VL);
      double P = e.power_right() + e.power_left() + c.electronics;
      if (!c.regeneration) P = std::max(P, 0.0);
      const BatteryOperatingPoint op = battery_operating_point(bm_, b, P);
      q.terminal_V = op.terminal_V;
      q.current_A = op.current_A;
      q.brake_W = op.brake_power_W;
      return op.status != BatteryDelivery::beyond_max_power;
    };
    const double top = std::max(std::abs(uR), std::abs(uL));
    // no clamp in force: the bus power does not depend on the terminal voltage
    if (at(top, p) && p.terminal_V >= top) return p;
    // a clamp holds: G(V) = V - V_t(P(V)) is increasing in V, G(0) < 0 < G(top)
    auto G = [&](double V, BusPoint& q) {
      return at(V, q) ? V - q.terminal_V : std::numeric_limits<double>::infinity();
    };
    double a = 0.0, b_hi = top;
    BusPoint qa, qb;
    double ga = G(a, qa), gb = G(b_hi, qb);
    if (!(ga < 0.0)) {  // the battery cannot carry even the electronics: no operating point
      p = qa;
      p.terminal_V = 0.0;
      p.clamped = true;
      return p;
    }
    int side = 0;
    for (int it = 0; it < 200 && b_hi - a > 1e-13 * (1.0 + top); ++it) {
      double m = std::isfinite(gb) ? (a * gb - b_hi * ga) / (gb - ga) : 0.5 * (a + b_hi);
      if (!(m > a && m < b_hi)) m = 0.5 * (a + b_hi);
      BusPoint qm;
      const double gm = G(m, qm);
      if (gm < 0.0) {
        a = m;
        ga = gm;
        qa = qm;
        if (side == -1) gb *= 0.5;
        side = -1;
      } else {
        b_hi = m;
        gb = gm;
        qb = qm;
        if (side == 1) ga *= 0.5;
        side = 1;
      }
    }
    p = qa;
    p.clamped = true;
    return p;
  }

  /// x' = f(x, t).
  template <class S, class D>
  void operator()(const S& x, D& dxdt, double t) const {
    const BusPoint p = bus(x, t);
    // the limit the controller meets: the terminal voltage, or, while the battery clamps the
    // motors, the clamp itself (the top motor's |V|: the bus point sits just below V_t there)
    const double limit =
        cut_ ? 0.0 : (p.clamped ? std::max(std::abs(p.VR), std::abs(p.VL)) : p.terminal_V);
    inner_.derivatives_applied(x, dxdt, t, p.VR, p.VL, limit);
    const BatteryState b = battery_state(x);
    const double I = cut_ ? 0.0 : p.current_A;
    const BatteryRates r = battery_rates(bm_, b, I);
    dxdt[N + bslot::soc] = r.soc_rate;
    for (std::size_t k = 0; k < kMaxRcPairs; ++k) dxdt[N + bslot::v_first + k] = r.v_rate[k];
    dxdt[N + bslot::chemical] = r.chemical_W;
    dxdt[N + bslot::r0_loss] = r.r0_loss_W;
    dxdt[N + bslot::rc_loss] = r.rc_loss_W;
    dxdt[N + bslot::coulombic_loss] = r.coulombic_loss_W;
    dxdt[N + bslot::terminal] = cut_ ? 0.0 : p.terminal_V * I;
    dxdt[N + bslot::charge] = I;
    dxdt[N + bslot::charge_brake] = cut_ ? 0.0 : p.brake_W;
  }

  /// Currents and applied voltages at x, t (for the rows).
  template <class S>
  Electrical electrical(const S& x, double t) const {
    const BusPoint p = bus(x, t);
    return inner_.electrical_with(x, p.VR, p.VL);
  }

  /// J and df/dt by central differences over every state a right-hand side depends on (the
  /// motion, the currents, the controller's integrals, the battery's state), as
  /// DriveSystem::fd_jacobian.
  template <class S, class M, class D>
  void jacobian(const S& x, M& J, double t, D& dfdt) const {
    State xp{}, fp{}, fm{};
    for (std::size_t i = 0; i < kSize; ++i) xp[i] = x[i];
    for (std::size_t i = 0; i < kSize; ++i)
      for (std::size_t j = 0; j < kSize; ++j) J(i, j) = 0.0;
    auto column = [&](std::size_t j) {
      const double h = 1e-7 * (1.0 + std::abs(xp[j]));
      const double keep = xp[j];
      xp[j] = keep + h;
      (*this)(xp, fp, t);
      xp[j] = keep - h;
      (*this)(xp, fm, t);
      xp[j] = keep;
      for (std::size_t i = 0; i < kSize; ++i) J(i, j) = (fp[i] - fm[i]) / (2.0 * h);
    };
    for (std::size_t j : {std::size_t(slot::omega_right), std::size_t(slot::omega_left),
                          std::size_t(slot::x), std::size_t(slot::y), std::size_t(slot::heading),
                          std::size_t(slot::current_right), std::size_t(slot::current_left)})
      column(j);
    for (std::size_t j = kStateSize; j < N; ++j) column(j);  // the controller's states
    column(N + bslot::soc);
    for (std::size_t k = 0; k < bm_.pairs; ++k) column(N + bslot::v_first + k);
    const double ht = 1e-7 * (1.0 + std::abs(t));
    (*this)(xp, fp, t + ht);
    (*this)(xp, fm, t - ht);
    for (std::size_t i = 0; i < kSize; ++i) dfdt[i] = (fp[i] - fm[i]) / (2.0 * ht);
  }

  // ---- events (integrator.hpp, the hybrid members): the inner drive's, the cutoff, empty

  std::size_t event_count() const { return inner_event_count() + 2; }
  template <class S>
  void event_values(const S& x, double t, double* g) const {
    const BusPoint p = bus(x, t);
    const std::size_t n = inner_event_count();
    if (n > 0) inner_.event_values_with(x, p.VR, p.VL, g);
    // cutoff: V_t above the cutoff voltage; empty: s above 0 (inactive once cut)
    g[n] = cut_ || !(bm_.cutoff_V > 0.0) ? 1.0 : p.terminal_V - bm_.cutoff_V;
    g[n + 1] = cut_ ? 1.0 : x[N + bslot::soc];
  }
  template <class S>
  void begin_mode(S& x, double t, const bool* fired) {
    const std::size_t n = inner_event_count();
    if (fired != nullptr && !cut_ && (fired[n] || fired[n + 1])) {
      cut_ = true;
      emptied_ = !fired[n];  // the cutoff voltage wins when both fire together
      cutoff_time_ = t;
      inner_.set_electronics_on(false);
      finished_ = stop_at_cutoff_;
    }
    const BusPoint p = bus(x, t);
    inner_.begin_mode_with(x, p.VR, p.VL, fired);
  }
  /// True once the run should end (the cutoff with simulation.stop_at_cutoff).
  bool finished() const { return finished_; }
  bool cut_off() const { return cut_; }
  /// True if the supply was cut because the state of charge reached 0 (not the cutoff voltage).
  bool emptied() const { return emptied_; }
  double cutoff_time() const { return cutoff_time_; }

  // ---- the ledger (forwarded)
  template <class S>
  double balance_residual(const S& x) const { return inner_.balance_residual(x); }
  template <class S>
  double kinetic_energy(const S& x) const { return inner_.kinetic_energy(x); }
  template <class S>
  double magnetic_energy(const S& x) const { return inner_.magnetic_energy(x); }
  double speed(double wR, double wL) const { return inner_.speed(wR, wL); }
  double yaw_rate(double wR, double wL) const { return inner_.yaw_rate(wR, wL); }

 private:
  std::size_t inner_event_count() const { return inner_.event_count(); }

  Inner inner_;
  BatteryModel bm_;
  bool stop_at_cutoff_ = false;
  bool cut_ = false;
  bool finished_ = false;
  bool emptied_ = false;
  double cutoff_time_ = -1.0;
};

}  // namespace ddmr
