// Speed control of the full model along a velocity profile: one PI controller per wheel with the
// mixed model's voltage as feedforward, saturation at the supply voltage and anti-windup.
//
//   e_j = w_ref,j - w_j
//   u_j = V_ff,j + k_p e_j + k_i z_j,     V_ff = the mixed model's voltage on the reference motion
//   V_j = clamp(u_j, -V_s, V_s)
//   z_j' = e_j, except while u_j is saturated and e_j pushes it further (conditional integration)
//
// The state extends the drive state (model.hpp) with the two integrals, the reference pose (to
// report the final position error) and the time spent saturated.
//
// A profile gives w_ref(t); a path follower (FollowerMotion, follower.hpp) gives w_ref(x, t), from
// the pose and the measured speed in x: the controller is then a continuous-time feedback law of
// the whole state, evaluated in the right-hand side like the PI loops. The feedforward V_ff is
// the mixed model's voltage on the follower's wheel speeds with the plan's accelerations. The
// reference pose always integrates the profile's (a follower's: the plan's) own speeds.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "ddmr/sim/energy_models.hpp"
#include "ddmr/sim/drive_system.hpp"
#include "ddmr/inputs/profile.hpp"

namespace ddmr {

/// Names of the controlled state's entries beyond the drive slots.
namespace cslot {
enum : std::size_t {
  integral_right = kStateSize,  ///< int e_R dt, rad
  integral_left,                ///< int e_L dt, rad
  ref_x,                        ///< reference pose x, m
  ref_y,                        ///< reference pose y, m
  ref_heading,                  ///< reference heading, rad
  saturated_time,               ///< time either motor is saturated, s
  count
};
}  // namespace cslot

/// Size of the controlled state.
inline constexpr std::size_t kControlledStateSize = cslot::count;
using ControlledStateArray = std::array<double, kControlledStateSize>;

/// PI gains (V per rad/s, V per rad) and the supply voltage (V).
struct SpeedControl {
  double kp = 0.0;
  double ki = 0.0;
  double supply_voltage = 12.0;
};

/// Default gains: the closed loop of one wheel (straight-line inertia J_eq, L neglected),
///   J_eq w' = (K_t'/R)(V - K_e' w) - B_m' w,
/// placed as a double pole at lambda = 10 / tau, ten times faster than the open loop:
///   k_p = (2 lambda J_eq - K_t' K_e'/R - B_m') R / K_t',  k_i = lambda^2 J_eq R / K_t'.
SpeedControl default_speed_control(const DriveModel& c, double supply_voltage);

/// The drive model under speed control, as an ODE system for the integrators.
class ControlledDriveSystem {
 public:
  ControlledDriveSystem(const DriveModel& c, const MotionProfile& profile,
                        const SpeedControl& ctl)
      : drive_(c, ConstantSignal{0.0}, ConstantSignal{0.0}), profile_(profile), ctl_(ctl) {
    // a follower converts its commands with the robot's own wheel geometry
    if (auto* f = std::get_if<FollowerMotion>(&profile_)) f->wheels = WheelGeometry{c.r, c.b};
  }

  const DriveSystem& drive() const { return drive_; }
  /// The drive model of the robot.
  const DriveModel& model() const { return drive_.model(); }
  /// Holds the segment (t_begin, t_end) between two of the profile's corners: on it the profile
  /// is read at most at t_end's left neighbour, so that the step that lands on the corner sees
  /// the segment's own reference (its left limit), not the next one's (as DriveSystem freezes its
  /// input pieces). Without it every step onto a corner met the jump in its last stage and was
  /// refused down to a sliver, and where a wheel came to rest at the corner (a plan's end) the
  /// stick events there and the jump together ended the run in a step size underflow.
  void set_segment(double t_begin, double t_end) {
    t_last_ = t_end > t_begin ? std::nextafter(t_end, t_begin)
                              : std::numeric_limits<double>::infinity();
  }

  /// At the start of each segment (state x at time t): a sampled follower (follower.hpp) whose
  /// sample falls at t takes it from the state there; its reference ramps to the command by the
  /// next sample. The run's segment bounds include every sample instant (segment_bounds, run.hpp).
  template <class S>
  void hold(const S& x, double t) {
    const auto* f = std::get_if<FollowerMotion>(&profile_);
    if (f == nullptr || !follower_is_sampled(f->params)) return;
    follower_sample_if_due(*f, Pose2{x[slot::x], x[slot::y], x[slot::heading]},
                           drive_.speed(x[slot::omega_right], x[slot::omega_left]), t, held_);
  }

  /// The reference wheel motion at state x and time t: the profile's at t, or a follower's at the
  /// pose (x, y, heading) and the measured speed r (w_R + w_L) / 2 of x (a sampled follower's:
  /// its ramp from the last sample).
  template <class S>
  WheelMotion reference(const S& x, double t_in) const {
    const double t = std::min(t_in, t_last_);
    if (held_.started) return held_.motion(t);
    if (const auto* f = std::get_if<FollowerMotion>(&profile_)) {
      const Pose2 pose{x[slot::x], x[slot::y], x[slot::heading]};
      return follower_wheel_motion(*f, pose, drive_.speed(x[slot::omega_right], x[slot::omega_left]),
                                   t);
    }
    return profile_reference(t);
  }
  /// The profile's own wheel motion at t (for a follower: the plan's).
  WheelMotion profile_reference(double t) const {
    const DriveModel& c = drive_.constants();
    return wheel_motion(profile_, std::min(t, t_last_), c.r, c.b);
  }
  /// The motion the controller follows.
  const MotionProfile& profile() const { return profile_; }

  /// The controller's output before the supply limits it: u = V_ff + k_p e + k_i z, V, and the
  /// wheel-speed errors e (rad/s).
  template <class S>
  void requested(const S& x, double t, double& uR, double& uL, double& eR, double& eL) const {
    const WheelMotion ref = reference(x, t);
    const ModelElectrical ff = evaluate_energy_model(EnergyModel::mixed, drive_.constants(), ref);
    eR = ref.w_right - x[slot::omega_right];
    eL = ref.w_left - x[slot::omega_left];
    uR = ff.e.voltage_right + ctl_.kp * eR + ctl_.ki * x[cslot::integral_right];
    uL = ff.e.voltage_left + ctl_.kp * eL + ctl_.ki * x[cslot::integral_left];
  }
  /// The same without the errors (the interface a supply that limits the voltages calls).
  template <class S>
  void requested_voltages(const S& x, double t, double& uR, double& uL) const {
    double eR = 0, eL = 0;
    requested(x, t, uR, uL, eR, eL);
  }

  /// The controller's voltages and whether each is saturated, at state x and time t, with the
  /// supply voltage as the limit.
  template <class S>
  void voltages(const S& x, double t, double& VR, double& VL, bool& satR, bool& satL,
                double& eR, double& eL) const {
    double uR = 0, uL = 0;
    requested(x, t, uR, uL, eR, eL);
    const double Vs = ctl_.supply_voltage;
    VR = std::clamp(uR, -Vs, Vs);
    VL = std::clamp(uL, -Vs, Vs);
    // anti-windup: stop integrating when saturated and the error drives further into saturation
    satR = std::abs(uR) > Vs && eR * uR > 0.0;
    satL = std::abs(uL) > Vs && eL * uL > 0.0;
  }

  /// Currents and applied voltages at state x and time t.
  template <class S>
  Electrical electrical(const S& x, double t) const {
    double VR = 0, VL = 0, eR = 0, eL = 0;
    bool sR = false, sL = false;
    voltages(x, t, VR, VL, sR, sL, eR, eL);
    return drive_.electrical_with(x, VR, VL);
  }
  /// Currents for the applied voltages (V).
  template <class S>
  Electrical electrical_with(const S& x, double VR, double VL) const {
    return drive_.electrical_with(x, VR, VL);
  }

  /// x' = f(x, t).
  template <class S, class D>
  void operator()(const S& x, D& dxdt, double t) const {
    double uR = 0, uL = 0, eR = 0, eL = 0;
    requested(x, t, uR, uL, eR, eL);
    const double Vs = ctl_.supply_voltage;
    rates(x, dxdt, t, std::clamp(uR, -Vs, Vs), std::clamp(uL, -Vs, Vs), uR, uL, eR, eL, Vs);
  }

  /// x' with the voltages a limiting supply applies (V) and its limit (V): the battery's
  /// terminal voltage instead of supply.voltage (docs/models.md, "Battery").
  template <class S, class D>
  void derivatives_applied(const S& x, D& dxdt, double t, double VR, double VL,
                           double limit) const {
    double uR = 0, uL = 0, eR = 0, eL = 0;
    requested(x, t, uR, uL, eR, eL);
    rates(x, dxdt, t, VR, VL, uR, uL, eR, eL, limit);
  }

  /// The drive's events (integrator.hpp, the hybrid members) with the controller's voltages.
  std::size_t event_count() const { return drive_.event_count(); }
  template <class S>
  void event_values(const S& x, double t, double* g) const {
    double VR = 0, VL = 0, eR = 0, eL = 0;
    bool sR = false, sL = false;
    voltages(x, t, VR, VL, sR, sL, eR, eL);
    drive_.event_values_with(x, VR, VL, g);
  }
  template <class S>
  void begin_mode(S& x, double t, const bool* fired) {
    double VR = 0, VL = 0, eR = 0, eL = 0;
    bool sR = false, sL = false;
    voltages(x, t, VR, VL, sR, sL, eR, eL);
    drive_.begin_mode_with(x, VR, VL, fired);
  }
  /// The event functions with the voltages a limiting supply applies (V).
  template <class S>
  void event_values_with(const S& x, double VR, double VL, double* g) const {
    drive_.event_values_with(x, VR, VL, g);
  }
  template <class S>
  void begin_mode_with(S& x, double VR, double VL, const bool* fired) {
    drive_.begin_mode_with(x, VR, VL, fired);
  }
  /// Switches the electronics load (DriveSystem::set_electronics_on).
  void set_electronics_on(bool on) { drive_.set_electronics_on(on); }
  /// Sets the start the stored terms are measured from (DriveSystem::set_initial_state).
  template <class S>
  void set_initial_state(const S& x) { drive_.set_initial_state(x); }

  /// The rates for applied voltages VR, VL (V), the controller's request u and errors e, and the
  /// voltage limit: the drive, the integrals with anti-windup, the saturated time, the reference.
  template <class S, class D>
  void rates(const S& x, D& dxdt, double t, double VR, double VL, double uR, double uL,
             double eR, double eL, double limit) const {
    drive_.derivatives(x, dxdt, VR, VL);
    // anti-windup: stop integrating when saturated and the error drives further into saturation
    const bool sR = std::abs(uR) > limit && eR * uR > 0.0;
    const bool sL = std::abs(uL) > limit && eL * uL > 0.0;
    dxdt[cslot::integral_right] = sR ? 0.0 : eR;
    dxdt[cslot::integral_left] = sL ? 0.0 : eL;
    dxdt[cslot::saturated_time] = (std::abs(VR) >= limit || std::abs(VL) >= limit) ? 1.0 : 0.0;
    // the reference pose follows the reference wheel speeds (a follower's: the plan's)
    const WheelMotion ref = profile_reference(t);
    const DriveModel& c = drive_.constants();
    const double v = 0.5 * c.r * (ref.w_right + ref.w_left);
    const double phi = x[cslot::ref_heading];
    dxdt[cslot::ref_x] = v * std::cos(phi);
    dxdt[cslot::ref_y] = v * std::sin(phi);
    dxdt[cslot::ref_heading] = c.r * (ref.w_right - ref.w_left) / (2.0 * c.b);
  }

  /// J = df/dx by central differences and df/dt by a central difference (the controller has no
  /// closed-form Jacobian; only the Rosenbrock stepper asks for it, on stiff motors).
  template <class S, class M, class D>
  void jacobian(const S& x, M& J, double t, D& dfdt) const {
    constexpr std::size_t n = kControlledStateSize;
    ControlledStateArray xp{}, fp{}, fm{};
    for (std::size_t i = 0; i < n; ++i) xp[i] = x[i];
    for (std::size_t j = 0; j < n; ++j) {
      const double h = 1e-7 * std::max(1.0, std::abs(xp[j]));
      const double keep = xp[j];
      xp[j] = keep + h;
      (*this)(xp, fp, t);
      xp[j] = keep - h;
      (*this)(xp, fm, t);
      xp[j] = keep;
      for (std::size_t i = 0; i < n; ++i) J(i, j) = (fp[i] - fm[i]) / (2.0 * h);
    }
    const double ht = 1e-7 * std::max(1.0, std::abs(t));
    (*this)(xp, fp, t + ht);
    (*this)(xp, fm, t - ht);
    for (std::size_t i = 0; i < n; ++i) dfdt[i] = (fp[i] - fm[i]) / (2.0 * ht);
  }

  template <class S>
  double kinetic_energy(const S& x) const { return drive_.kinetic_energy(x); }
  template <class S>
  double magnetic_energy(const S& x) const { return drive_.magnetic_energy(x); }
  /// The ledger's balance residual at x, J (DriveSystem::balance_residual).
  template <class S>
  double balance_residual(const S& x) const { return drive_.balance_residual(x); }
  double speed(double wR, double wL) const { return drive_.speed(wR, wL); }
  double yaw_rate(double wR, double wL) const { return drive_.yaw_rate(wR, wL); }

 private:
  DriveSystem drive_;
  MotionProfile profile_;
  SpeedControl ctl_;
  double t_last_ = std::numeric_limits<double>::infinity();  ///< the segment's last time read
  SampledReference held_;  ///< a sampled follower's reference, from its first sample on
};

}  // namespace ddmr
