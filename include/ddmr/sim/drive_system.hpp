// The equations of motion of the robot and its two DC motors, as an ODE system x' = f(x, t) with its
// Jacobian, plus the energy quadratures (docs/models.md sections 2 to 5).
//
//   DC motor (paper Eq. 1, 2):   L di_j/dt = V_j - R i_j - K_e' w_j     (L = 0: i_j algebraic)
//                                tau_j     = K_t' i_j - B_m' w_j
//   planar (Dhaouadi & Hatab):   (M + J_d 1) w' + C(w) w = tau,
//                                C = [[0, k phi'], [-k phi', 0]],  phi' = r (w_R - w_L) / (2b)
//   per wheel (paper Fig. 2):    (J_d + m_s r^2) w_j' = tau_j
//   kinematics:                  v = r (w_R + w_L)/2,  x' = v cos phi,  y' = v sin phi
//   power and energy (Eq. 3, 4): P_j = V_j i_j,  E = int (P_R + P_L) dt
//
// The quadrature states integrate, along with the motion, the net energy of each motor, the energy
// drawn from the source (bus and per motor), and one state per dissipated term of the power-term
// ledger (model/power_terms.hpp: copper, viscous friction, conversion mismatch today). The motor
// and body laws are those of model/drive_model.hpp.
//
// (DriveModel, input signals, state x, t) => (x', df/dx, df/dt, electrical quantities, energies)
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>
#include <utility>

#include "ddmr/model/drive_model.hpp"
#include "ddmr/model/power_terms.hpp"
#include "ddmr/inputs/signal.hpp"
#include "ddmr/sim/drive_modes.hpp"

namespace ddmr {

/// Names of the state vector's entries. Currents are states only when L > 0 (otherwise they stay 0
/// and the algebraic current is used).
namespace slot {
enum : std::size_t {
  omega_right,       ///< w_R, right wheel angular speed, rad/s
  omega_left,        ///< w_L, left wheel angular speed, rad/s
  x,                 ///< axle midpoint x, m
  y,                 ///< axle midpoint y, m
  heading,           ///< phi, rad
  current_right,     ///< i_R, A (state when L > 0)
  current_left,      ///< i_L, A (state when L > 0)
  energy_right,      ///< int P_R dt, J
  energy_left,       ///< int P_L dt, J
  drawn_bus,         ///< int max(P_R + P_L, 0) dt, J
  drawn_right,       ///< int max(P_R, 0) dt, J
  drawn_left,        ///< int max(P_L, 0) dt, J
  limited_time,      ///< time either driver held its current at the limit, s
  distance,          ///< path length of the axle midpoint, int |v| dt, m
  first_dissipated,  ///< int p_k dt of kDissipatedTerms[k] at first_dissipated + k, J
  count = first_dissipated + kDissipatedTermCount
};
/// The quadrature state of a dissipated ledger term, by its id.
constexpr std::size_t of_term(std::string_view id) { return first_dissipated + dissipated_index(id); }
inline constexpr std::size_t copper_loss = of_term("copper");             ///< int R i^2 dt, J
inline constexpr std::size_t friction_loss = of_term("friction");         ///< int B_m' w^2 dt, J
inline constexpr std::size_t conversion_mismatch = of_term("mismatch");   ///< int (K_e' - K_t') i w dt, J
}  // namespace slot

/// Calls f(std::integral_constant<std::size_t, k>) for each dissipated term k, unrolled, so each
/// term's functions are called directly (C++17: this header is also compiled as C++17).
template <class F, std::size_t... K>
inline void for_each_dissipated_impl(F&& f, std::index_sequence<K...>) {
  (f(std::integral_constant<std::size_t, K>{}), ...);
}
template <class F>
inline void for_each_dissipated(F&& f) {
  for_each_dissipated_impl(f, std::make_index_sequence<kDissipatedTermCount>{});
}

/// Number of entries of the state vector.
inline constexpr std::size_t kStateSize = slot::count;
/// The state vector in its fixed-size form.
using StateArray = std::array<double, kStateSize>;

/// Instantaneous electrical quantities of both motors at one time.
struct Electrical {
  double voltage_right = 0.0, voltage_left = 0.0;  ///< V
  double current_right = 0.0, current_left = 0.0;  ///< A
  double power_right() const { return voltage_right * current_right; }  ///< W
  double power_left() const { return voltage_left * current_left; }     ///< W
};

/// The ODE system of one robot. Holds the constant model and the affine input pieces of the
/// current interval between breakpoints; the state lives outside (in the integrator).
class DriveSystem {
 public:
  DriveSystem(const DriveModel& c, const Signal& right, const Signal& left)
      : c_(c), right_(right), left_(left), hybrid_(c.is_hybrid()),
        fd_jacobian_(c.is_hybrid() || !c.regeneration) {
    set_segment(0.0, 0.0);
  }

  /// True if the power train has modes (docs/models.md, "Events"): the integrator then locates
  /// the events and asks for the next mode.
  bool hybrid() const { return hybrid_; }
  /// The mode in force (stick and slip, gear direction, current limit of each wheel).
  const DriveMode& mode() const { return mode_; }

  /// The electronics load drawn now, W.
  double electronics_power() const { return electronics_W_; }
  /// Switches the electronics load off (the supply is cut) or back on.
  void set_electronics_on(bool on) { electronics_W_ = on ? c_.electronics : 0.0; }

  /// The requested motor voltages at time t (the input signals), V.
  template <class S>
  void requested_voltages(const S&, double t, double& VR, double& VL) const {
    VR = piece_right_.at(t);
    VL = piece_left_.at(t);
  }
  /// x' with the motor voltages the driver applies (V), for a supply that limits them.
  template <class S, class D>
  void derivatives_applied(const S& x, D& dxdt, double, double VR, double VL, double) const {
    derivatives(x, dxdt, VR, VL);
  }

  /// Number of event functions (0 for a drive without modes).
  std::size_t event_count() const { return hybrid_ ? kDriveEventCount : 0; }

  /// The event functions of the mode at state x, time t, with the requested voltages VR, VL.
  template <class S>
  void event_values_with(const S& x, double VR, double VL, double* g) const {
    const DriveInputs in = inputs_of(x, VR, VL);
    drive_event_values(c_, mode_, in, evaluate_drive(c_, mode_, in), g);
  }
  template <class S>
  void event_values(const S& x, double t, double* g) const {
    event_values_with(x, piece_right_.at(t), piece_left_.at(t), g);
  }

  /// Chooses the mode at x (requested voltages VR, VL) after the events `fired` (null: a start or
  /// an input corner), setting the state exactly where the mode says (a wheel at rest, a current
  /// at the limit).
  template <class S>
  void begin_mode_with(S& x, double VR, double VL, const bool* fired) {
    if (!hybrid_) return;
    DriveInputs in = inputs_of(x, VR, VL);
    mode_ = select_mode(c_, mode_, in, fired);
    x[slot::omega_right] = in.w[0];
    x[slot::omega_left] = in.w[1];
    if (has_inductance()) {
      x[slot::current_right] = in.i[0];
      x[slot::current_left] = in.i[1];
    }
  }
  template <class S>
  void begin_mode(S& x, double t, const bool* fired) {
    begin_mode_with(x, piece_right_.at(t), piece_left_.at(t), fired);
  }

  /// The drive model the system was built with.
  const DriveModel& constants() const { return c_; }
  /// The same (the preferred name).
  const DriveModel& model() const { return c_; }
  bool has_inductance() const { return c_.L > 0.0; }

  /// Freezes the input pieces that hold on (t_begin, t_end); call at every breakpoint.
  void set_segment(double t_begin, double t_end) {
    const double te = t_end > t_begin ? t_end : t_begin + 1.0;
    piece_right_ = signal_piece(right_, t_begin, te);
    piece_left_ = signal_piece(left_, t_begin, te);
  }

  /// Currents and voltages at time t in the current segment.
  template <class S>
  Electrical electrical(const S& x, double t) const {
    return electrical_with(x, piece_right_.at(t), piece_left_.at(t));
  }

  /// Currents for the given motor voltages (V): the current states, or i = (V - K_e' w) / R.
  template <class S>
  Electrical electrical_with(const S& x, double VR, double VL) const {
    if (hybrid_) {
      const DriveInputs in = inputs_of(x, VR, VL);
      Electrical e;
      const WheelDrive dR = wheel_drive(c_, mode_.wheel[0], VR, in.w[0], in.i[0]);
      const WheelDrive dL = wheel_drive(c_, mode_.wheel[1], VL, in.w[1], in.i[1]);
      e.voltage_right = dR.V;
      e.voltage_left = dL.V;
      e.current_right = dR.i;
      e.current_left = dL.i;
      return e;
    }
    Electrical e;
    e.voltage_right = VR;
    e.voltage_left = VL;
    if (has_inductance()) {
      e.current_right = x[slot::current_right];
      e.current_left = x[slot::current_left];
    } else {
      // i = (V - K_e' w) / R (paper Eq. 2)
      e.current_right = motor_current(c_, VR, x[slot::omega_right]);
      e.current_left = motor_current(c_, VL, x[slot::omega_left]);
    }
    return e;
  }

  /// Wheel accelerations from wheel speeds and currents, rad/s^2.
  void wheel_accelerations(double wR, double wL, double iR, double iL, double& aR,
                           double& aL) const {
    // tau_j = K_t' i_j - B_m' w_j, then the body law
    body_accelerations(c_, wR, wL, motor_torque(c_, iR, wR), motor_torque(c_, iL, wL), aR, aL);
  }

  /// x' = f(x, t) (Boost.Odeint system signature).
  template <class S, class D>
  void operator()(const S& x, D& dxdt, double t) const {
    derivatives(x, dxdt, piece_right_.at(t), piece_left_.at(t));
  }

  /// x' for the drive slots of x with the motor voltages given (V): the motion, the currents and
  /// the energy quadratures. Used by the speed controller, which sets the voltages itself.
  template <class S, class D>
  void derivatives(const S& x, D& dxdt, double VR, double VL) const {
    if (hybrid_) {
      hybrid_derivatives(x, dxdt, VR, VL);
      return;
    }
    const double wR = x[slot::omega_right], wL = x[slot::omega_left];
    const Electrical e = electrical_with(x, VR, VL);
    const double iR = e.current_right, iL = e.current_left;
    double aR = 0.0, aL = 0.0;
    wheel_accelerations(wR, wL, iR, iL, aR, aL);
    dxdt[slot::omega_right] = aR;
    dxdt[slot::omega_left] = aL;
    // v = r (w_R + w_L)/2, phi' = r (w_R - w_L)/(2b)
    const double v = body_speed(c_, wR, wL);
    const double phi = x[slot::heading];
    dxdt[slot::x] = v * std::cos(phi);
    dxdt[slot::y] = v * std::sin(phi);
    dxdt[slot::heading] = body_yaw_rate(c_, wR, wL);
    if (has_inductance()) {
      // L di/dt = V - R i - K_e' w
      dxdt[slot::current_right] = motor_current_rate(c_, VR, iR, wR);
      dxdt[slot::current_left] = motor_current_rate(c_, VL, iL, wL);
    } else {
      dxdt[slot::current_right] = 0.0;
      dxdt[slot::current_left] = 0.0;
    }
    // P_j = V_j i_j and the losses
    const double PR = VR * iR, PL = VL * iL;
    dxdt[slot::energy_right] = PR;
    dxdt[slot::energy_left] = PL;
    dxdt[slot::drawn_bus] = std::max(PR + PL, 0.0);
    dxdt[slot::drawn_right] = std::max(PR, 0.0);
    dxdt[slot::drawn_left] = std::max(PL, 0.0);
    dxdt[slot::limited_time] = 0.0;
    dxdt[slot::distance] = std::abs(v);
    // p_k of each dissipated ledger term
    const DriveInstant s{wR, wL, iR, iL, VR, VL, electronics_W_};
    for_each_dissipated([&](auto k) {
      dxdt[slot::first_dissipated + k] = kDissipatedTerms[k].power(c_, s);
    });
  }

  /// x' in the mode in force (docs/models.md, "The power train"): the same outputs as
  /// derivatives, from the modes' laws (drive_modes.hpp).
  template <class S, class D>
  void hybrid_derivatives(const S& x, D& dxdt, double VR, double VL) const {
    const DriveInputs in = inputs_of(x, VR, VL);
    const DriveEval e = evaluate_drive(c_, mode_, in);
    const double wR = in.w[0], wL = in.w[1];
    dxdt[slot::omega_right] = e.a[0];
    dxdt[slot::omega_left] = e.a[1];
    const double v = body_speed(c_, wR, wL);
    const double phi = x[slot::heading];
    dxdt[slot::x] = v * std::cos(phi);
    dxdt[slot::y] = v * std::sin(phi);
    dxdt[slot::heading] = body_yaw_rate(c_, wR, wL);
    dxdt[slot::current_right] = has_inductance() ? e.d[0].didt : 0.0;
    dxdt[slot::current_left] = has_inductance() ? e.d[1].didt : 0.0;
    const double iR = e.d[0].i, iL = e.d[1].i;
    const double PR = e.d[0].V * iR, PL = e.d[1].V * iL;
    dxdt[slot::energy_right] = PR;
    dxdt[slot::energy_left] = PL;
    dxdt[slot::drawn_bus] = std::max(PR + PL, 0.0);
    dxdt[slot::drawn_right] = std::max(PR, 0.0);
    dxdt[slot::drawn_left] = std::max(PL, 0.0);
    dxdt[slot::limited_time] = mode_.wheel[0].clip != 0 || mode_.wheel[1].clip != 0 ? 1.0 : 0.0;
    dxdt[slot::distance] = std::abs(v);
    const DriveInstant s{wR, wL, iR, iL, e.d[0].V, e.d[1].V, electronics_W_};
    for_each_dissipated([&](auto k) {
      dxdt[slot::first_dissipated + k] = kDissipatedTerms[k].power(c_, s);
    });
  }

  /// J = df/dx and dfdt = df/dt (Boost.Odeint Jacobian signature, for the Rosenbrock stepper).
  template <class S, class M, class D>
  void jacobian(const S& x, M& J, double t, D& dfdt) const {
    constexpr std::size_t n = kStateSize;
    if (fd_jacobian_) {
      fd_jacobian(x, J, t, dfdt);
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      dfdt[i] = 0.0;
      for (std::size_t j = 0; j < n; ++j) J(i, j) = 0.0;
    }
    const double wR = x[slot::omega_right], wL = x[slot::omega_left];
    const Electrical e = electrical(x, t);
    const double sR = piece_right_.slope, sL = piece_left_.slope;
    const bool ind = has_inductance();

    // Partial derivatives of the currents: d i_j / d w_j, d i_j / d i_j, d i_j / dt.
    const double di_dw = ind ? 0.0 : -c_.Ke / c_.R;
    const double di_di = ind ? 1.0 : 0.0;
    const double diR_dt = ind ? 0.0 : sR / c_.R;
    const double diL_dt = ind ? 0.0 : sL / c_.R;
    const std::size_t ciR = slot::current_right, ciL = slot::current_left;

    // Torques: d tau_j / d w_j, d tau_j / d i_j, d tau_j / dt.
    // (the motor law's partials: tau = K_t' i - B_m' w)
    const double tau_i = motor_torque_di(c_);
    const double dtau_dw = tau_i * di_dw + motor_torque_dw(c_);
    const double dtau_di = tau_i * di_di;
    const double dtauR_dt = tau_i * diR_dt, dtauL_dt = tau_i * diL_dt;

    wheel_rows(J, dfdt, wR, wL, dtau_dw, dtau_di, dtauR_dt, dtauL_dt);

    // Kinematics.
    const double phi = x[slot::heading], cphi = std::cos(phi), sphi = std::sin(phi);
    const double v = 0.5 * c_.r * (wR + wL);
    J(slot::x, slot::omega_right) = J(slot::x, slot::omega_left) = 0.5 * c_.r * cphi;
    J(slot::y, slot::omega_right) = J(slot::y, slot::omega_left) = 0.5 * c_.r * sphi;
    J(slot::x, slot::heading) = -v * sphi;
    J(slot::y, slot::heading) = v * cphi;
    J(slot::heading, slot::omega_right) = c_.q;
    J(slot::heading, slot::omega_left) = -c_.q;
    // path length: d|v|/dw_j = sign(v) r / 2
    const double sv = v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0;
    J(slot::distance, slot::omega_right) = J(slot::distance, slot::omega_left) = 0.5 * c_.r * sv;

    // Electrical states.
    if (ind) {
      J(ciR, ciR) = J(ciL, ciL) = -c_.R / c_.L;
      J(ciR, slot::omega_right) = J(ciL, slot::omega_left) = -c_.Ke / c_.L;
      dfdt[ciR] = sR / c_.L;
      dfdt[ciL] = sL / c_.L;
    }

    quadrature_rows(J, dfdt, e, wR, wL, CurrentPartials{di_dw, di_di, diR_dt, diL_dt});
  }

  /// J and df/dt by central differences over the motion states (the quadratures' columns are 0:
  /// no right-hand side depends on them), for the modes of the power train. The mode is frozen,
  /// so f is smooth where it is differenced; the step 1e-7 (1 + |x_j|) keeps the truncation and
  /// rounding errors near 1e-10 relative, far below what changes a Rosenbrock step.
  template <class S, class M, class D>
  void fd_jacobian(const S& x, M& J, double t, D& dfdt) const {
    constexpr std::size_t n = kStateSize;
    StateArray xp{}, fp{}, fm{};
    for (std::size_t i = 0; i < n; ++i) xp[i] = x[i];
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) J(i, j) = 0.0;
    for (std::size_t j : {std::size_t(slot::omega_right), std::size_t(slot::omega_left),
                          std::size_t(slot::x), std::size_t(slot::y), std::size_t(slot::heading),
                          std::size_t(slot::current_right), std::size_t(slot::current_left)}) {
      const double h = 1e-7 * (1.0 + std::abs(xp[j]));
      const double keep = xp[j];
      xp[j] = keep + h;
      (*this)(xp, fp, t);
      xp[j] = keep - h;
      (*this)(xp, fm, t);
      xp[j] = keep;
      for (std::size_t i = 0; i < n; ++i) J(i, j) = (fp[i] - fm[i]) / (2.0 * h);
    }
    const double ht = 1e-7 * (1.0 + std::abs(t));
    (*this)(xp, fp, t + ht);
    (*this)(xp, fm, t - ht);
    for (std::size_t i = 0; i < n; ++i) dfdt[i] = (fp[i] - fm[i]) / (2.0 * ht);
  }

  /// Kinetic energy of the robot and drives, J (docs/models.md section 5).
  template <class S>
  double kinetic_energy(const S& x) const {
    return ddmr::kinetic_energy(c_, x[slot::omega_right], x[slot::omega_left]);
  }

  /// Magnetic energy stored in both armatures, J.
  template <class S>
  double magnetic_energy(const S& x) const {
    if (!has_inductance()) return 0.0;
    return ddmr::magnetic_energy(c_, x[slot::current_right], x[slot::current_left]);
  }

  /// E_net - (the dissipated terms' states + the stored terms at x), J: the ledger's balance at
  /// one state (docs/models.md 5), the residual both the step guard and the benchmarks check.
  template <class S>
  double balance_residual(const S& x) const {
    const double net = x[slot::energy_right] + x[slot::energy_left];
    std::size_t k = slot::first_dissipated;  // the dissipated terms' states, in ledger order
    return ddmr::balance_residual(net, [&](const PowerTerm& t) {
      if (t.kind == TermKind::dissipated) return static_cast<double>(x[k++]);
      return t.stored(c_, stored_instant(x));  // 0 at the start for every stored term
    });
  }

  /// The state a stored term sees.
  template <class S>
  StoredInstant stored_instant(const S& x) const {
    return {x[slot::omega_right], x[slot::omega_left], x[slot::current_right],
            x[slot::current_left],  x[slot::x],          x[slot::y],
            x[slot::heading],       start_x_,            start_y_,
            start_heading_};
  }

  /// Sets the initial state the stored terms' changes are measured from (the potential energy
  /// at the start pose); call before integrating.
  template <class S>
  void set_initial_state(const S& x) {
    start_x_ = x[slot::x];
    start_y_ = x[slot::y];
    start_heading_ = x[slot::heading];
  }

  /// Forward speed of the axle midpoint, m/s, and yaw rate, rad/s.
  double speed(double wR, double wL) const { return body_speed(c_, wR, wL); }
  double yaw_rate(double wR, double wL) const { return body_yaw_rate(c_, wR, wL); }

 private:
  /// The wheel-speed rows of the Jacobian from the torque partials (the body law, differentiated).
  template <class M, class D>
  void wheel_rows(M& J, D& dfdt, double wR, double wL, double dtau_dw, double dtau_di,
                  double dtauR_dt, double dtauL_dt) const {
    const std::size_t ciR = slot::current_right, ciL = slot::current_left;
    // g = tau - C(w) w (planar) or tau (per wheel); w' = A^-1 g.
    double dgR_dwR = dtau_dw, dgR_dwL = 0.0, dgL_dwR = 0.0, dgL_dwL = dtau_dw;
    if (c_.dynamics == DynamicsModel::per_wheel) {
      J(slot::omega_right, slot::omega_right) = c_.inv_side * dgR_dwR;
      J(slot::omega_left, slot::omega_left) = c_.inv_side * dgL_dwL;
      J(slot::omega_right, ciR) = c_.inv_side * dtau_di;
      J(slot::omega_left, ciL) = c_.inv_side * dtau_di;
      dfdt[slot::omega_right] = c_.inv_side * dtauR_dt;
      dfdt[slot::omega_left] = c_.inv_side * dtauL_dt;
    } else {
      const double kq = c_.k * c_.q;
      // (C w)_R = kq (w_R - w_L) w_L,  (C w)_L = -kq (w_R - w_L) w_R
      dgR_dwR -= kq * wL;
      dgR_dwL -= kq * (wR - 2.0 * wL);
      dgL_dwR += kq * (2.0 * wR - wL);
      dgL_dwL -= kq * wR;
      J(slot::omega_right, slot::omega_right) = c_.inv_a * dgR_dwR + c_.inv_c * dgL_dwR;
      J(slot::omega_right, slot::omega_left) = c_.inv_a * dgR_dwL + c_.inv_c * dgL_dwL;
      J(slot::omega_left, slot::omega_right) = c_.inv_c * dgR_dwR + c_.inv_a * dgL_dwR;
      J(slot::omega_left, slot::omega_left) = c_.inv_c * dgR_dwL + c_.inv_a * dgL_dwL;
      J(slot::omega_right, ciR) = c_.inv_a * dtau_di;
      J(slot::omega_right, ciL) = c_.inv_c * dtau_di;
      J(slot::omega_left, ciR) = c_.inv_c * dtau_di;
      J(slot::omega_left, ciL) = c_.inv_a * dtau_di;
      dfdt[slot::omega_right] = c_.inv_a * dtauR_dt + c_.inv_c * dtauL_dt;
      dfdt[slot::omega_left] = c_.inv_c * dtauR_dt + c_.inv_a * dtauL_dt;
    }

  }

  /// The energy rows of the Jacobian: the source quadratures and each dissipated ledger term's.
  template <class M, class D>
  void quadrature_rows(M& J, D& dfdt, const Electrical& e, double wR, double wL,
                       const CurrentPartials& dp) const {
    // Quadratures: d(V_j i_j) = V_j d i_j + i_j dV_j.
    const double iR = e.current_right, iL = e.current_left;
    const double VR = e.voltage_right, VL = e.voltage_left;
    const double sR = piece_right_.slope, sL = piece_left_.slope;
    const double di_dw = dp.di_dw, di_di = dp.di_di, diR_dt = dp.diR_dt, diL_dt = dp.diL_dt;
    const std::size_t ciR = slot::current_right, ciL = slot::current_left;
    const double PR = VR * iR, PL = VL * iL;
    const double dPR_dwR = VR * di_dw, dPL_dwL = VL * di_dw;
    const double dPR_diR = VR * di_di, dPL_diL = VL * di_di;
    const double dPR_dt = sR * iR + VR * diR_dt, dPL_dt = sL * iL + VL * diL_dt;
    auto set_power_row = [&](std::size_t row, double wr, double wl) {
      J(row, slot::omega_right) = wr * dPR_dwR;
      J(row, slot::omega_left) = wl * dPL_dwL;
      J(row, ciR) = wr * dPR_diR;
      J(row, ciL) = wl * dPL_diL;
      dfdt[row] = wr * dPR_dt + wl * dPL_dt;
    };
    set_power_row(slot::energy_right, 1.0, 0.0);
    set_power_row(slot::energy_left, 0.0, 1.0);
    const double hb = PR + PL > 0.0 ? 1.0 : 0.0;
    set_power_row(slot::drawn_bus, hb, hb);
    set_power_row(slot::drawn_right, PR > 0.0 ? 1.0 : 0.0, 0.0);
    set_power_row(slot::drawn_left, 0.0, PL > 0.0 ? 1.0 : 0.0);

    // each dissipated ledger term's row
    const DriveInstant s{wR, wL, iR, iL, VR, VL};
    for_each_dissipated([&](auto k) {
      const std::size_t row = slot::first_dissipated + k;
      // a term without closed partials is constant here (electronics) or inactive: the others
      // take the difference Jacobian (fd_jacobian_)
      if (kDissipatedTerms[k].partials == nullptr) return;
      const PowerPartials g = kDissipatedTerms[k].partials(c_, s, dp);
      J(row, slot::omega_right) = g.wR;
      J(row, slot::omega_left) = g.wL;
      J(row, ciR) = g.iR;
      J(row, ciL) = g.iL;
      dfdt[row] = g.t;
    });
  }

  template <class S>
  DriveInputs inputs_of(const S& x, double VR, double VL) const {
    DriveInputs in;
    in.V = {VR, VL};
    in.w = {x[slot::omega_right], x[slot::omega_left]};
    in.i = {x[slot::current_right], x[slot::current_left]};
    in.heading = x[slot::heading];
    return in;
  }

  DriveModel c_;
  Signal right_, left_;
  AffinePiece piece_right_, piece_left_;
  bool hybrid_ = false;       ///< c_.is_hybrid(): modes and events
  bool fd_jacobian_ = false;  ///< the Jacobian by differences (a term without closed partials)
  DriveMode mode_{};
  double start_x_ = 0.0, start_y_ = 0.0, start_heading_ = 0.0;  ///< the start pose
  double electronics_W_ = c_.electronics;  ///< the electronics load now (0 once the supply is cut)
};

}  // namespace ddmr
