// `ddmr optimize` on a scenario (optimize_run.hpp): the optimum, the trapezoids, the
// re-simulation by the full model, and the output files.
//
// (scenario) => (OptimizeRun) => (profile.csv, summary.json, scenario.toml)
#include "ddmr/optimize/optimize_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include "ddmr/base/text.hpp"
#include "ddmr/scenario/toml_text.hpp"

#include "ddmr/io/atomic_file.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

namespace {

/// Agreement the re-simulated optimum must reach (the contract), relative.
constexpr double kResimTolerance = 1e-3;

double objective_eta(const Scenario& s) {
  switch (s.optimize.objective) {
    case OptimizeObjective::net: return 1.0;
    case OptimizeObjective::drawn: return 0.0;
    case OptimizeObjective::source:
      return s.robot.driver.regeneration ? s.supply.regen_efficiency : 0.0;
  }
  return 1.0;
}

/// Keeps every row, for the figures and the peak voltage.
class RowSink : public SampleSink {
 public:
  void on_sample(const Sample& s) override { rows.push_back(s); }
  std::vector<Sample> rows;
};

/// Simulates a motion scenario (speed control, full model) and sums it up.
/// With a free duration the objective counts electronics.power x duration (`pe_W`, else 0).
ProfileSummary simulate_summary(const Scenario& s, double eta, double pe_W,
                                std::vector<Sample>& rows, const std::string& what) {
  RowSink sink;
  const SimulationResult r = simulate(s, &sink);
  if (r.status == IntegrationStatus::interrupted)
    throw OptimizeInterrupted("interrupted during the full model's run of the " + what);
  if (!r.ok())
    throw InputError(SourcePos{}, "", "the full model's run of the " + what + " failed",
                     "a run that completes", r.failure_cause, r.failure_hint);
  ProfileSummary p;
  p.net_J = r.energy.net_J;
  p.drawn_J = r.energy.drawn_J;
  p.returned_J = r.energy.returned_J;
  p.objective_J = p.drawn_J - eta * p.returned_J;
  if (s.battery && s.optimize.objective == OptimizeObjective::source && r.battery) {
    // the pack's chemical energy, electronics included (docs/models.md, "A battery in the optimizer")
    p.objective_J = r.battery->chemical_energy_J;
    p.chemical_J = r.battery->chemical_energy_J;
    pe_W = 0.0;
  }
  p.peak_current_A = r.peak.current_A;
  if (r.tracking) p.saturated_s = r.tracking->saturated_time_s;
  if (r.power_train) p.current_limited_s = r.power_train->current_limited_s;
  for (const Sample& x : sink.rows)
    p.peak_voltage_V =
        std::max({p.peak_voltage_V, std::abs(x.voltage_right_V), std::abs(x.voltage_left_V)});
  p.duration_s = motion_end_time(s.motion->profile);
  p.objective_J += pe_W * p.duration_s;
  rows = std::move(sink.rows);
  return p;
}

/// The scenario with its trapezoid replaced by this request.
Scenario with_trapezoid(const Scenario& s, const TrapezoidRequest& q) {
  Scenario x = s;
  x.motion->trapezoid = q;
  x.motion->profile = make_trapezoid_motion(q);
  x.simulation.duration = q.start_time + motion_end_time(x.motion->profile);
  x.simulation.duration_given = true;
  return x;
}

double saving(double base, double opt) { return base != 0.0 ? 100.0 * (base - opt) / base : 0.0; }

}  // namespace

SourcePos locate_scenario_key(const std::optional<std::filesystem::path>& file,
                              const std::vector<std::string>& sets, const std::string& key) {
  for (std::size_t i = sets.size(); i-- > 0;) {
    if (sets[i].rfind(key + "=", 0) == 0) return SourcePos{fmt::format("--set #{}", i + 1), 0, 0};
  }
  if (!file) return SourcePos{"command line"};
  std::string why;
  const std::optional<std::string> text = text::read_file(*file, why);
  const std::optional<toml::table> t = text ? try_parse_toml_text(*text, file->string()) : std::nullopt;
  if (t) {
    const toml::node_view<const toml::node> n = t->at_path(key);
    if (n) {
      const toml::source_region& src = n.node()->source();
      return SourcePos{file->string(), static_cast<std::uint32_t>(src.begin.line),
                       static_cast<std::uint32_t>(src.begin.column)};
    }
  }
  // the scenario was read already; a file that changed since is located by name only
  return SourcePos{file->string()};
}

MinEnergyOptions min_energy_options(const Scenario& s) {
  MinEnergyOptions o;
  o.eta = objective_eta(s);
  o.free_duration = s.optimize.free_duration;
  o.electronics_W = s.robot.electronics_power;
  o.voltage_limit = s.supply.voltage;
  o.current_limit = s.robot.driver.current_limit;
  if (s.battery) {
    // the pack supplies the bus: its terminal voltage bounds the driver, and `source` is its
    // chemical energy (docs/models.md, "A battery in the optimizer")
    o.battery = make_battery_model(*s.battery);
    o.chemical = s.optimize.objective == OptimizeObjective::source;
    o.regeneration = s.robot.driver.regeneration;
    if (o.chemical) o.eta = 1.0;
  }
  if (s.motion && s.motion->trapezoid) {
    const TrapezoidRequest& q = *s.motion->trapezoid;
    if (std::isfinite(q.max_speed)) o.max_speed = q.max_speed;
    if (std::isfinite(q.max_accel)) o.max_accel = q.max_accel;
  }
  return o;
}

Move scenario_move(const Scenario& s, const SourcePos& where, const KeyLocator& locate) {
  auto refuse = [&](const std::string& key, const std::string& problem,
                    const std::string& expected, const std::string& got,
                    const std::string& hint = {}) {
    throw InputError(locate ? locate(key) : where, key, problem, expected, got, hint);
  };
  if (!s.motion || !s.motion->trapezoid || !std::holds_alternative<TrapezoidMotion>(s.motion->profile))
    refuse("motion.type", "ddmr optimize needs one trapezoid move", "motion.type = \"trapezoid\"",
           s.motion ? "another motion type" : "voltage inputs",
           "give the move as [motion] type = \"trapezoid\" with distance, angle or radius, and duration");
  if (!std::isfinite(s.motion->trapezoid->duration))
    refuse("motion.duration", "ddmr optimize needs the move's duration",
           "duration and accel_fraction (max_speed and max_accel are then limits)",
           "max_speed and max_accel only",
           "without a duration the trapezoid is already the fastest move within those limits");
  const RobotParams& p = s.robot;
  const TrapezoidMotion& tm = std::get<TrapezoidMotion>(s.motion->profile);
  Move m;
  m.path = tm.path;
  m.target = tm.target;
  m.radius = tm.radius;
  m.duration = tm.t_total;
  m.heading = s.initial.heading;
  // what the flat model cannot take, derived from the drive's terms (optimizer_obstacle)
  const auto [key, why] = optimizer_obstacle(make_drive_model(p), m);
  if (key == "motor.inductance")
    refuse(key, why, "0", fmt::format("{}", p.motor.inductance),
           "the L = 0 optimum is the infimum for L > 0 too (docs/models.md, Minimum-energy motion)");
  if (key == "motor.stribeck_speed")
    refuse(key, why, "0", fmt::format("{}", p.motor.stribeck_speed),
           "Coulomb and static friction without the Stribeck curve are taken");
  if (key == "terrain.slope")
    refuse(key, why, "0 on a rotation or an arc", fmt::format("{}", p.terrain.slope),
           "optimize the straight moves on the slope; a turn on level ground");
  if (!key.empty()) refuse(key, why, "a term the optimizer takes", "this one");
  if (s.motion->trapezoid->start_time != 0.0)
    refuse("motion.start_time", "ddmr optimize takes the move from t = 0", "0",
           fmt::format("{}", s.motion->trapezoid->start_time),
           "a rest before the move costs electronics.power x its length whatever the profile");
  return m;
}

OptimizeRun optimize_scenario(const Scenario& s, const SourcePos& scenario_pos,
                              const SourcePos& duration_pos, const KeyLocator& locate) {
  const Move move = scenario_move(s, scenario_pos, locate);
  const MinEnergyOptions o = min_energy_options(s);
  if (o.free_duration && !(o.electronics_W > 0.0))
    throw InputError(scenario_pos, "optimize.duration",
                     "a free duration needs a cost of time: without electronics the energy falls "
                     "as the duration grows",
                     "electronics.power > 0", fmt::format("{}", o.electronics_W),
                     "set electronics.power, or optimize.duration = \"fixed\"");
  const DriveModel c = make_drive_model(s.robot);
  OptimizeRun r;
  r.eta = o.eta;
  r.optimum = optimize_move(c, move, o);
  const MinEnergyResult& opt = r.optimum;
  if (opt.infeasible) {
    throw InputError(duration_pos, "motion.duration", "the move is infeasible within the limits",
                     fmt::format(">= {:.6g} s (the shortest feasible duration)", opt.shortest_duration_s),
                     fmt::format("{:.6g} s", move.duration),
                     "a longer duration, or higher supply.voltage, driver.current_limit, "
                     "motion.max_speed or motion.max_accel");
  }
  if (!opt.ok)
    throw InputError(scenario_pos, o.free_duration ? "optimize.duration" : "", opt.message,
                     "an optimum", "none");
  r.optimal = {opt.energy.net_J, opt.energy.drawn_J, opt.energy.returned_J, opt.objective_J,
               opt.energy.peak_current_A, opt.energy.peak_voltage_V, opt.duration_s};
  r.optimal.chemical_J = opt.energy.chemical_J;
  r.electronics_J = o.electronics_W * opt.duration_s;
  // the profile in wheel speeds: w_j = g_j v
  for (std::size_t k = 0; k < opt.t.size(); ++k) {
    r.time_s.push_back(opt.t[k]);
    r.wheel_right_radps.push_back(opt.path.g[0] * opt.v[k]);
    r.wheel_left_radps.push_back(opt.path.g[1] * opt.v[k]);
  }
  // the scenario's own trapezoid and the best acceleration fraction (over the optimum's
  // duration), on the full model; with a free duration the objective counts P_e T
  const double pe = o.free_duration ? o.electronics_W : 0.0;
  const TrapezoidRequest q0 = *s.motion->trapezoid;
  TrapezoidRequest q = q0;
  q.start_time = 0.0;
  std::vector<Sample> rows;
  r.trapezoid = simulate_summary(with_trapezoid(s, q), o.eta, pe, r.trapezoid_rows, "scenario's trapezoid");
  const double T = opt.duration_s;
  const std::optional<PackModel> pack = pack_for(o, T);
  const PackModel* pk = pack ? &*pack : nullptr;
  // a trapezoid of fraction f keeps the limits: voltage (the pack's terminal voltage with a
  // battery), current, and its peak speed and acceleration (on the grid and the refined fraction)
  auto feasible = [&](double f, const MoveEnergy& e) {
    const double ta = f * T, vp = opt.path.S / (T - ta);
    return (pk ? e.min_headroom_V >= 0.0 : e.peak_voltage_V <= o.voltage_limit) &&
           (o.current_limit <= 0.0 || e.peak_current_A <= o.current_limit) &&
           (o.max_speed <= 0.0 || vp <= o.max_speed) && (o.max_accel <= 0.0 || vp / ta <= o.max_accel);
  };
  double best_f = 0.0, best = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 100; ++k) {
    const double f = 0.005 * k;
    const MoveEnergy e = trapezoid_energy(opt.path, T, f, pk);
    if (!feasible(f, e)) continue;
    const double val = move_objective(e, o);  // same T: P_e T is the same for all
    if (val < best) {
      best = val;
      best_f = f;
    }
  }
  if (best_f > 0.0) {
    // golden section around the best grid point
    double a = std::max(1e-4, best_f - 0.005), b = std::min(0.5, best_f + 0.005);
    auto val = [&](double f) { return move_objective(trapezoid_energy(opt.path, T, f, pk), o); };
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a), f1 = val(x1), f2 = val(x2);
    for (int it = 0; it < 40; ++it) {
      if (f1 < f2) {
        b = x2; x2 = x1; f2 = f1; x1 = b - gr * (b - a); f1 = val(x1);
      } else {
        a = x1; x1 = x2; f1 = f2; x2 = a + gr * (b - a); f2 = val(x2);
      }
    }
    const double fc = 0.5 * (a + b);
    const MoveEnergy ec = trapezoid_energy(opt.path, T, fc, pk);
    if (feasible(fc, ec) && move_objective(ec, o) < best) best_f = fc;
    r.best_accel_fraction = best_f;
    TrapezoidRequest qb;
    qb.path = q0.path;
    qb.target = q0.target;
    qb.radius = q0.radius;
    qb.duration = T;
    qb.accel_fraction = best_f;
    qb.max_speed = qb.max_accel = std::numeric_limits<double>::quiet_NaN();
    r.best_trapezoid = simulate_summary(with_trapezoid(s, qb), o.eta, pe, rows, "best trapezoid");
  } else {
    r.warnings.push_back("no trapezoid of this move keeps the limits: best_trapezoid is left out");
  }
  // the optimum as a wheel table, followed by the full model under speed control
  Scenario w = s;
  TableMotion tm;
  tm.columns = TableColumns::wheel_speeds;
  tm.first = make_cubic_spline(r.time_s, r.wheel_right_radps);
  tm.second = make_cubic_spline(r.time_s, r.wheel_left_radps);
  w.motion->trapezoid.reset();
  w.motion->points.clear();
  for (std::size_t k = 0; k < r.time_s.size(); ++k)
    w.motion->points.push_back({r.time_s[k], r.wheel_right_radps[k], r.wheel_left_radps[k]});
  w.motion->profile = tm;
  w.simulation.duration = T;
  w.simulation.duration_given = true;
  r.resimulated = simulate_summary(w, o.eta, pe, r.optimal_rows, "optimal profile");
  r.resimulated_relative_difference =
      (r.resimulated.objective_J - r.optimal.objective_J) / std::abs(r.optimal.objective_J);
  if (!(std::abs(r.resimulated_relative_difference) <= kResimTolerance))
    r.warnings.push_back(fmt::format(
        "the full model re-simulating the optimal profile gives {:.6g} J, the optimizer {:.6g} J "
        "({:+.3g} %, more than 0.1 %)",
        r.resimulated.objective_J, r.optimal.objective_J, 100.0 * r.resimulated_relative_difference));
  auto limits_text = [&s](const ProfileSummary& p) {
    std::string t;
    if (p.saturated_s > 0.0)
      t += fmt::format("saturated at {} for {:.3g} s",
                       s.battery ? "the pack's terminal voltage" : "supply.voltage", p.saturated_s);
    if (p.current_limited_s > 0.0)
      t += fmt::format("{}held at driver.current_limit for {:.3g} s", t.empty() ? "" : ", ",
                       p.current_limited_s);
    return t;
  };
  if (!r.trapezoid.within_limits())
    r.warnings.push_back(fmt::format(
        "the scenario's trapezoid breaks the limits ({}): the full model did not make that move, "
        "so no saving is reported against it",
        limits_text(r.trapezoid)));
  if (!r.resimulated.within_limits())
    r.warnings.push_back(fmt::format(
        "the full model re-simulating the optimal profile was {}: the speed controller's "
        "transients need more than the optimizer's limits allow",
        limits_text(r.resimulated)));
  if (!s.robot.driver.regeneration && s.optimize.objective == OptimizeObjective::net)
    r.warnings.push_back(
        "driver.regeneration = false: the braking energy that the net objective credits goes to "
        "the brake resistor; objective \"drawn\" minimises what the supply pays");
  r.saving_trapezoid_percent = saving(r.trapezoid.objective_J, r.optimal.objective_J);
  if (best_f > 0.0)
    r.saving_best_trapezoid_percent = saving(r.best_trapezoid.objective_J, r.optimal.objective_J);
  return r;
}

namespace {

nlohmann::json profile_json(const ProfileSummary& p) {
  return {{"net_J", p.net_J},
          {"drawn_J", p.drawn_J},
          {"returned_J", p.returned_J},
          {"objective_J", p.objective_J},
          {"peak_current_A", p.peak_current_A},
          {"peak_voltage_V", p.peak_voltage_V},
          {"duration_s", p.duration_s},
          {"saturated_s", p.saturated_s},
          {"current_limited_s", p.current_limited_s},
          {"chemical_J", p.chemical_J}};
}

const char* objective_name(OptimizeObjective o) {
  switch (o) {
    case OptimizeObjective::net: return "net";
    case OptimizeObjective::drawn: return "drawn";
    case OptimizeObjective::source: return "source";
  }
  return "net";
}

}  // namespace

nlohmann::json optimize_summary_json(const Scenario& s, const OptimizeRun& r) {
  nlohmann::json j;
  j["objective"] = objective_name(s.optimize.objective);
  j["duration"] = s.optimize.free_duration ? "free" : "fixed";
  j["regen_credit"] = r.eta;
  j["method"] = r.optimum.method;
  j["intervals"] = r.optimum.intervals;
  j["iterations"] = r.optimum.iterations;
  j["shortest_duration_s"] = r.optimum.shortest_duration_s;
  // a saving against a run that broke the limits would compare with a move that was not made
  const nlohmann::json saving_trapezoid =
      r.trapezoid.within_limits() ? nlohmann::json(r.saving_trapezoid_percent) : nlohmann::json(nullptr);
  nlohmann::json opt = profile_json(r.optimal);
  opt["electronics_J"] = r.electronics_J;
  if (r.optimum.closed_form) opt["lambda_per_s"] = r.optimum.closed_form->lambda;
  j["optimal"] = opt;
  j["trapezoid"] = profile_json(r.trapezoid);
  if (r.best_accel_fraction > 0.0) {
    nlohmann::json b = profile_json(r.best_trapezoid);
    b["accel_fraction"] = r.best_accel_fraction;
    j["best_trapezoid"] = b;
    j["saving_percent"] = {{"trapezoid", saving_trapezoid},
                           {"best_trapezoid", r.saving_best_trapezoid_percent}};
  } else {
    j["saving_percent"] = {{"trapezoid", saving_trapezoid}};
  }
  nlohmann::json rs = profile_json(r.resimulated);
  rs["relative_difference"] = r.resimulated_relative_difference;
  rs["agrees"] = std::abs(r.resimulated_relative_difference) <= kResimTolerance;
  j["resimulated"] = rs;
  j["warnings"] = r.warnings;
  return j;
}

std::string optimize_profile_csv(const OptimizeRun& r) {
  std::string out = "time_s,wheel_speed_right_radps,wheel_speed_left_radps\n";
  for (std::size_t k = 0; k < r.time_s.size(); ++k)
    out += fmt::format("{:.17g},{:.17g},{:.17g}\n", r.time_s[k], r.wheel_right_radps[k],
                       r.wheel_left_radps[k]);
  return out;
}

void write_optimize_outputs(const Scenario& s, const OptimizeRun& r,
                            const std::filesystem::path& dir) {
  prepare_output_dir(dir);
  AtomicFile profile(dir / "profile.csv"), summary(dir / "summary.json"),
      scenario(dir / "scenario.toml");
  profile.write(optimize_profile_csv(r));
  summary.write(optimize_summary_json(s, r).dump(2) + "\n");
  scenario.write(scenario_to_toml(s));
  profile.commit();
  summary.commit();
  scenario.commit();
}

std::string optimize_human_summary(const OptimizeRun& r) {
  std::string out;
  out += fmt::format("minimum-energy move ({}), duration {:.6g} s (shortest feasible {:.6g} s)\n",
                     r.optimum.method, r.optimal.duration_s, r.optimum.shortest_duration_s);
  auto line = [&](const char* name, const ProfileSummary& p) {
    out += fmt::format("  {:<16} objective {:10.4f} J   net {:10.4f} J   drawn {:10.4f} J   "
                       "peak {:6.3f} A {:6.3f} V\n",
                       name, p.objective_J, p.net_J, p.drawn_J, p.peak_current_A, p.peak_voltage_V);
  };
  line("optimal", r.optimal);
  line("resimulated", r.resimulated);
  line("trapezoid", r.trapezoid);
  if (r.best_accel_fraction > 0.0) line("best trapezoid", r.best_trapezoid);
  if (r.trapezoid.within_limits())
    out += fmt::format("  saving {:.3f} % against the trapezoid", r.saving_trapezoid_percent);
  else
    out += "  no saving against the trapezoid (it broke the limits)";
  if (r.best_accel_fraction > 0.0)
    out += fmt::format(", {:.3f} % against the best trapezoid (accel_fraction {:.4f})",
                       r.saving_best_trapezoid_percent, r.best_accel_fraction);
  out += fmt::format("\n  re-simulated by the full model: {:+.2e} relative\n",
                     r.resimulated_relative_difference);
  return out;
}

}  // namespace ddmr
