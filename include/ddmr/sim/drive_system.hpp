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
// drawn from the source (bus and per motor), the copper and friction losses, and the
// electromechanical mismatch (K_e' - K_t') i w, which is zero for a consistent motor (K_t = K_e).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "ddmr/model/params.hpp"
#include "ddmr/inputs/signal.hpp"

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
  copper_loss,       ///< int R (i_R^2 + i_L^2) dt, J
  friction_loss,     ///< int B_m' (w_R^2 + w_L^2) dt, J
  conversion_mismatch,  ///< int (K_e' - K_t') (i_R w_R + i_L w_L) dt, J
  count
};
}  // namespace slot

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
  DriveSystem(const DriveConstants& c, const Signal& right, const Signal& left)
      : c_(c), right_(right), left_(left) {
    const double a = c_.M11 + c_.Jd, off = c_.M12;
    const double det = a * a - off * off;
    inv_a_ = a / det;
    inv_c_ = -off / det;
    inv_side_ = 1.0 / (c_.Jd + c_.ms * c_.r * c_.r);
    q_ = c_.r / (2.0 * c_.b);
    set_segment(0.0, 0.0);
  }

  const DriveConstants& constants() const { return c_; }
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
    Electrical e;
    e.voltage_right = VR;
    e.voltage_left = VL;
    if (has_inductance()) {
      e.current_right = x[slot::current_right];
      e.current_left = x[slot::current_left];
    } else {
      // i = (V - K_e' w) / R (paper Eq. 2)
      e.current_right = (VR - c_.Ke * x[slot::omega_right]) / c_.R;
      e.current_left = (VL - c_.Ke * x[slot::omega_left]) / c_.R;
    }
    return e;
  }

  /// Wheel accelerations from wheel speeds and currents, rad/s^2.
  void wheel_accelerations(double wR, double wL, double iR, double iL, double& aR,
                           double& aL) const {
    // tau_j = K_t' i_j - B_m' w_j
    const double tauR = c_.Kt * iR - c_.Bm * wR;
    const double tauL = c_.Kt * iL - c_.Bm * wL;
    if (c_.dynamics == DynamicsModel::per_wheel) {
      // (J_d + m_s r^2) w_j' = tau_j
      aR = tauR * inv_side_;
      aL = tauL * inv_side_;
      return;
    }
    // (M + J_d 1) w' = tau - C(w) w, C w = k phi' [w_L, -w_R]
    const double kphi = c_.k * q_ * (wR - wL);
    const double gR = tauR - kphi * wL;
    const double gL = tauL + kphi * wR;
    aR = inv_a_ * gR + inv_c_ * gL;
    aL = inv_c_ * gR + inv_a_ * gL;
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
    const double wR = x[slot::omega_right], wL = x[slot::omega_left];
    const Electrical e = electrical_with(x, VR, VL);
    const double iR = e.current_right, iL = e.current_left;
    double aR = 0.0, aL = 0.0;
    wheel_accelerations(wR, wL, iR, iL, aR, aL);
    dxdt[slot::omega_right] = aR;
    dxdt[slot::omega_left] = aL;
    // v = r (w_R + w_L)/2, phi' = r (w_R - w_L)/(2b)
    const double v = 0.5 * c_.r * (wR + wL);
    const double phi = x[slot::heading];
    dxdt[slot::x] = v * std::cos(phi);
    dxdt[slot::y] = v * std::sin(phi);
    dxdt[slot::heading] = q_ * (wR - wL);
    if (has_inductance()) {
      // L di/dt = V - R i - K_e' w
      dxdt[slot::current_right] = (VR - c_.R * iR - c_.Ke * wR) / c_.L;
      dxdt[slot::current_left] = (VL - c_.R * iL - c_.Ke * wL) / c_.L;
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
    dxdt[slot::copper_loss] = c_.R * (iR * iR + iL * iL);
    dxdt[slot::friction_loss] = c_.Bm * (wR * wR + wL * wL);
    dxdt[slot::conversion_mismatch] = (c_.Ke - c_.Kt) * (iR * wR + iL * wL);
  }

  /// J = df/dx and dfdt = df/dt (Boost.Odeint Jacobian signature, for the Rosenbrock stepper).
  template <class S, class M, class D>
  void jacobian(const S& x, M& J, double t, D& dfdt) const {
    constexpr std::size_t n = kStateSize;
    for (std::size_t i = 0; i < n; ++i) {
      dfdt[i] = 0.0;
      for (std::size_t j = 0; j < n; ++j) J(i, j) = 0.0;
    }
    const double wR = x[slot::omega_right], wL = x[slot::omega_left];
    const Electrical e = electrical(x, t);
    const double iR = e.current_right, iL = e.current_left;
    const double sR = piece_right_.slope, sL = piece_left_.slope;
    const bool ind = has_inductance();

    // Partial derivatives of the currents: d i_j / d w_j, d i_j / d i_j, d i_j / dt.
    const double di_dw = ind ? 0.0 : -c_.Ke / c_.R;
    const double di_di = ind ? 1.0 : 0.0;
    const double diR_dt = ind ? 0.0 : sR / c_.R;
    const double diL_dt = ind ? 0.0 : sL / c_.R;
    const std::size_t ciR = slot::current_right, ciL = slot::current_left;

    // Torques: d tau_j / d w_j, d tau_j / d i_j, d tau_j / dt.
    const double dtau_dw = c_.Kt * di_dw - c_.Bm;
    const double dtau_di = c_.Kt * di_di;
    const double dtauR_dt = c_.Kt * diR_dt, dtauL_dt = c_.Kt * diL_dt;

    // g = tau - C(w) w (planar) or tau (per wheel); w' = A^-1 g.
    double dgR_dwR = dtau_dw, dgR_dwL = 0.0, dgL_dwR = 0.0, dgL_dwL = dtau_dw;
    if (c_.dynamics == DynamicsModel::per_wheel) {
      J(slot::omega_right, slot::omega_right) = inv_side_ * dgR_dwR;
      J(slot::omega_left, slot::omega_left) = inv_side_ * dgL_dwL;
      J(slot::omega_right, ciR) = inv_side_ * dtau_di;
      J(slot::omega_left, ciL) = inv_side_ * dtau_di;
      dfdt[slot::omega_right] = inv_side_ * dtauR_dt;
      dfdt[slot::omega_left] = inv_side_ * dtauL_dt;
    } else {
      const double kq = c_.k * q_;
      // (C w)_R = kq (w_R - w_L) w_L,  (C w)_L = -kq (w_R - w_L) w_R
      dgR_dwR -= kq * wL;
      dgR_dwL -= kq * (wR - 2.0 * wL);
      dgL_dwR += kq * (2.0 * wR - wL);
      dgL_dwL -= kq * wR;
      J(slot::omega_right, slot::omega_right) = inv_a_ * dgR_dwR + inv_c_ * dgL_dwR;
      J(slot::omega_right, slot::omega_left) = inv_a_ * dgR_dwL + inv_c_ * dgL_dwL;
      J(slot::omega_left, slot::omega_right) = inv_c_ * dgR_dwR + inv_a_ * dgL_dwR;
      J(slot::omega_left, slot::omega_left) = inv_c_ * dgR_dwL + inv_a_ * dgL_dwL;
      J(slot::omega_right, ciR) = inv_a_ * dtau_di;
      J(slot::omega_right, ciL) = inv_c_ * dtau_di;
      J(slot::omega_left, ciR) = inv_c_ * dtau_di;
      J(slot::omega_left, ciL) = inv_a_ * dtau_di;
      dfdt[slot::omega_right] = inv_a_ * dtauR_dt + inv_c_ * dtauL_dt;
      dfdt[slot::omega_left] = inv_c_ * dtauR_dt + inv_a_ * dtauL_dt;
    }

    // Kinematics.
    const double phi = x[slot::heading], cphi = std::cos(phi), sphi = std::sin(phi);
    const double v = 0.5 * c_.r * (wR + wL);
    J(slot::x, slot::omega_right) = J(slot::x, slot::omega_left) = 0.5 * c_.r * cphi;
    J(slot::y, slot::omega_right) = J(slot::y, slot::omega_left) = 0.5 * c_.r * sphi;
    J(slot::x, slot::heading) = -v * sphi;
    J(slot::y, slot::heading) = v * cphi;
    J(slot::heading, slot::omega_right) = q_;
    J(slot::heading, slot::omega_left) = -q_;

    // Electrical states.
    if (ind) {
      J(ciR, ciR) = J(ciL, ciL) = -c_.R / c_.L;
      J(ciR, slot::omega_right) = J(ciL, slot::omega_left) = -c_.Ke / c_.L;
      dfdt[ciR] = sR / c_.L;
      dfdt[ciL] = sL / c_.L;
    }

    // Quadratures: d(V_j i_j) = V_j d i_j + i_j dV_j.
    const double VR = e.voltage_right, VL = e.voltage_left;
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

    // copper: R (i_R^2 + i_L^2)
    J(slot::copper_loss, slot::omega_right) = 2.0 * c_.R * iR * di_dw;
    J(slot::copper_loss, slot::omega_left) = 2.0 * c_.R * iL * di_dw;
    J(slot::copper_loss, ciR) = 2.0 * c_.R * iR * di_di;
    J(slot::copper_loss, ciL) = 2.0 * c_.R * iL * di_di;
    dfdt[slot::copper_loss] = 2.0 * c_.R * (iR * diR_dt + iL * diL_dt);
    // friction: B_m' (w_R^2 + w_L^2)
    J(slot::friction_loss, slot::omega_right) = 2.0 * c_.Bm * wR;
    J(slot::friction_loss, slot::omega_left) = 2.0 * c_.Bm * wL;
    // mismatch: (K_e' - K_t') (i_R w_R + i_L w_L)
    const double dk = c_.Ke - c_.Kt;
    J(slot::conversion_mismatch, slot::omega_right) = dk * (iR + wR * di_dw);
    J(slot::conversion_mismatch, slot::omega_left) = dk * (iL + wL * di_dw);
    J(slot::conversion_mismatch, ciR) = dk * wR * di_di;
    J(slot::conversion_mismatch, ciL) = dk * wL * di_di;
    dfdt[slot::conversion_mismatch] = dk * (wR * diR_dt + wL * diL_dt);
  }

  /// Kinetic energy of the robot and drives, J (docs/models.md section 5).
  template <class S>
  double kinetic_energy(const S& x) const {
    const double wR = x[slot::omega_right], wL = x[slot::omega_left];
    const double spin = 0.5 * c_.Jd * (wR * wR + wL * wL);
    if (c_.dynamics == DynamicsModel::per_wheel) {
      return spin + 0.5 * c_.ms * c_.r * c_.r * (wR * wR + wL * wL);
    }
    const double v = 0.5 * c_.r * (wR + wL), phid = q_ * (wR - wL);
    return spin + 0.5 * c_.m * v * v + 0.5 * c_.I * phid * phid;
  }

  /// Magnetic energy stored in both armatures, J.
  template <class S>
  double magnetic_energy(const S& x) const {
    if (!has_inductance()) return 0.0;
    const double iR = x[slot::current_right], iL = x[slot::current_left];
    return 0.5 * c_.L * (iR * iR + iL * iL);
  }

  /// Forward speed of the axle midpoint, m/s, and yaw rate, rad/s.
  double speed(double wR, double wL) const { return 0.5 * c_.r * (wR + wL); }
  double yaw_rate(double wR, double wL) const { return q_ * (wR - wL); }

 private:
  DriveConstants c_;
  Signal right_, left_;
  AffinePiece piece_right_, piece_left_;
  double inv_a_ = 0.0, inv_c_ = 0.0;  // (M + J_d 1)^-1 = [[inv_a, inv_c], [inv_c, inv_a]]
  double inv_side_ = 0.0;             // 1 / (J_d + m_s r^2)
  double q_ = 0.0;                    // r / (2b)
};

}  // namespace ddmr
