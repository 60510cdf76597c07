// The endurance engine (docs/endurance.md): cycles of the powered drive, simulated where the
// state changes, stepped over where the per-cycle map repeats.
#include "ddmr/sim/endurance.hpp"
#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>
#include "ddmr/numerics/integrator.hpp"
#include "ddmr/sim/control.hpp"
#include "ddmr/sim/powered_system.hpp"
#include "ddmr/sim/run.hpp"
#include "ddmr/sim/validate.hpp"
#include "drive_integrators.hpp"

namespace ddmr {

const char* endurance_end_name(EnduranceEnd e) {
  return e == EnduranceEnd::empty ? "empty" : "cutoff_voltage";
}

namespace {

/// What one cycle did.
struct CycleOutcome {
  IntegrationStatus status = IntegrationStatus::ok;
  double end_time = 0.0;
  double drop = 0.0;        ///< SoC used
  double chemical_J = 0.0, bus_J = 0.0, distance_m = 0.0, charge_As = 0.0;
  double min_voltage_V = std::numeric_limits<double>::infinity();
  bool cut = false;
  bool emptied = false;      ///< cut because the state of charge reached 0
  double cutoff_time = 0.0;  ///< within the cycle
};

/// Watches a cycle: the lowest terminal voltage while the battery supplies, the stop predicate.
template <class System, std::size_t N>
class CycleObserver final : public internal::StateObserver<N> {
 public:
  CycleObserver(const System& sys, bool (*stop)()) : sys_(sys), stop_predicate_(stop) {}
  void sample(double t, const std::array<double, N>& x) override { track(t, x); }
  void step(double t, const std::array<double, N>& x) override {
    track(t, x);
    if (stop_predicate_ != nullptr && stop_predicate_()) stop_ = IntegrationStatus::interrupted;
  }
  IntegrationStatus stop_status() const override { return stop_; }
  double min_voltage() const { return min_V_; }

 private:
  void track(double t, const std::array<double, N>& x) {
    if (sys_.cut_off()) return;
    const BusPoint p = sys_.bus(x, t);
    if (std::isfinite(p.terminal_V)) min_V_ = std::min(min_V_, p.terminal_V);
  }
  const System& sys_;
  bool (*stop_predicate_)();
  IntegrationStatus stop_ = IntegrationStatus::ok;
  double min_V_ = std::numeric_limits<double>::infinity();
};

/// The engine over one system type. make() builds a fresh system (its cutoff not yet fired).
template <class System, std::size_t N, class Make, class Rosenbrock>
class Engine {
 public:
  using State = std::array<double, N>;
  static constexpr std::size_t o = System::kOffset;

  Engine(const Scenario& sc, const EnduranceOptions& opt, Make make, Rosenbrock rb)
      : sc_(sc), opt_(opt), make_(make), rb_(rb) {
    segment_bounds(sc_, bounds_, scratch_);
    method_ = resolve_method(sc_.simulation.method, sc_.robot, sc_.simulation.duration);
    set_.rtol = sc_.simulation.rtol;
    set_.atol = sc_.simulation.atol;
    set_.initial_step = std::min(1e-5, sc_.simulation.duration * 1e-3);
    T_ = sc_.simulation.duration;
  }

  /// Runs one cycle from x (x holds the end state on return).
  CycleOutcome cycle(State& x) {
    System sys = make_();
    CycleObserver<System, N> obs(sys, opt_.stop);
    const State x0 = x;
    const IntegrationOutcome out = method_ == IntegratorMethod::rosenbrock4
                                       ? rb_(sys, x, bounds_, T_, set_, obs)
                                       : integrate_dopri5(sys, x, bounds_, T_, set_, obs);
    ++runs_;
    CycleOutcome c;
    c.status = obs.stop_status() != IntegrationStatus::ok ? obs.stop_status() : out.status;
    c.end_time = out.time;
    c.drop = x0[o + bslot::soc] - x[o + bslot::soc];
    c.chemical_J = x[o + bslot::chemical] - x0[o + bslot::chemical];
    c.bus_J = x[o + bslot::terminal] - x0[o + bslot::terminal];
    c.distance_m = x[slot::distance] - x0[slot::distance];
    c.charge_As = x[o + bslot::charge] - x0[o + bslot::charge];
    c.min_voltage_V = obs.min_voltage();
    c.cut = sys.cut_off();
    c.emptied = sys.emptied();
    c.cutoff_time = sys.cutoff_time();
    return c;
  }

  /// The drive's own state (wheels, currents, controller integrals): the same at a cycle's start
  /// and end when the drive repeats.
  static double drive_change(const State& a, const State& b) {
    double d = 0.0;
    for (std::size_t k : {std::size_t(slot::omega_right), std::size_t(slot::omega_left),
                          std::size_t(slot::current_right), std::size_t(slot::current_left)})
      d = std::max(d, std::abs(a[k] - b[k]));
    if constexpr (o > kStateSize) {
      d = std::max(d, std::abs(a[cslot::integral_right] - b[cslot::integral_right]));
      d = std::max(d, std::abs(a[cslot::integral_left] - b[cslot::integral_left]));
    }
    return d;
  }

  /// The largest wheel speed or motor current, rad/s or A.
  static double drive_magnitude(const State& a) {
    double d = 0.0;
    for (std::size_t k : {std::size_t(slot::omega_right), std::size_t(slot::omega_left),
                          std::size_t(slot::current_right), std::size_t(slot::current_left)})
      d = std::max(d, std::abs(a[k]));
    return d;
  }

  EnduranceResult run(State x) {
    EnduranceResult r;
    r.cycle_time_s = T_;
    const BatteryModel bm = make_battery_model(*sc_.battery);
    r.soc_initial = x[o + bslot::soc];
    r.min_voltage_V = std::numeric_limits<double>::infinity();
    const double s0 = r.soc_initial;

    // the last simulated anchor: (cycle index, drop, min voltage, soc at its start)
    struct Anchor {
      double k = -1.0, drop = 0.0, minV = 0.0, s = 0.0;
      CycleOutcome c;                        ///< the cycle's results
      std::array<double, kMaxRcPairs> dv{};  ///< RC change over the cycle
    };
    Anchor last, base;
    bool periodic = false;
    bool have_d2 = false;  // d2_prev holds the last accepted step's curvature on this baseline
    double d2_prev = 0.0;
    std::uint64_t k = 0;  // cycles done
    double t = 0.0;
    double m = 2.0;       // the next step's size
    bool warned = false;
    auto push = [&](const CycleOutcome& c, double soc_start, bool simulated, double duration) {
      EnduranceCycle row;
      row.cycle = r.rows.size() + 1;
      row.start_time_s = t;
      row.soc_start = soc_start;
      row.soc_end = soc_start - c.drop;
      row.min_voltage_V = c.min_voltage_V;
      row.chemical_J = c.chemical_J;
      row.bus_J = c.bus_J;
      row.distance_m = c.distance_m;
      row.mean_current_A = duration > 0.0 ? c.charge_As / duration : 0.0;
      row.simulated = simulated;
      r.rows.push_back(row);
      (simulated ? r.simulated_cycles : r.stepped_cycles) += 1;
      r.min_voltage_V = std::min(r.min_voltage_V, c.min_voltage_V);
    };
    auto fail = [&](const CycleOutcome& c, const char* what) {
      r.status = c.status;
      r.failure = fmt::format("cycle {} ({} at t = {:.6g} s in the cycle): {}", k + 1,
                              integration_status_name(c.status), c.end_time, what);
      return r;
    };
    // the knots of the OCV table, where the per-cycle drop has a kink
    auto knot_between = [&](double hi, double lo) {
      for (double q : bm.soc)
        if (q < hi && q > lo) return true;
      return false;
    };
    auto next_knot_below = [&](double s) {
      double best = -1.0;
      for (double q : bm.soc)
        if (q < s) best = std::max(best, q);
      return best;
    };

    while (true) {
      if (k >= opt_.max_cycles) {
        r.status = IntegrationStatus::invalid_input;
        r.failure = fmt::format(
            "the battery did not reach its cutoff in {} cycles: a cycle uses too little charge",
            opt_.max_cycles);
        return r;
      }
      const State xs = x;
      const double s_start = x[o + bslot::soc];
      CycleOutcome c = cycle(x);
      if (c.status != IntegrationStatus::ok) return fail(c, "the cycle failed");
      if (c.cut) {  // the last cycle: the cutoff located in it
        push(c, s_start, true, c.cutoff_time);
        r.end = c.emptied ? EnduranceEnd::empty : EnduranceEnd::cutoff_voltage;
        r.whole_cycles = k;
        r.cycles = static_cast<double>(k) + c.cutoff_time / T_;
        r.time_to_cutoff_s = t + c.cutoff_time;
        r.soc_final = x[o + bslot::soc];
        break;
      }
      if (!(c.drop > 0.0)) {
        r.status = IntegrationStatus::invalid_input;
        r.failure = fmt::format(
            "cycle {} uses no charge (SoC change {:.3g}): the battery never reaches its cutoff",
            k + 1, -c.drop);
        return r;
      }
      // the drive's state must repeat for a cycle to be stepped over; at rest it does at once
      const double change = drive_change(xs, x);
      const bool repeats = change <= 1e-7;
      const double motion = drive_magnitude(x);
      if (motion > 1e-6 && !warned) {
        warned = true;
        r.warning = fmt::format(
            "the drive is not at rest at the end of cycle {} (a wheel speed or current of "
            "{:.3g}): each cycle continues from the previous one's end state; cycles are stepped "
            "over only once that state repeats",
            k + 1, motion);
      }
      push(c, s_start, true, T_);
      t += T_;
      ++k;
      if (opt_.progress) opt_.progress(std::clamp((s0 - x[o + bslot::soc]) / std::max(s0, 1e-300), 0.0, 1.0));

      Anchor cur;
      cur.k = static_cast<double>(k - 1);
      cur.drop = c.drop;
      cur.minV = c.min_voltage_V;
      cur.s = s_start;
      cur.c = c;
      for (std::size_t j = 0; j < kMaxRcPairs; ++j) cur.dv[j] = x[o + bslot::v_first + j] - xs[o + bslot::v_first + j];
      // the RC state periodic: its change over a cycle steady (the transient gone) to 1e-9 V
      if (!periodic && last.k == cur.k - 1.0) {
        double dd = 0.0;
        for (std::size_t j = 0; j < kMaxRcPairs; ++j) dd = std::max(dd, std::abs(cur.dv[j] - last.dv[j]));
        periodic = dd <= 1e-9 * (1.0 + ocv(bm, s_start));
      }
      last = cur;
      if (!opt_.stepping || !repeats || !periodic) {
        base.k = -1.0;
        continue;
      }
      // the baseline the trends are measured on: from the first periodic cycle of this OCV piece
      if (base.k < 0.0 || knot_between(base.s, s_start)) {
        base = cur;
        have_d2 = false;
        continue;
      }
      const Anchor& before = base;
      // cycles left before the end: by the lowest voltage's trend and by the SoC
      const double dk = cur.k - before.k;
      double left = x[o + bslot::soc] / c.drop;
      if (bm.cutoff_V > 0.0) {
        const double rate = (before.minV - cur.minV) / dk;
        if (rate > 0.0) left = std::min(left, (cur.minV - bm.cutoff_V) / rate);
      }
      // cycles before the next OCV knot (the drop's kink)
      const double knot = next_knot_below(x[o + bslot::soc]);
      const double to_knot = knot >= 0.0 ? (x[o + bslot::soc] - knot) / c.drop : left;
      const double cap = std::floor(std::min(0.5 * left, to_knot - 2.0));
      if (cap < 2.0) continue;
      m = std::min(m, cap);
      // the step of m cycles from the cycle just simulated (index k - 1), trapezoid over the
      // cycle index with a predictor cycle at the predicted start of cycle k - 1 + m
      while (m >= 2.0) {
        State xp = x;  // the RC state of the periodic cycle, the SoC of the predicted start
        // the predicted start: the drop quadratic in the cycle index through base and cur
        const double slope0 = (cur.drop - before.drop) / dk;
        const double d2_guess = have_d2 ? d2_prev : 0.0;
        double used = 0.0;
        for (double j = 0.0; j < m; j += 1.0)
          used += cur.drop + slope0 * j + 0.5 * d2_guess * j * (j + dk);
        xp[o + bslot::soc] = s_start - used;
        CycleOutcome p = cycle(xp);
        if (p.status != IntegrationStatus::ok) return fail(p, "a predictor cycle failed");
        if (p.cut || !(p.drop > 0.0)) {
          m = std::floor(m / 2.0);
          continue;
        }
        // the quadratic in the cycle index through (base, -dk), (cur, 0), (predictor, m)
        auto quad = [&](double fb, double f0, double fm, double j) {
          const double lb = j * (j - m) / (dk * (dk + m));
          const double l0 = (j + dk) * (j - m) / (-dk * m);
          const double lm = (j + dk) * j / ((m + dk) * m);
          return fb * lb + f0 * l0 + fm * lm;
        };
        const double d2 = 2.0 * ((p.drop - cur.drop) / m - slope0) / (m + dk);
        // the quadratic's local error: the change of the curvature, over m cycles
        const double err = m * m * m * std::abs(have_d2 ? d2 - d2_prev : d2) / 12.0;
        const double tol = opt_.tolerance * m * c.drop;
        if (err > tol) {
          m = std::max(1.0, std::floor(m * std::max(0.25, 0.9 * std::cbrt(tol / err))));
          continue;
        }
        // accept: cycles k .. k + m - 2 stepped, each on the quadratic
        const auto n = static_cast<std::uint64_t>(m);
        const CycleOutcome& bc = before.c;
        const State before_step = x;
        double s = x[o + bslot::soc];
        double sum_dist = 0.0, sum_chem = 0.0, sum_bus = 0.0, sum_charge = 0.0;
        for (std::uint64_t j = 1; j < n; ++j) {
          const double w = static_cast<double>(j);
          CycleOutcome q;
          q.drop = quad(bc.drop, c.drop, p.drop, w);
          q.chemical_J = quad(bc.chemical_J, c.chemical_J, p.chemical_J, w);
          q.bus_J = quad(bc.bus_J, c.bus_J, p.bus_J, w);
          q.distance_m = quad(bc.distance_m, c.distance_m, p.distance_m, w);
          q.charge_As = quad(bc.charge_As, c.charge_As, p.charge_As, w);
          q.min_voltage_V = quad(bc.min_voltage_V, c.min_voltage_V, p.min_voltage_V, w);
          push(q, s, false, T_);
          s -= q.drop;
          sum_dist += q.distance_m;
          sum_chem += q.chemical_J;
          sum_bus += q.bus_J;
          sum_charge += q.charge_As;
          t += T_;
          ++k;
        }
        // the state at the start of cycle k: SoC as stepped; RC, drive state from the predictor
        x = xp;
        x[o + bslot::soc] = s;
        const double steps = m - 1.0;
        x[slot::distance] = before_step[slot::distance] + sum_dist;
        x[o + bslot::chemical] = before_step[o + bslot::chemical] + sum_chem;
        x[o + bslot::terminal] = before_step[o + bslot::terminal] + sum_bus;
        x[o + bslot::charge] = before_step[o + bslot::charge] + sum_charge;
        {
          // the pose: the last simulated cycle's rigid displacement, repeated
          double px = before_step[slot::x], py = before_step[slot::y], ph = before_step[slot::heading];
          const double cx = xs[slot::x], cy = xs[slot::y], ch = xs[slot::heading];
          const double ex = before_step[slot::x], ey = before_step[slot::y], eh = before_step[slot::heading];
          // displacement in the frame of the cycle's start
          const double lx = std::cos(ch) * (ex - cx) + std::sin(ch) * (ey - cy);
          const double ly = -std::sin(ch) * (ex - cx) + std::cos(ch) * (ey - cy);
          const double lh = eh - ch;
          for (std::uint64_t j = 1; j < n; ++j) {
            px += std::cos(ph) * lx - std::sin(ph) * ly;
            py += std::sin(ph) * lx + std::cos(ph) * ly;
            ph += lh;
          }
          x[slot::x] = px;
          x[slot::y] = py;
          x[slot::heading] = ph;
        }
        // the reference pose of a speed-controlled drive moves with the robot's
        if constexpr (o > kStateSize) {
          x[cslot::ref_x] = x[slot::x] + (before_step[cslot::ref_x] - before_step[slot::x]);
          x[cslot::ref_y] = x[slot::y] + (before_step[cslot::ref_y] - before_step[slot::y]);
          x[cslot::ref_heading] = x[slot::heading] + (before_step[cslot::ref_heading] - before_step[slot::heading]);
          x[cslot::integral_right] = before_step[cslot::integral_right];
          x[cslot::integral_left] = before_step[cslot::integral_left];
        }
        for (std::size_t i = 0; i < N; ++i) {  // the drive's own integrals (the ledger) carry on
          if (i >= o) break;
          if (i == slot::x || i == slot::y || i == slot::heading || i == slot::distance) continue;
          if (i == slot::omega_right || i == slot::omega_left || i == slot::current_right ||
              i == slot::current_left)
            continue;
          if constexpr (o > kStateSize) {
            if (i >= kStateSize) continue;
          }
          x[i] = before_step[i] + steps * (before_step[i] - xs[i]);
        }
        for (std::size_t i : {o + bslot::r0_loss, o + bslot::rc_loss, o + bslot::coulombic_loss,
                              o + bslot::charge_brake})
          x[i] = before_step[i] + steps * (before_step[i] - xs[i]);
        if (opt_.progress) opt_.progress(std::clamp((s0 - s) / std::max(s0, 1e-300), 0.0, 1.0));
        // the next step: the error grows as m^3, the tolerance as m
        const double grow = err > 0.0 ? 0.9 * std::cbrt(tol / err) : 2.0;
        d2_prev = d2;
        have_d2 = true;
        m = std::max(2.0, std::floor(m * std::clamp(grow, 0.5, 2.0)));
        break;
      }
      if (m < 2.0) m = 2.0;
    }
    // per-cycle energies over the whole cycles
    if (r.whole_cycles > 0) {
      r.first_chemical_J = r.rows.front().chemical_J;
      r.first_bus_J = r.rows.front().bus_J;
      const EnduranceCycle& last_whole = r.rows[r.whole_cycles - 1];
      r.last_chemical_J = last_whole.chemical_J;
      r.last_bus_J = last_whole.bus_J;
    }
    double chem = 0.0, bus = 0.0, dist = 0.0;
    for (std::size_t i = 0; i < r.rows.size(); ++i) {
      chem += r.rows[i].chemical_J;
      bus += r.rows[i].bus_J;
      dist += r.rows[i].distance_m;
      if (i + 1 == r.whole_cycles) {
        r.mean_chemical_J = chem / static_cast<double>(r.whole_cycles);
        r.mean_bus_J = bus / static_cast<double>(r.whole_cycles);
      }
    }
    r.chemical_energy_J = chem;
    r.bus_energy_J = bus;
    r.distance_m = dist;
    r.cycle_runs = runs_;
    return r;
  }

 private:
  const Scenario& sc_;
  const EnduranceOptions& opt_;
  Make make_;
  Rosenbrock rb_;
  std::vector<double> bounds_, scratch_;
  IntegratorMethod method_ = IntegratorMethod::dopri5;
  IntegratorSettings set_;
  double T_ = 0.0;
  std::uint64_t runs_ = 0;
};

template <class System, std::size_t N, class Make, class Rosenbrock>
EnduranceResult run_with(const Scenario& sc, const EnduranceOptions& opt, Make make,
                         Rosenbrock rb, std::array<double, N> x) {
  Engine<System, N, Make, Rosenbrock> e(sc, opt, make, rb);
  return e.run(x);
}

}  // namespace

EnduranceResult run_endurance(const Scenario& scenario, const EnduranceOptions& options) {
  EnduranceResult r;
  if (!scenario.battery) {
    r.status = IntegrationStatus::invalid_input;
    r.failure = "the scenario has no [battery]: an endurance run needs one";
    return r;
  }
  if (const auto issue = validate_scenario(scenario)) {
    r.status = IntegrationStatus::invalid_input;
    r.failure = validation_message(*issue);
    return r;
  }
  const DriveModel c = make_drive_model(scenario.robot);
  const BatteryModel bm = make_battery_model(*scenario.battery);
  if (!scenario.motion) {
    using System = PoweredSystem<DriveSystem, kStateSize>;
    auto make = [&] { return System(DriveSystem(c, scenario.input_right, scenario.input_left), bm, true); };
    System sys = make();
    System::State x{};
    x[slot::x] = scenario.initial.x;
    x[slot::y] = scenario.initial.y;
    x[slot::heading] = scenario.initial.heading;
    sys.set_initial_state(x);
    return run_with<System>(scenario, options, make,
                            [](auto&&... a) { return internal::integrate_powered_rosenbrock4(a...); },
                            x);
  }
  SpeedControl ctl = default_speed_control(c, scenario.supply.voltage);
  if (scenario.control.kp) ctl.kp = *scenario.control.kp;
  if (scenario.control.ki) ctl.ki = *scenario.control.ki;
  const MotionProfile& profile = scenario.motion->profile;
  using System = PoweredSystem<ControlledDriveSystem, kControlledStateSize>;
  auto make = [&] { return System(ControlledDriveSystem(c, profile, ctl), bm, true); };
  System sys = make();
  System::State x{};
  x[slot::x] = x[cslot::ref_x] = scenario.initial.x;
  x[slot::y] = x[cslot::ref_y] = scenario.initial.y;
  x[slot::heading] = x[cslot::ref_heading] = scenario.initial.heading;
  sys.set_initial_state(x);
  return run_with<System>(scenario, options, make,
                          [](auto&&... a) { return internal::integrate_powered_controlled_rosenbrock4(a...); },
                          x);
}

}  // namespace ddmr
