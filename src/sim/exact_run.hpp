// Internal: the exact solver's run state (docs/exact.md). The scan (exact_scan.cpp) evaluates the
// modes on each input interval, locates the extremes and the powers' sign changes and integrates
// the pose; the run loop (exact_run.cpp) walks the intervals, emits the rows and sums the ledger.
//
// (scenario, sink, options) => (rows, peaks, final state, energy summary) through RunAccumulator
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "ddmr/inputs/signal.hpp"
#include "ddmr/model/drive_model.hpp"
#include "ddmr/model/power_terms.hpp"
#include "ddmr/sim/drive_modes.hpp"
#include "ddmr/sim/drive_terms.hpp"
#include "ddmr/sim/run.hpp"
#include "exact_mode.hpp"
#include "pack_beside.hpp"

namespace ddmr::exact_detail {

/// The scanned functions of time: 0 P_R, 1 P_L, 2 P (bus), 3 i_R, 4 i_L, 5 v, 6 P + P_e (the bus
/// with the electronics: its negative part is the brake resistor's, scanned without regeneration).
enum Fn {
  fn_power_right, fn_power_left, fn_power, fn_current_right, fn_current_left, fn_speed, fn_bus,
  fn_count
};

/// Everything at one time of an interval.
struct Point {
  double tau = 0.0;
  std::array<V2, 2> h{};
  std::array<ModeValue, 2> mode{};
  std::array<double, fn_count> f{}, d{}, dd{};
};

/// One event function of the power train's mode on the closed form (docs/exact.md, "Events"):
/// y = k0 + kw w_j + ki i_j of wheel j, > 0 inside the mode, with the sign of drive_modes.hpp's
/// function `index` (0 .. kDriveEventCount).
struct EventFn {
  std::size_t index = 0;
  int wheel = 0;
  double k0 = 0.0, kw = 0.0, ki = 0.0;
  double kv = 0.0;  ///< times the requested voltage V_j (the current limit's events)
  /// A held wheel's breakaway beside a slipping one on the planar body (+1 forward, -1 back):
  /// drive_modes.hpp's breakaway_acceleration itself, coupled to the other wheel's torque
  /// through M12 (k0 then only scales rounding)
  int coupled = 0;
};

/// The whole solver state of one run.
class ExactRun {
 public:
  ExactRun(const Scenario& s, const DriveModel& c, SampleSink* sink, const RunOptions& options);

  /// The result, or nullopt if the power train entered a mode the closed form does not cover
  /// (docs/exact.md: a stuck wheel beside a slipping one, or different gear factors, on the
  /// planar body; a chattering mode choice).
  std::optional<SimulationResult> run();
  /// Why run() returned nullopt (the terms that declined it, by their keys).
  const SolverDecline& declined() const { return declined_; }

 private:
  /// The decline for a mode that mode_supported refuses, met at time t.
  SolverDecline mode_decline(const DriveMode& m, double t) const;
  // the run loop (exact_run.cpp)
  void begin_interval(double ta, double tb);
  bool mode_supported(const DriveMode& m) const;
  void set_events();
  /// The first event on (0, h] of the current interval: its time and which functions fire.
  bool find_event(double h, std::vector<double>& nodes, double& t_event,
                  std::array<bool, kDriveEventCount>& fired);
  double event_value(const EventFn& e, const Point& p, double* d, double* dd) const;
  void scan(double h, std::vector<double>& nodes, Point& pend);
  bool emit_samples(double ta, double tb, bool last, const SampleClock& clock,
                    SimulationResult& r);
  void integrate_energies(double h, const Point& pend);
  void finish(const SampleClock& clock, std::size_t intervals, double t_end, SimulationResult& r);
  SimulationResult& failed(SimulationResult& r, double t,
                           IntegrationStatus status = IntegrationStatus::non_finite_output) const;

  // the scan (exact_scan.cpp)
  void eval(double tau, Point& p) const;
  /// p at tau from prev, with h propagated by prop = e^{A (tau - prev.tau)} of each mode.
  void step_from(const Point& prev, double tau, const std::array<M2, 2>& prop, Point& p) const;
  void fill(Point& p) const;
  void grid(double h, std::vector<double>& nodes) const;
  void track_peaks(const Point& p);
  double critical_point(int fn, const Point& a, const Point& b, Point& out) const;
  double root(int fn, const Point& a, const Point& b, Point& out) const;
  double power_integral(int fn, const Point& a, const Point& b) const;
  void cut(int fn, const Point& at);
  void scan_interval(const Point& a, const Point& b);
  void pose_advance(double ta, double tb, double& x, double& y) const;
  double heading_at(double tau, const Point& p) const;

  const Scenario& s_;
  SampleSink* sink_;
  double interval_;
  bool (*stop_)();
  DriveModel c_;
  RunAccumulator acc_;
  double q_ = 0.0;
  std::array<std::array<double, 2>, 2> T_{}, U_{};
  std::array<Mode, 2> mode_;
  // the power train: the mode in force, each mode's variants (0: gear factor eta_f, 1: 1/eta_b,
  // 2: stuck), the wheels' sigma per mode (int sum_j |w_j| = sum_m sigma_coef_m int w_m)
  bool hybrid_ = false;
  DriveMode dm_{};
  std::array<std::array<Mode, 5>, 2> variants_{};  // 3, 4: held at the current limit (eta_f, 1/eta_b)
  // the planar body's one free wheel beside a held one (both entries alike: one per wheel)
  std::array<std::array<Mode, 5>, 2> variants_alone_{};
  bool wheels_ = false, frame_set_ = false;  // the modes' frame (set_frame)
  /// The modes' frame: the wheels themselves (per wheel, or the planar body with one wheel held)
  /// or the planar body's sum and difference; the weights that follow from it.
  void set_frame(bool wheels);
  std::array<bool, 2> held_{};     // wheel j's current held at the limit in dm_
  std::array<double, 2> i_held_{};  // its current there, clip_j I_max, A
  std::array<double, 2> sigma_coef_{};
  std::array<EventFn, kDriveEventCount> ev_{};
  std::size_t n_ev_ = 0;
  std::size_t events_ = 0;
  double limited_s_ = 0.0;  // time either current was held at the limit, s
  std::array<double, 2> grav_{};  // gravity torques Q_j of the interval (constant: no yaw), N*m
  std::array<double, 2> weight_{}, speed_coef_{}, yaw_coef_{};
  // the current interval
  AffinePiece pr_, pl_;
  bool yaw_zero_ = true;
  SolverDecline declined_;  ///< set where run() declines
  bool mirrored_ = false;  // left side identical to the right on the interval
  const std::vector<double>* nodes_ = nullptr;  // scan nodes of the current interval
  double phi_a_ = 0.0, x_a_ = 0.0, y_a_ = 0.0, energy_a_ = 0.0;
  std::array<Point, 3> last_cut_{};  // per root function: the start of the current piece
  Point last_bus_cut_{};             // the same for P + P_e
  bool brake_ = false;               // no regeneration: the brake resistor burns -(P + P_e) > 0
  double brake_interval_ = 0.0;      // int max(-(P + P_e), 0) over the current interval, J
  // the pack beside the drive (a [battery], pack_beside.hpp)
  std::optional<PackBeside> pack_;
  double v_interval_max_ = 0.0;  // the largest requested |V| on the interval (affine: its ends)
  Point pack_point_;
  double bus_power(double tau) {
    eval(tau, pack_point_);
    const double P = pack_point_.f[fn_bus];
    return brake_ ? std::max(P, 0.0) : P;
  }
  /// Advances the pack to tau of the interval starting at ta; false if it stopped the closed
  /// form (pack_->decline says why).
  bool pack_to(double ta, double tau) {
    return !pack_ || pack_->to(ta, tau, [this](double t) { return bus_power(t); }, v_interval_max_);
  }
  std::array<Point, 2> scratch_{};   // refined points (kept here: a Point is ~300 bytes to clear)
  // wheel state at the start of the interval, next row to emit
  double wR_ = 0.0, wL_ = 0.0, iR_ = 0.0, iL_ = 0.0;
  std::uint64_t next_ = 0;
  // accumulated
  double net_R_ = 0.0, net_L_ = 0.0;
  std::array<double, kDissipatedTermCount> dissipated_{};
  double drawn_[3] = {0.0, 0.0, 0.0}, returned_[3] = {0.0, 0.0, 0.0};
};

}  // namespace ddmr::exact_detail
