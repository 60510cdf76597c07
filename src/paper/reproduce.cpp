#include "ddmr/paper/reproduce.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "ddmr/base/interrupt.hpp"
#include "ddmr/sim/drive_system.hpp"
#include "ddmr/io/output.hpp"

namespace ddmr {
namespace fs = std::filesystem;

namespace {

/// Keeps every row of a run in memory (the paper's runs are short).
class Rows : public SampleSink {
 public:
  void on_sample(const Sample& s) override { rows.push_back(s); }
  const Sample& at(double t) const {
    return *std::min_element(rows.begin(), rows.end(), [t](const Sample& a, const Sample& b) {
      return std::abs(a.time_s - t) < std::abs(b.time_s - t);
    });
  }
  std::vector<Sample> rows;
};

/// The paper's statements set beside a check, each with how ddmr's result relates to it.
struct PaperVerdict {
  const char* statement;
  const char* verdict;  // "agrees", "differs", "not comparable"
  const char* reason;
};

constexpr PaperVerdict kPaperVerdicts[] = {
    {"the centre moves on a line with the initial orientation", "agrees", ""},
    {"maximum speeds reached 'in about 0.03 s'", "differs",
     "the paper's own Tables 1 and 2 give tau = J_eq R / (R B + K_t K_e) = 0.104 s"},
    {"5 rad/s (the voltage is not given)", "not comparable",
     "the paper gives no voltage for it; at 12 V the model reaches 13.2 rad/s"},
    {"0.55 m/s", "differs",
     "0.55 m/s at r = 0.095 m is 5.8 rad/s, not the 5 rad/s the paper gives with it"},
    {"a circumference of radius equal to the distance from each wheel to the symmetry axis",
     "agrees", ""},
    {"during the acceleration the power increases faster in the values given by the mixed "
     "energy model",
     "differs",
     "with the same parameters the mixed model is the full model solved for the voltage: their "
     "powers agree to rounding; the paper does not say which parameters differ"},
    {"our model shows better prediction than the motor model", "agrees", ""},
    {"during the deceleration ... a certain amount of energy is regenerated and can be stored in "
     "the batteries",
     "agrees", ""},
    {"during the deceleration the power is negative: energy is regenerated and can be stored in "
     "the batteries",
     "agrees", ""},
    {"when the velocity is maximum the power decreases slightly", "agrees", ""},
};

Check with_verdict(Check c) {
  if (c.paper.empty()) return c;
  std::tie(c.paper_verdict, c.paper_reason) = paper_verdict(c.paper);
  return c;
}

Check equal(std::string test, std::string name, double computed, double expected, double tol,
            std::string unit, std::string reference, std::string paper = {}) {
  Check c{std::move(test), std::move(name), computed, expected, tol, "equal", std::move(unit),
          std::move(reference), std::move(paper), false, {}, {}};
  c.pass = std::abs(computed - expected) <= tol;
  return with_verdict(std::move(c));
}

Check compare(std::string test, std::string name, double computed, std::string relation,
              double bound, std::string unit, std::string reference, std::string paper = {}) {
  Check c{std::move(test), std::move(name), computed, bound, 0.0, relation, std::move(unit),
          std::move(reference), std::move(paper), false, {}, {}};
  c.pass = relation == "less" ? computed < bound : computed > bound;
  return with_verdict(std::move(c));
}

Check balance(const std::string& test, const SimulationResult& r) {
  // the one balance of the ledger (model/power_terms.hpp), and its equation as the ledger writes it
  return equal(test, "energy balance residual", balance_residual(r.energy), 0.0,
               1e-8 * r.energy.drawn_J, "J",
               balance_equation() + "; tolerance 1e-8 of the energy drawn");
}

/// Straight-line drive with equal inputs, L = 0 (docs/models.md section 8):
/// w' = g u - w / tau, g = K_t / (R J_eq), tau = J_eq R / (R B + K_t K_e).
struct FirstOrderDrive {
  double g = 0.0, tau = 0.0, Ke = 0.0, R = 0.0;
  explicit FirstOrderDrive(const DriveModel& c) {
    const double Jeq = c.straight_inertia;  // J_d + m r^2 / 2
    tau = Jeq * c.R / (c.R * c.Bm + c.Kt * c.Ke);
    g = c.Kt / (c.R * Jeq);
    Ke = c.Ke;
    R = c.R;
  }
  double steady_speed(double u) const { return g * tau * u; }
  /// Exact w(t) for a piecewise-affine input: on each piece u = u0 + s (t - t0) the solution is
  /// w_p + (w(t0) - w_p(t0)) e^{-(t - t0)/tau}, with the particular solution w_p = g tau (u - s tau).
  double speed(const Signal& u, const std::vector<double>& bounds, double t) const {
    double w = 0.0;
    for (std::size_t k = 0; k + 1 < bounds.size() && t > bounds[k]; ++k) {
      const double t0 = bounds[k], t1 = std::min(t, bounds[k + 1]);
      const AffinePiece p = signal_piece(u, t0, bounds[k + 1]);
      auto wp = [&](double tt) { return g * tau * (p.at(tt) - p.slope * tau); };
      w = wp(t1) + (w - wp(t0)) * std::exp(-(t1 - t0) / tau);
    }
    return w;
  }
  /// Net energy of both motors, int 2 u (u - K_e w) / R dt, by composite Simpson on the exact w.
  double energy(const Signal& u, const std::vector<double>& bounds, double t_end) const {
    double e = 0.0;
    constexpr int n = 20000;  // per piece; Simpson's error ~ (h^4) is far below 1e-12 here
    for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
      const double a = bounds[k], b = std::min(bounds[k + 1], t_end), h = (b - a) / n;
      const AffinePiece p = signal_piece(u, a, bounds[k + 1]);
      // the exact w on this piece, from its value at the piece's start
      const double w0 = speed(u, bounds, a);
      auto wp = [&](double tt) { return g * tau * (p.at(tt) - p.slope * tau); };
      auto w_at = [&](double tt) { return wp(tt) + (w0 - wp(a)) * std::exp(-(tt - a) / tau); };
      auto pw = [&](double tt) {
        const double v = p.at(tt);
        return 2.0 * v * (v - Ke * w_at(tt)) / R;
      };
      double sum = pw(a) + pw(b);
      for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * pw(a + i * h);
      e += sum * h / 3.0;
    }
    return e;
  }
};

/// Time at which the rows' right wheel speed first reaches `level` (linear interpolation).
double crossing_time(const std::vector<Sample>& rows, double level) {
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double w0 = rows[k - 1].wheel_speed_right_radps, w1 = rows[k].wheel_speed_right_radps;
    if (w0 < level && w1 >= level) {
      return rows[k - 1].time_s + (level - w0) / (w1 - w0) * (rows[k].time_s - rows[k - 1].time_s);
    }
  }
  return std::nan("");
}

double max_abs(const std::vector<Sample>& rows, const std::function<double(const Sample&)>& f) {
  double m = 0.0;
  for (const Sample& s : rows) m = std::max(m, std::abs(f(s)));
  return m;
}

}  // namespace

double fit_circle_radius(const std::vector<double>& x, const std::vector<double>& y) {
  // Kasa: minimise sum (x^2 + y^2 + D x + E y + F)^2; centre (-D/2, -E/2), r^2 = (D^2+E^2)/4 - F.
  // Centred on the mean first, for conditioning.
  const std::size_t n = x.size();
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd rhs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = x[i] - mx, v = y[i] - my;
    A(static_cast<Eigen::Index>(i), 0) = u;
    A(static_cast<Eigen::Index>(i), 1) = v;
    A(static_cast<Eigen::Index>(i), 2) = 1.0;
    rhs(static_cast<Eigen::Index>(i)) = -(u * u + v * v);
  }
  const Eigen::Vector3d p = A.colPivHouseholderQr().solve(rhs);
  return std::sqrt((p(0) * p(0) + p(1) * p(1)) / 4.0 - p(2));
}

bool ReproduceReport::all_passed() const {
  return !checks.empty() &&
         std::all_of(checks.begin(), checks.end(), [](const Check& c) { return c.pass; });
}

Scenario paper_scenario(const std::string& name, const Preset& preset) {
  Scenario s = default_scenario(preset);
  if (name == "straight") {
    s.input_right = ConstantSignal{12.0};
    s.input_left = ConstantSignal{12.0};
    s.simulation.duration = 3.0;
  } else if (name == "circle" || name == "circle_planar") {
    s.input_right = ConstantSignal{12.0};
    s.input_left = ConstantSignal{0.0};
    s.robot.dynamics = name == "circle" ? DynamicsModel::per_wheel : DynamicsModel::planar;
  } else if (name != "trapezoid") {
    throw std::invalid_argument("unknown paper test " + name);
  }
  return s;
}

namespace {

/// The paper's Fig. 11 and 12: the full model simulated from the trapezoid voltages, the mixed and
/// motor models fed its wheel motion (voltage-driven protocol, compare.hpp).
void add_comparison(const fs::path& dir, const Preset& preset, ReproduceReport& rep) {
  ReproduceRun run;
  run.name = "compare";
  run.title = "Fig. 11/12: full, mixed and motor energy models on the trapezoid (voltage-driven)";
  run.scenario = paper_scenario("trapezoid", preset);
  run.scenario.source = "ddmr reproduce (compare)";
  run.dir = dir;
  const CompareResult cr = compare_to_dir(run.scenario, dir);
  run.result = cr.full;
  run.comparison = cr;
  const std::string t = run.name;
  if (!cr.ok()) {
    rep.checks.push_back(compare(t, "integration completes", 0.0, "greater", 0.0, "",
                                 cr.full.failure_cause));
    rep.runs.push_back(std::move(run));
    return;
  }
  rep.checks.push_back(compare(
      t, "max |P_mixed - P_full| / max |P_full| (mixed model fed the full model's wheel motion)",
      cr.max_mixed_power_error_relative, "less", 1e-6, "",
      "same parameters: the mixed model is the full model's physics solved for the voltage",
      "during the acceleration the power increases faster in the values given by the mixed "
      "energy model"));
  rep.checks.push_back(compare(
      t, fmt::format("motor-model energy minus full-model energy during the acceleration (0 to "
                     "{:.3g} s)", cr.acceleration_end_s),
      cr.motor_model.acceleration_J - cr.full_model.acceleration_J, "less", 0.0, "J",
      "the motor model leaves out the robot's inertia",
      "our model shows better prediction than the motor model"));
  rep.checks.push_back(compare(
      t, "motor-model energy minus mixed-model energy during the acceleration",
      cr.motor_model.acceleration_J - cr.mixed_model.acceleration_J, "less", 0.0, "J",
      "the motor model leaves out the robot's inertia"));
  rep.checks.push_back(compare(t, "full-model bus power at its minimum during the deceleration",
                               -cr.full.peak.regen_power_W, "less", 0.0, "W",
                               "regeneration: P = V i < 0 while the voltages fall",
                               "during the deceleration ... a certain amount of energy is "
                               "regenerated and can be stored in the batteries"));
  for (const auto& [name, m] : {std::pair{"full", &cr.full_model}, std::pair{"mixed", &cr.mixed_model},
                                std::pair{"motor", &cr.motor_model}}) {
    rep.checks.push_back(compare(t, fmt::format("{} model: energy returned", name), m->returned_J,
                                 "greater", 0.0, "J", "drawn - net"));
  }
  auto pct = [](double a, double ref) { return 100.0 * (a - ref) / ref; };
  rep.notes.push_back(fmt::format(
      "compare: net energy full {:.6g} J, mixed {:.6g} J ({:+.2g} %), motor {:.6g} J ({:+.3g} %); "
      "during the acceleration (to {:.3g} s) full {:.5g} J, mixed {:.5g} J, motor {:.5g} J "
      "({:+.3g} %). With the same parameters the mixed model reproduces the full model; the paper's "
      "Fig. 11 shows the mixed model's power rising faster, which must come from different "
      "parameters or a different solution of the mixed model there (docs/models.md section 6).",
      cr.full_model.net_J, cr.mixed_model.net_J, pct(cr.mixed_model.net_J, cr.full_model.net_J),
      cr.motor_model.net_J, pct(cr.motor_model.net_J, cr.full_model.net_J), cr.acceleration_end_s,
      cr.full_model.acceleration_J, cr.mixed_model.acceleration_J, cr.motor_model.acceleration_J,
      pct(cr.motor_model.acceleration_J, cr.full_model.acceleration_J)));
  rep.runs.push_back(std::move(run));
}

/// Test 1's checks: straight line, time constant, speed and energy against the closed form.
void check_straight(const std::string& t, const ReproduceRun& run, const Rows& rows,
                    const FirstOrderDrive& drive, const DriveModel& c, ReproduceReport& rep) {
  const SimulationResult& r = run.result;
  const auto& rw = rows.rows;
    const double V = 12.0, T = run.scenario.simulation.duration;
    const double wss = drive.steady_speed(V);
    const std::vector<double> bounds{0.0, T};
    rep.checks.push_back(equal(t, "max |heading - initial heading|",
                               max_abs(rw, [](const Sample& s) { return s.heading_rad; }), 0.0,
                               1e-12, "rad", "equal inputs: both wheels obey identical equations",
                               "the centre moves on a line with the initial orientation"));
    rep.checks.push_back(equal(t, "max |y| (distance from the initial line)",
                               max_abs(rw, [](const Sample& s) { return s.y_m; }), 0.0, 1e-12,
                               "m", "straight line along the initial heading"));
    rep.checks.push_back(equal(t, "time constant tau (63.2 % of the final speed)",
                               crossing_time(rw, wss * (1.0 - std::exp(-1.0))), drive.tau, 1e-5,
                               "s",
                               "tau = J_eq R / (R B + K_t K_e); tolerance: linear interpolation "
                               "between 1 ms samples",
                               "maximum speeds reached 'in about 0.03 s'"));
    rep.checks.push_back(equal(t, "wheel speed at t = 3 s", r.final.wheel_speed_right_radps,
                               drive.speed(ConstantSignal{V}, bounds, T), 1e-7 * wss, "rad/s",
                               "w_ss (1 - e^{-t/tau}); tolerance 1e-7 relative",
                               "5 rad/s (the voltage is not given)"));
    rep.checks.push_back(equal(t, "speed at t = 3 s", r.final.speed_mps,
                               c.r * drive.speed(ConstantSignal{V}, bounds, T), 1e-7 * c.r * wss,
                               "m/s", "r w(t)", "0.55 m/s"));
    const double e_ref = drive.energy(ConstantSignal{V}, bounds, T);
    rep.checks.push_back(equal(t, "net energy E(3 s)", r.energy.net_J, e_ref, 1e-7 * e_ref, "J",
                               "int 2 V (V - K_e w)/R dt of the closed-form w"));
    rep.checks.push_back(balance(t, r));
    rep.notes.push_back(fmt::format(
        "straight: at 12 V the wheels settle at w_ss = {:.4g} rad/s (v = {:.4g} m/s) with tau = "
        "{:.4g} s (95 % after {:.3g} s). The paper reports 5 rad/s and 0.55 m/s 'in about 0.03 "
        "s' without the voltage; 5 rad/s would need {:.3g} V, and 0.55 m/s needs {:.3g} rad/s at "
        "r = {} m: its figures do not follow from its tables (docs/models.md section 8).",
        wss, c.r * wss, drive.tau, 3.0 * drive.tau, 5.0 / drive.steady_speed(1.0),
        0.55 / c.r, c.r));
}

/// Test 2's checks: the circle's radius is b (per wheel exactly, planar in steady state).
void check_circle(const std::string& t, const ReproduceRun& run, const Rows& rows, double b,
                  ReproduceReport& rep) {
  const SimulationResult& r = run.result;
  const auto& rw = rows.rows;
    const double t_from = t == "circle" ? 0.0 : 5.0;
    std::vector<double> xs, ys;
    for (const Sample& s : rw) {
      if (s.time_s >= t_from) {
        xs.push_back(s.x_m);
        ys.push_back(s.y_m);
      }
    }
    const double radius = fit_circle_radius(xs, ys);
    rep.checks.push_back(equal(
        t, t == "circle" ? "circle radius (least-squares fit, whole run)"
                         : "circle radius (least-squares fit, t >= 5 s, steady state)",
        radius, b, 1e-6, "m",
        t == "circle" ? "b = W/2: the unpowered wheel never moves (per-wheel model)"
                      : "b = W/2: in steady state the unpowered wheel stops (planar, d = 0)",
        "a circumference of radius equal to the distance from each wheel to the symmetry axis"));
    const double wl = max_abs(rw, [](const Sample& s) { return s.wheel_speed_left_radps; });
    if (t == "circle") {
      rep.checks.push_back(equal(t, "max |w_L| of the unpowered wheel", wl, 0.0, 0.0, "rad/s",
                                 "per-wheel: the left drive has no input and no coupling"));
    } else {
      rep.checks.push_back(equal(t, "|w_L| at t = 10 s", std::abs(r.final.wheel_speed_left_radps),
                                 0.0, 1e-9, "rad/s",
                                 "steady state of the coupled model: tau_L = 0 => w_L = 0"));
      rep.notes.push_back(fmt::format(
          "circle_planar: on the coupled model the unpowered wheel turns during the transient "
          "(max |w_L| = {:.4g} rad/s) and stops in steady state; the centre of the circle moves "
          "accordingly, its radius tends to b = {} m.",
          wl, b));
    }
    rep.checks.push_back(balance(t, r));
}

/// Test 3's checks: speeds and energy against the closed form, regeneration while decelerating.
void check_trapezoid(const std::string& t, const ReproduceRun& run, const Rows& rows,
                     const FirstOrderDrive& drive, ReproduceReport& rep) {
  const SimulationResult& r = run.result;
  const auto& rw = rows.rows;
    const Signal& u = run.scenario.input_right;
    const std::vector<double> bounds = segment_bounds(run.scenario);
    const double wss = drive.steady_speed(12.0);
    for (double tc : {3.0, 7.0, 10.0}) {
      const Sample& s = rows.at(tc);
      rep.checks.push_back(equal(t, fmt::format("wheel speed at t = {} s", tc),
                                 s.wheel_speed_right_radps, drive.speed(u, bounds, s.time_s),
                                 1e-7 * wss, "rad/s",
                                 "exact solution per affine piece of the input; tolerance 1e-7 "
                                 "of w_ss"));
    }
    const double e_ref = drive.energy(u, bounds, run.scenario.simulation.duration);
    rep.checks.push_back(equal(t, "net energy E(10 s)", r.energy.net_J, e_ref,
                               1e-7 * std::abs(e_ref), "J",
                               "Simpson quadrature of 2 u (u - K_e w)/R on the exact w"));
    double p_min = 0.0;
    for (const Sample& s : rw) {
      if (s.time_s > 7.0) p_min = std::min(p_min, s.power_W);
    }
    rep.checks.push_back(compare(t, "minimum bus power during the deceleration (7-10 s)", p_min,
                                 "less", 0.0, "W", "regeneration: P = V i < 0",
                                 "during the deceleration the power is negative: energy is "
                                 "regenerated and can be stored in the batteries"));
    rep.checks.push_back(compare(t, "returned energy", r.energy.returned_J, "greater", 0.0, "J",
                                 "int max(-P, 0) dt"));
    const double p3 = rows.at(3.0).power_W, p7 = rows.at(7.0).power_W;
    rep.checks.push_back(compare(t, "power change over the constant-voltage phase, P(7 s) - P(3 s)",
                                 p7 - p3, "less", 0.0, "W",
                                 "the wheels catch up with the voltage: back-EMF rises, current falls",
                                 "when the velocity is maximum the power decreases slightly"));
    rep.checks.push_back(equal(t, "max |heading|",
                               max_abs(rw, [](const Sample& s) { return s.heading_rad; }), 0.0,
                               1e-12, "rad", "equal inputs"));
    rep.checks.push_back(balance(t, r));
    rep.notes.push_back(fmt::format(
        "trapezoid: net {:.6g} J, drawn {:.6g} J, returned {:.6g} J; peak power {:.4g} W, peak "
        "regeneration {:.4g} W; distance {:.4g} m. The paper gives no timings for its trapezoid: "
        "3 s / 4 s / 3 s at 12 V are ddmr's.",
        r.energy.net_J, r.energy.drawn_J, r.energy.returned_J, r.peak.power_W,
        r.peak.regen_power_W, r.final.x_m));
}

/// checks.json: every check, the runs and the notes.
void write_checks_json(const fs::path& out_dir, const ReproduceReport& rep) {
  nlohmann::json j;
  j["all_passed"] = rep.all_passed();
  for (const Check& ch : rep.checks) {
    j["checks"].push_back({{"test", ch.test}, {"name", ch.name}, {"computed", ch.computed},
                           {"expected", ch.expected}, {"tolerance", ch.tolerance},
                           {"relation", ch.relation}, {"unit", ch.unit},
                           {"reference", ch.reference}, {"paper", ch.paper},
                           {"paper_verdict", ch.paper_verdict}, {"paper_reason", ch.paper_reason},
                           {"pass", ch.pass}});
  }
  for (const ReproduceRun& run : rep.runs) {
    j["runs"].push_back({{"name", run.name}, {"title", run.title},
                         {"dir", run.dir.filename().string()}, {"ok", run.result.ok()},
                         {"net_J", run.result.energy.net_J}});
  }
  j["notes"] = rep.notes;
  write_file_atomic(out_dir / "checks.json", j.dump(2) + "\n");
}

}  // namespace

ReproduceReport reproduce(const fs::path& out_dir) {
  prepare_output_dir(out_dir);
  const Preset& p3dx = *find_preset("p3dx");
  ReproduceReport rep;
  const DriveModel c = make_drive_model(p3dx.robot);
  const FirstOrderDrive drive(c);
  const double b = c.b;

  struct Spec {
    const char* name;
    const char* title;
  };
  const Spec specs[] = {
      {"straight", "Test 1: equal constant voltages (12 V), straight line"},
      {"circle", "Test 2: right motor 12 V, left 0 V, per-wheel dynamics (the paper's topology)"},
      {"circle_planar", "Test 2 on the coupled planar model (default dynamics)"},
      {"trapezoid", "Test 3: trapezoidal voltages 12 V, 3 s rise, 4 s hold, 3 s fall, 10 s"},
  };
  for (const Spec& spec : specs) {
    ReproduceRun run;
    run.name = spec.name;
    run.title = spec.title;
    run.scenario = paper_scenario(spec.name, p3dx);
    run.scenario.source = fmt::format("ddmr reproduce ({})", spec.name);
    run.dir = out_dir / spec.name;
    Rows rows;
    run.result = simulate_to_dir(run.scenario, run.dir, &rows);
    const SimulationResult& r = run.result;
    const std::string t = spec.name;
    if (!r.ok()) {
      rep.checks.push_back(compare(t, "integration completes", 0.0, "greater", 0.0, "",
                                   r.failure_cause));
      rep.runs.push_back(std::move(run));
      continue;
    }
    if (t == "straight") {
      check_straight(t, run, rows, drive, c, rep);
    } else if (t == "circle" || t == "circle_planar") {
      check_circle(t, run, rows, b, rep);
    } else if (t == "trapezoid") {
      check_trapezoid(t, run, rows, drive, rep);
    }
    rep.runs.push_back(std::move(run));
  }

  add_comparison(out_dir / "compare", p3dx, rep);
  if (interrupt_signal() != 0) return rep;  // an interrupted reproduce writes no checks.json

  write_checks_json(out_dir, rep);
  return rep;
}

std::string format_report(const ReproduceReport& rep) {
  std::string s;
  std::string current;
  for (const Check& c : rep.checks) {
    if (c.test != current) {
      current = c.test;
      for (const ReproduceRun& run : rep.runs) {
        if (run.name == current) s += fmt::format("\n{}\n", run.title);
      }
    }
    std::string expect;
    if (c.relation == "equal") {
      expect = fmt::format("{:.10g} +- {:.2g}", c.expected, c.tolerance);
    } else {
      expect = fmt::format("{} {:g}", c.relation == "less" ? "<" : ">", c.expected);
    }
    s += fmt::format("  [{}] {}: {:.10g} {} (expected {})\n", c.pass ? "PASS" : "FAIL", c.name,
                     c.computed, c.unit, expect);
    if (!c.paper.empty()) {
      s += fmt::format("         paper says: {}  [{}{}]\n", c.paper, c.paper_verdict,
                       c.paper_reason.empty() ? "" : ": " + c.paper_reason);
    }
  }
  s += "\nNotes\n";
  for (const std::string& n : rep.notes) s += "  " + n + "\n";
  std::size_t passed = 0;
  for (const Check& c : rep.checks) passed += c.pass ? 1 : 0;
  s += fmt::format("\n{} of {} checks passed\n", passed, rep.checks.size());
  return s;
}

std::pair<std::string, std::string> paper_verdict(const std::string& statement) {
  for (const PaperVerdict& v : kPaperVerdicts) {
    if (statement == v.statement) return {v.verdict, v.reason};
  }
  return {"", ""};
}

}  // namespace ddmr
