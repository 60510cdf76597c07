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
  if (r.battery) p.chemical_J = r.battery->chemical_energy_J;
  if (s.battery && s.optimize.objective == OptimizeObjective::source && r.battery) {
    // the pack's chemical energy, electronics included (docs/models.md, "A battery in the optimizer")
    p.objective_J = r.battery->chemical_energy_J;
    pe_W = 0.0;
  }
  p.peak_current_A = r.peak.current_A;
  if (r.tracking) {
    p.saturated_s = r.tracking->saturated_time_s;
    p.max_tracking_error_radps = r.tracking->max_wheel_speed_error_radps;
  }
  if (r.power_train) p.current_limited_s = r.power_train->current_limited_s;
  if (r.battery && r.battery->cutoff_time_s) p.cutoff_s = *r.battery->cutoff_time_s;
  for (const Sample& x : sink.rows)
    p.peak_voltage_V =
        std::max({p.peak_voltage_V, std::abs(x.voltage_right_V), std::abs(x.voltage_left_V)});
  p.duration_s = motion_end_time(s.motion->profile);
  p.objective_J += pe_W * p.duration_s;
  rows = std::move(sink.rows);
  return p;
}

/// 100 (base - opt) / |base|: positive when the optimum costs less, whatever the sign of the
/// energies (downhill a net objective is negative).
double saving(double base, double opt) {
  return base != 0.0 ? 100.0 * (base - opt) / std::abs(base) : 0.0;
}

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

namespace {

/// The move of one trapezoid request, its heading at the start given; refusals at `key`.
PlannedMove plan_move(const Scenario& s, const TrapezoidRequest& q, const std::string& key,
                      double heading, const SourcePos& where, const KeyLocator& locate) {
  auto refuse = [&](const std::string& k, const std::string& problem, const std::string& expected,
                    const std::string& got, const std::string& hint = {}) {
    // a key the file does not give (a move's missing duration): the move's own table
    SourcePos at = locate ? locate(k) : where;
    if (locate && at.line == 0 && k.rfind(key + ".", 0) == 0) at = locate(key);
    throw InputError(at, k, problem, expected, got, hint);
  };
  if (!std::isfinite(q.duration))
    refuse(key + ".duration", "ddmr optimize needs the move's duration",
           "duration and accel_fraction (max_speed and max_accel are then limits)",
           "max_speed and max_accel only",
           "without a duration the trapezoid is already the fastest move within those limits");
  const TrapezoidMotion tm = make_trapezoid_motion(q);
  PlannedMove pm;
  pm.key = key;
  pm.request = q;
  pm.rest_s = q.start_time;
  pm.move.path = tm.path;
  pm.move.target = tm.target;
  pm.move.radius = tm.radius;
  pm.move.duration = tm.t_total;
  pm.move.heading = heading;
  // what the flat model cannot take, derived from the drive's terms (optimizer_obstacle)
  const RobotParams& p = s.robot;
  const auto [k, why] = optimizer_obstacle(make_drive_model(p), pm.move);
  if (k == "motor.inductance")
    refuse(k, why, "0", fmt::format("{}", p.motor.inductance),
           "the L = 0 optimum is the infimum for L > 0 too (docs/models.md, Minimum-energy motion)");
  if (k == "motor.stribeck_speed")
    refuse(k, why, "0", fmt::format("{}", p.motor.stribeck_speed),
           "Coulomb and static friction without the Stribeck curve are taken");
  if (k == "terrain.slope")
    refuse(k, why, "0 on a rotation or an arc", fmt::format("{}", p.terrain.slope),
           "optimize the straight moves on the slope; a turn on level ground");
  if (!k.empty()) refuse(k, why, "a term the optimizer takes", "this one");
  return pm;
}

/// The heading after a move: a rotation turns by its angle, an arc by distance / radius.
double heading_after(const Move& m) {
  switch (m.path) {
    case PathKind::straight: return m.heading;
    case PathKind::rotate: return m.heading + m.target;
    case PathKind::arc: return m.heading + m.target / m.radius;
  }
  return m.heading;
}

/// The options of one move: the scenario's, with the move's own speed and acceleration limits.
MinEnergyOptions move_options(const Scenario& s, const TrapezoidRequest& q) {
  MinEnergyOptions o = min_energy_options(s);
  o.max_speed = std::isfinite(q.max_speed) ? q.max_speed : 0.0;
  o.max_accel = std::isfinite(q.max_accel) ? q.max_accel : 0.0;
  return o;
}

/// A [motion] of these requests: one trapezoid, or a sequence.
MotionSpec motion_of(const std::vector<TrapezoidRequest>& q) {
  MotionSpec m;
  if (q.size() == 1) {
    m.trapezoid = q.front();
    m.profile = make_trapezoid_motion(q.front());
  } else {
    m.moves = q;
    m.profile = make_sequence_motion(q);
  }
  return m;
}

/// The scenario with its motion replaced by these requests, run to their end.
Scenario with_moves(const Scenario& s, const std::vector<TrapezoidRequest>& q) {
  Scenario x = s;
  x.motion = motion_of(q);
  x.simulation.duration = motion_end_time(x.motion->profile);
  x.simulation.duration_given = true;
  return x;
}

}  // namespace

std::vector<PlannedMove> scenario_moves(const Scenario& s, const SourcePos& where,
                                        const KeyLocator& locate) {
  const bool trapezoid = s.motion && s.motion->trapezoid &&
                         std::holds_alternative<TrapezoidMotion>(s.motion->profile);
  const bool sequence = s.motion && std::holds_alternative<SequenceMotion>(s.motion->profile) &&
                        !s.motion->moves.empty();
  if (!trapezoid && !sequence)
    throw InputError(locate ? locate("motion.type") : where, "motion.type",
                     "ddmr optimize needs trapezoid moves",
                     "motion.type = \"trapezoid\" or \"sequence\"",
                     s.motion ? "another motion type" : "voltage inputs",
                     "give the move as [motion] type = \"trapezoid\" with distance, angle or "
                     "radius, and duration (or a sequence of such moves)");
  std::vector<PlannedMove> out;
  double heading = s.initial.heading;
  if (trapezoid) {
    out.push_back(plan_move(s, *s.motion->trapezoid, "motion", heading, where, locate));
    return out;
  }
  for (std::size_t k = 0; k < s.motion->moves.size(); ++k) {
    out.push_back(plan_move(s, s.motion->moves[k], fmt::format("motion.moves[{}]", k), heading,
                            where, locate));
    heading = heading_after(out.back().move);
  }
  return out;
}

Move scenario_move(const Scenario& s, const SourcePos& where, const KeyLocator& locate) {
  return scenario_moves(s, where, locate).front().move;
}

OptimizeRun optimize_scenario(const Scenario& s, const SourcePos& scenario_pos,
                              const SourcePos& duration_pos, const KeyLocator& locate) {
  const std::vector<PlannedMove> plan = scenario_moves(s, scenario_pos, locate);
  const MinEnergyOptions o = min_energy_options(s);
  if (o.free_duration && !(o.electronics_W > 0.0))
    throw InputError(locate ? locate("optimize.duration") : scenario_pos, "optimize.duration",
                     "a free duration needs a cost of time: without electronics the energy falls "
                     "as the duration grows",
                     "electronics.power > 0", fmt::format("{}", o.electronics_W),
                     "set electronics.power, or optimize.duration = \"fixed\"");
  const DriveModel c = make_drive_model(s.robot);
  const bool one = plan.size() == 1;
  OptimizeRun r;
  r.eta = o.eta;
  // each move from rest to rest, independently (docs/models.md, "Sequences")
  for (const PlannedMove& pm : plan) {
    const MinEnergyOptions om = move_options(s, pm.request);
    MinEnergyResult opt = optimize_move(c, pm.move, om);
    if (opt.infeasible) {
      const std::string key = pm.key + ".duration";
      throw InputError(one ? duration_pos : (locate ? locate(key) : scenario_pos), key,
                       "the move is infeasible within the limits",
                       fmt::format(">= {:.6g} s (the shortest feasible duration)", opt.shortest_duration_s),
                       fmt::format("{:.6g} s", pm.move.duration),
                       s.battery ? "a longer duration, or a fuller pack (battery.initial_soc, "
                                   "its terminal voltage and cutoff bound the motors), higher "
                                   "driver.current_limit, motion.max_speed or motion.max_accel"
                                 : "a longer duration, or higher supply.voltage, "
                                   "driver.current_limit, motion.max_speed or motion.max_accel");
    }
    if (!opt.ok)
      throw InputError(scenario_pos, o.free_duration ? "optimize.duration" : "",
                       one ? opt.message : pm.key + ": " + opt.message, "an optimum", "none");
    r.moves.push_back(std::move(opt));
    r.rests_s.push_back(pm.rest_s);
  }
  r.optimum = r.moves.front();
  // the optimal energies: the moves' sums; the rests cost their electronics (with a free
  // duration, or inside the pack's chemical energy), whatever the profile
  double total_T = 0.0;
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const MinEnergyResult& m = r.moves[k];
    const double rest = r.rests_s[k];
    r.optimal.net_J += m.energy.net_J;
    r.optimal.drawn_J += m.energy.drawn_J;
    r.optimal.returned_J += m.energy.returned_J;
    r.optimal.objective_J += m.objective_J;
    r.optimal.chemical_J += m.energy.chemical_J;
    r.optimal.peak_current_A = std::max(r.optimal.peak_current_A, m.energy.peak_current_A);
    r.optimal.peak_voltage_V = std::max(r.optimal.peak_voltage_V, m.energy.peak_voltage_V);
    if (rest > 0.0) {
      if (o.battery && o.chemical) {
        const double rest_chem = rest * pack_for(o, rest)->chemical_power(0.0);
        r.optimal.objective_J += rest_chem;
        r.optimal.chemical_J += rest_chem;
      } else if (o.free_duration) {
        r.optimal.objective_J += o.electronics_W * rest;
      }
    }
    total_T += rest + m.duration_s;
  }
  r.optimal.duration_s = total_T;
  r.electronics_J = o.electronics_W * total_T;
  // the profile in wheel speeds (w_j = g_j v), the rests at zero between the moves
  double t0 = 0.0;
  auto row = [&](double t, double wr, double wl) {
    if (!r.time_s.empty() && t <= r.time_s.back()) return;  // a move's first row is the rest's last
    r.time_s.push_back(t);
    r.wheel_right_radps.push_back(wr);
    r.wheel_left_radps.push_back(wl);
  };
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const MinEnergyResult& m = r.moves[k];
    row(t0, 0.0, 0.0);
    t0 += r.rests_s[k];
    for (std::size_t i = 0; i < m.t.size(); ++i)
      row(t0 + m.t[i], m.path.g[0] * m.v[i], m.path.g[1] * m.v[i]);
    t0 += m.duration_s;
  }
  // the scenario's own moves and the best acceleration fraction of each (over the optimum's
  // duration), on the full model; with a free duration the objective counts P_e T
  const double pe = o.free_duration ? o.electronics_W : 0.0;
  std::vector<TrapezoidRequest> given, best;
  for (const PlannedMove& pm : plan) given.push_back(pm.request);
  r.trapezoid = simulate_summary(with_moves(s, given), o.eta, pe, r.trapezoid_rows, "scenario's trapezoid");
  std::vector<Sample> rows;
  bool all_best = true;
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const MinEnergyResult& opt = r.moves[k];
    const MinEnergyOptions om = move_options(s, plan[k].request);
    const double T = opt.duration_s;
    const std::optional<PackModel> pack = pack_for(om, T);
    const PackModel* pk = pack ? &*pack : nullptr;
    // a trapezoid of fraction f keeps the limits: voltage (the pack's terminal voltage with a
    // battery), current, and its peak speed and acceleration (on the grid and the refined fraction)
    auto feasible = [&](double f, const MoveEnergy& e) {
      const double ta = f * T, vp = opt.path.S / (T - ta);
      return (pk ? e.min_headroom_V >= 0.0 : e.peak_voltage_V <= om.voltage_limit) &&
             (om.current_limit <= 0.0 || e.peak_current_A <= om.current_limit) &&
             (om.max_speed <= 0.0 || vp <= om.max_speed) &&
             (om.max_accel <= 0.0 || vp / ta <= om.max_accel);
    };
    double best_f = 0.0, best_val = std::numeric_limits<double>::infinity();
    for (int i = 1; i <= 100; ++i) {
      const double f = 0.005 * i;
      const MoveEnergy e = trapezoid_energy(opt.path, T, f, pk);
      if (!feasible(f, e)) continue;
      const double val = move_objective(e, om);  // same T: P_e T is the same for all
      if (val < best_val) {
        best_val = val;
        best_f = f;
      }
    }
    if (best_f > 0.0) {
      // golden section around the best grid point
      double a = std::max(1e-4, best_f - 0.005), b = std::min(0.5, best_f + 0.005);
      auto val = [&](double f) { return move_objective(trapezoid_energy(opt.path, T, f, pk), om); };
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
      if (feasible(fc, ec) && move_objective(ec, om) < best_val) best_f = fc;
    } else {
      all_best = false;
    }
    r.best_accel_fractions.push_back(best_f);
    TrapezoidRequest qb;
    qb.path = plan[k].request.path;
    qb.target = plan[k].request.target;
    qb.radius = plan[k].request.radius;
    qb.duration = T;
    qb.accel_fraction = best_f;
    qb.start_time = plan[k].rest_s;
    qb.max_speed = qb.max_accel = std::numeric_limits<double>::quiet_NaN();
    best.push_back(qb);
  }
  if (all_best) {
    r.best_accel_fraction = r.best_accel_fractions.front();
    r.best_trapezoid = simulate_summary(with_moves(s, best), o.eta, pe, rows, "best trapezoid");
  } else {
    r.best_accel_fraction = 0.0;
    r.warnings.push_back(one ? "no trapezoid of this move keeps the limits: best_trapezoid is left out"
                             : "a move has no trapezoid that keeps the limits: best_trapezoid is left out");
  }
  // the optimum as a wheel table, followed by the full model under speed control
  Scenario w = s;
  TableMotion tm;
  tm.columns = TableColumns::wheel_speeds;
  tm.first = make_cubic_spline(r.time_s, r.wheel_right_radps);
  tm.second = make_cubic_spline(r.time_s, r.wheel_left_radps);
  w.motion->trapezoid.reset();
  w.motion->moves.clear();
  w.motion->points.clear();
  for (std::size_t k = 0; k < r.time_s.size(); ++k)
    w.motion->points.push_back({r.time_s[k], r.wheel_right_radps[k], r.wheel_left_radps[k]});
  w.motion->profile = tm;
  w.simulation.duration = total_T;
  w.simulation.duration_given = true;
  r.resimulated = simulate_summary(w, o.eta, pe, r.optimal_rows, "optimal profile");
  r.resimulated_relative_difference =
      (r.resimulated.objective_J - r.optimal.objective_J) / std::abs(r.optimal.objective_J);
  if (!(std::abs(r.resimulated_relative_difference) <= kResimTolerance)) {
    // the motors' energy in the rests, where the optimizer's profile is at rest: the speed
    // controller's integral can hold a current against static friction (the wheels in stick)
    double rest_J = 0.0, t0 = 0.0;
    for (std::size_t k = 0; k < r.moves.size(); ++k) {
      const double a = t0, b = t0 + r.rests_s[k];
      for (std::size_t i = 1; i < r.optimal_rows.size(); ++i) {
        const Sample& p = r.optimal_rows[i - 1];
        const Sample& q = r.optimal_rows[i];
        if (p.time_s >= a && q.time_s <= b && b > a)
          rest_J += 0.5 * (p.power_W + q.power_W) * (q.time_s - p.time_s);
      }
      t0 = b + r.moves[k].duration_s;
    }
    std::string why;
    if (rest_J > 0.0)
      why = fmt::format("; {:.4g} J of it is the motors' during the rests, where the speed "
                        "controller holds a current against static friction (the wheels in stick)",
                        rest_J);
    // the controller's feedforward is the paper's mixed model: the power train's terms are left
    // to its PI part, which tracks the profile only approximately
    if (r.resimulated.max_tracking_error_radps > 1e-4)
      why += fmt::format("; the full model's speed controller followed the profile to {:.3g} rad/s "
                         "(its feedforward leaves the power train to the PI part)",
                         r.resimulated.max_tracking_error_radps);
    r.warnings.push_back(fmt::format(
        "the full model re-simulating the optimal profile gives {:.6g} J, the optimizer {:.6g} J "
        "({:+.3g} %, more than 0.1 %){}",
        r.resimulated.objective_J, r.optimal.objective_J, 100.0 * r.resimulated_relative_difference,
        why));
  }
  auto limits_text = [&s](const ProfileSummary& p) {
    std::string t;
    if (p.saturated_s > 0.0)
      t += fmt::format("saturated at {} for {:.3g} s",
                       s.battery ? "the pack's terminal voltage" : "supply.voltage", p.saturated_s);
    if (p.current_limited_s > 0.0)
      t += fmt::format("{}held at driver.current_limit for {:.3g} s", t.empty() ? "" : ", ",
                       p.current_limited_s);
    if (p.cutoff_s >= 0.0)
      t += fmt::format("{}the pack reached its cutoff (or emptied) at {:.4g} s", t.empty() ? "" : ", ",
                       p.cutoff_s);
    return t;
  };
  if (!r.trapezoid.within_limits())
    r.warnings.push_back(fmt::format(
        "the scenario's trapezoid breaks the limits ({}): the full model did not make that move, "
        "so no saving is reported against it",
        limits_text(r.trapezoid)));
  if (r.resimulated.cutoff_s >= 0.0)
    r.warnings.push_back(fmt::format(
        "the pack reached its cutoff (or emptied) at {:.4g} s of the full model's run of the "
        "optimal profile: from battery.initial_soc = {:.4g} it cannot supply this move (the "
        "optimizer's quasi-static pack has no cutoff), so none of these energies is the move's",
        r.resimulated.cutoff_s, s.battery ? s.battery->initial_soc : 0.0));
  else if (!r.resimulated.within_limits())
    r.warnings.push_back(fmt::format(
        "the full model re-simulating the optimal profile was {}: the speed controller's "
        "transients need more than the optimizer's limits allow",
        limits_text(r.resimulated)));
  if (!s.robot.driver.regeneration && s.optimize.objective == OptimizeObjective::net)
    r.warnings.push_back(
        "driver.regeneration = false: the braking energy that the net objective credits goes to "
        "the brake resistor; objective \"drawn\" minimises what the supply pays");
  r.saving_trapezoid_percent = saving(r.trapezoid.objective_J, r.optimal.objective_J);
  if (all_best)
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
          {"cutoff_s", p.cutoff_s >= 0.0 ? nlohmann::json(p.cutoff_s) : nlohmann::json(nullptr)},
          {"max_tracking_error_radps", p.max_tracking_error_radps},
          {"chemical_J", p.chemical_J != 0.0 ? nlohmann::json(p.chemical_J) : nlohmann::json(nullptr)}};
}

std::string method_of(const OptimizeRun& r) {
  for (const MinEnergyResult& m : r.moves)
    if (m.method != "closed_form") return m.method;
  return r.moves.empty() ? r.optimum.method : "closed_form";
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
  // with a pack and objective source the pack's own laws price what returns: no credit applies
  j["regen_credit"] = s.battery && s.optimize.objective == OptimizeObjective::source
                          ? nlohmann::json(nullptr)
                          : nlohmann::json(r.eta);
  // a sequence: collocation if any move needed it, the meshes and iterations summed, the
  // shortest duration of the whole with its rests
  j["method"] = method_of(r);
  int intervals = 0, iterations = 0;
  double shortest = 0.0;
  for (std::size_t k = 0; k < r.moves.size(); ++k) {
    intervals += r.moves[k].intervals;
    iterations += r.moves[k].iterations;
    shortest += r.moves[k].shortest_duration_s + r.rests_s[k];
  }
  j["intervals"] = intervals;
  j["iterations"] = iterations;
  j["shortest_duration_s"] = shortest;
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
  // each move's own optimum (one entry for a trapezoid; a sequence's moves in order)
  nlohmann::json moves = nlohmann::json::array();
  for (std::size_t k = 0; k < r.moves.size(); ++k) {
    const MinEnergyResult& m = r.moves[k];
    nlohmann::json e = {{"method", m.method},
                        {"rest_s", r.rests_s[k]},
                        {"duration_s", m.duration_s},
                        {"shortest_duration_s", m.shortest_duration_s},
                        {"intervals", m.intervals},
                        {"iterations", m.iterations},
                        {"net_J", m.energy.net_J},
                        {"drawn_J", m.energy.drawn_J},
                        {"returned_J", m.energy.returned_J},
                        {"objective_J", m.objective_J},
                        {"chemical_J", m.energy.chemical_J != 0.0 ? nlohmann::json(m.energy.chemical_J)
                                                                  : nlohmann::json(nullptr)},
                        {"peak_current_A", m.energy.peak_current_A},
                        {"peak_voltage_V", m.energy.peak_voltage_V},
                        {"best_accel_fraction", k < r.best_accel_fractions.size()
                                                    ? nlohmann::json(r.best_accel_fractions[k])
                                                    : nlohmann::json(nullptr)}};
    moves.push_back(e);
  }
  j["moves"] = moves;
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
  if (r.moves.size() > 1) {
    out += fmt::format("minimum-energy moves ({} moves, {}), duration {:.6g} s with the rests\n",
                       r.moves.size(), method_of(r), r.optimal.duration_s);
    for (std::size_t k = 0; k < r.moves.size(); ++k)
      out += fmt::format("  move {}: rest {:.6g} s, {:.6g} s (shortest feasible {:.6g} s), {}, "
                         "objective {:.4f} J\n",
                         k, r.rests_s[k], r.moves[k].duration_s, r.moves[k].shortest_duration_s,
                         r.moves[k].method, r.moves[k].objective_J);
  } else {
    out += fmt::format("minimum-energy move ({}), duration {:.6g} s (shortest feasible {:.6g} s)\n",
                       r.optimum.method, r.optimal.duration_s, r.optimum.shortest_duration_s);
  }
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
  if (r.best_accel_fraction > 0.0 && r.moves.size() > 1)
    out += fmt::format(", {:.3f} % against the best trapezoids (each move's accel_fraction in "
                       "summary.json, moves[].best_accel_fraction)",
                       r.saving_best_trapezoid_percent);
  else if (r.best_accel_fraction > 0.0)
    out += fmt::format(", {:.3f} % against the best trapezoid (accel_fraction {:.4f})",
                       r.saving_best_trapezoid_percent, r.best_accel_fraction);
  out += fmt::format("\n  re-simulated by the full model: {:+.2e} relative\n",
                     r.resimulated_relative_difference);
  return out;
}

}  // namespace ddmr
