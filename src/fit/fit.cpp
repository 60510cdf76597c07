#include "ddmr/fit/fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/model/steady_state.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Above this |correlation| two parameters are reported as not separable by the data.
constexpr double kCorrelationLimit = 0.99;
/// Above this condition number of the column-scaled Jacobian the fit is reported as ill-posed: a
/// relative change of 1e-8 in the data (double rounding of a typical log) moves the parameters by
/// about 1e-8 * cond, i.e. more than 1 % beyond 1e6.
constexpr double kConditionLimit = 1e6;

/// Rows of a simulation, kept for interpolation at the measured times.
class RowsSink final : public SampleSink {
 public:
  std::vector<Sample> rows;
  void on_sample(const Sample& s) override { rows.push_back(s); }
};

/// The value of one output column in a simulated row.
double sample_value(const Sample& s, const std::string& column) {
  const SampleColumn* c = find_sample_column(column);
  return c ? s.*(c->field) : kNaN;
}

/// Linear interpolation of the rows' column at times `t` (shifted to the run's clock).
void interpolate(const std::vector<Sample>& rows, const std::vector<double>& t, double t0,
                 const std::string& column, std::vector<double>& out) {
  out.resize(t.size());
  std::size_t j = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double tk = t[k] - t0;
    while (j + 2 < rows.size() && rows[j + 1].time_s < tk) ++j;
    const Sample& a = rows[j];
    const Sample& b = rows[std::min(j + 1, rows.size() - 1)];
    const double va = sample_value(a, column), vb = sample_value(b, column);
    const double span = b.time_s - a.time_s;
    const double u = span > 0.0 ? std::clamp((tk - a.time_s) / span, 0.0, 1.0) : 0.0;
    out[k] = va + u * (vb - va);
  }
}

/// Sets a parameter's value on every key tied to it, clamped into the key's domain (Ceres' numeric
/// differentiation may step just past a bound the solver itself respects).
void set_parameter(Scenario& s, const FitParameter& p, double v) {
  for (const std::string& key : p.keys) {
    const ScenarioKey* k = find_scenario_key(key);
    double x = v;
    if (k->domain == KeyDomain::nonnegative) x = std::max(x, 0.0);
    if (k->domain == KeyDomain::positive) x = std::max(x, 1e-12);
    if (k->domain == KeyDomain::efficiency || k->domain == KeyDomain::unit_interval)
      x = std::clamp(x, 1e-12, 1.0);
    k->set(s, x);
  }
}

/// The model's outputs of one file.
bool predict_file(const Scenario& s, const MeasuredData& d,
                  std::vector<std::vector<double>>& out) {
  const auto cols = d.output_columns();
  out.assign(cols.size(), {});
  if (d.kind == DataKind::timeseries) {
    const Scenario run = timeseries_scenario(s, d);
    RowsSink sink;
    sink.rows.reserve(d.rows() + 2);
    RunOptions o;
    o.stop = nullptr;
    const SimulationResult r = simulate(run, &sink, o);
    if (!r.ok() || sink.rows.empty()) return false;
    const auto& t = d.values[d.column("time_s")];
    for (std::size_t c = 0; c < cols.size(); ++c) interpolate(sink.rows, t, t.front(), cols[c], out[c]);
    return true;
  }
  const DriveModel m = make_drive_model(s.robot);
  const bool power = d.kind == DataKind::steady_power;
  const auto& x = d.values[d.column(power ? "speed_mps" : "wheel_speed_radps")];
  out[0].resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const SteadyStraight st = steady_straight(m, power ? x[k] : x[k] * m.r);
    out[0][k] = power ? st.power_W : st.current_A;
  }
  return true;
}

/// The measured scale s_c of a column: its RMS, or 1 for a column of zeros.
double column_scale(const std::vector<double>& v) {
  double ss = 0.0;
  for (double x : v) ss += x * x;
  const double rms = std::sqrt(ss / static_cast<double>(v.size()));
  return rms > 0.0 ? rms : 1.0;
}

/// One data file's residuals as a Ceres functor over the scaled parameters x_k = value_k / a_k.
struct FileResiduals {
  const Scenario* base;
  const MeasuredData* data;
  const std::vector<FitParameter>* params;
  std::vector<double> scale;                  ///< a_k
  std::vector<double> col_factor;             ///< w_c / s_c per output column
  std::vector<std::vector<double>> measured;  ///< per output column

  std::size_t count() const { return measured.size() * data->rows(); }

  bool operator()(double const* const* x, double* r) const {
    Scenario s = *base;
    for (std::size_t k = 0; k < params->size(); ++k) set_parameter(s, (*params)[k], x[0][k] * scale[k]);
    std::vector<std::vector<double>> pred;
    try {
      if (!predict_file(s, *data, pred)) return false;
    } catch (const InputError&) {
      return false;  // the step left the keys' joint rules: Ceres shortens it
    }
    std::size_t i = 0;
    for (std::size_t c = 0; c < measured.size(); ++c) {
      for (std::size_t k = 0; k < measured[c].size(); ++k)
        r[i++] = col_factor[c] * (pred[c][k] - measured[c][k]);
    }
    return true;
  }
};

/// The domain's lower and upper bound of a key, in its unit.
std::pair<double, double> domain_bounds(const ScenarioKey& k) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  switch (k.domain) {
    case KeyDomain::positive:
    case KeyDomain::nonnegative:
      return {0.0, inf};
    case KeyDomain::efficiency:
    case KeyDomain::unit_interval:
      return {0.0, 1.0};
    default:
      return {-inf, inf};
  }
}

}  // namespace

std::string FitParameter::name() const { return text::join(keys, "="); }

std::vector<FitParameter> parse_fit_keys(const std::string& arg, const std::string& where) {
  std::vector<FitParameter> out;
  std::vector<std::string> seen;
  std::size_t start = 0;
  while (start <= arg.size()) {
    auto comma = arg.find(',', start);
    if (comma == std::string::npos) comma = arg.size();
    const std::string item = arg.substr(start, comma - start);
    start = comma + 1;
    FitParameter p;
    std::size_t s0 = 0;
    while (s0 <= item.size()) {
      auto eq = item.find('=', s0);
      if (eq == std::string::npos) eq = item.size();
      std::string key = item.substr(s0, eq - s0);
      s0 = eq + 1;
      key.erase(0, key.find_first_not_of(' '));
      key.erase(key.find_last_not_of(' ') + 1);
      const ScenarioKey* k = find_scenario_key(key);
      if (k == nullptr || (k->kind != KeyKind::number && k->kind != KeyKind::optional_number)) {
        const std::string guess = suggest_key(key);
        throw InputError(SourcePos{where}, key.empty() ? "--fit" : key,
                         k ? "not a number key" : "unknown key",
                         "a numeric scenario key such as motor.resistance (ddmr help lists them)",
                         text::in_quotes(key),
                         guess.empty() || guess == key ? std::string()
                                                       : "did you mean " + text::in_quotes(guess) + "?");
      }
      if (key.rfind("simulation.", 0) == 0 || key.rfind("input.", 0) == 0 ||
          key.rfind("control.", 0) == 0) {
        throw InputError(SourcePos{where}, key, "cannot be fitted",
                         "a key of the robot (motor, gear, wheel, chassis, driver, electronics, ...)",
                         text::in_quotes(key), "the data's own voltages and times drive the model");
      }
      if (std::find(seen.begin(), seen.end(), key) != seen.end())
        throw InputError(SourcePos{where}, key, "named twice", "each key once", text::in_quotes(key));
      seen.push_back(key);
      p.keys.push_back(key);
      if (eq == item.size()) break;
    }
    out.push_back(std::move(p));
    if (comma == arg.size()) break;
  }
  return out;
}

Scenario timeseries_scenario(const Scenario& base, const MeasuredData& d) {
  Scenario s = base;
  s.motion.reset();
  const auto& t = d.values[d.column("time_s")];
  const auto& vr = d.values[d.column("voltage_right_V")];
  const auto& vl = d.values[d.column("voltage_left_V")];
  // the voltages piecewise linearly between the samples, as the table signal reads them; a sample
  // that lies on the line through its neighbours (a held voltage, a ramp) is left out: the signal
  // is the same, and the exact path has fewer intervals to solve
  auto table = [&](const std::vector<double>& v) {
    TableSignal sig;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (k > 0 && k + 1 < t.size()) {
        // on the line from the last point kept to the next sample (then so are those skipped
        // since the last kept one)
        const TablePoint& a = sig.points.back();
        const double u = (t[k] - t.front() - a.time) / (t[k + 1] - t.front() - a.time);
        const double on_line = a.value + u * (v[k + 1] - a.value);
        if (v[k] == on_line) continue;  // exactly: a rounded test would change the signal
      }
      sig.points.push_back({t[k] - t.front(), v[k]});
    }
    return sig;
  };
  const TableSignal right = table(vr), left = table(vl);
  s.input_right = right;
  s.input_left = left;
  s.simulation.duration = t.back() - t.front();
  s.simulation.duration_given = true;
  // rows at the log's smallest interval: the interpolation between them is then at most as coarse
  // as the log itself
  double dt = s.simulation.duration;
  for (std::size_t k = 1; k < t.size(); ++k) dt = std::min(dt, t[k] - t[k - 1]);
  s.simulation.output_interval = dt;
  if (d.column("x_m") >= 0) s.initial.x = d.values[d.column("x_m")].front();
  if (d.column("y_m") >= 0) s.initial.y = d.values[d.column("y_m")].front();
  if (d.column("heading_rad") >= 0) s.initial.heading = d.values[d.column("heading_rad")].front();
  return s;
}

bool predict_outputs(const Scenario& s, const std::vector<MeasuredData>& data,
                     std::vector<std::vector<std::vector<double>>>& out) {
  out.assign(data.size(), {});
  for (std::size_t f = 0; f < data.size(); ++f)
    if (!predict_file(s, data[f], out[f])) return false;
  return true;
}

FitResult fit_scenario(const Scenario& base, const std::vector<MeasuredData>& data,
                       const FitSpec& spec) {
  FitResult res;
  res.parameters = spec.parameters;
  const std::size_t n = spec.parameters.size();
  for (const MeasuredData& d : data) {
    if (d.kind != DataKind::timeseries && base.robot.terrain.slope != 0.0) {
      throw InputError(SourcePos{d.file, 0, 0}, "terrain.slope", "a steady-state table needs level ground",
                       "terrain.slope = 0", text::num_text(base.robot.terrain.slope));
    }
  }
  // each weight names a measured column of some file, and is a finite number >= 0
  for (const auto& [col, w] : spec.weights) {
    bool found = false;
    for (const MeasuredData& d : data)
      for (const std::string& c : d.output_columns()) found = found || c == col;
    if (!found)
      throw InputError(SourcePos{"--weight"}, col, "no such output column in the data",
                       "a measured column of a data file", text::in_quotes(col));
    if (!(w >= 0.0) || !std::isfinite(w))
      throw InputError(SourcePos{"--weight"}, col, "not a valid weight", "a finite weight >= 0",
                       text::num_text(w));
  }
  // the scaled parameters x_k = value_k / a_k, a_k = |initial value| (or 1)
  std::vector<double> x(n), scale(n);
  for (std::size_t k = 0; k < n; ++k) {
    FitParameter& p = res.parameters[k];
    p.initial = find_scenario_key(p.keys.front())->get(base);
    scale[k] = std::abs(p.initial) > 0.0 ? std::abs(p.initial) : 1.0;
    x[k] = p.initial / scale[k];
  }
  // every tied key starts at the first key's value
  Scenario start = base;
  for (std::size_t k = 0; k < n; ++k) set_parameter(start, res.parameters[k], res.parameters[k].initial);

  ceres::Problem problem;
  std::vector<const FileResiduals*> files;
  for (const MeasuredData& d : data) {
    auto* f = new FileResiduals{&start, &d, &res.parameters, scale, {}, {}};
    for (const std::string& c : d.output_columns()) {
      const auto& v = d.values[d.column(c)];
      const auto w = spec.weights.find(c);
      const double weight = w == spec.weights.end() ? 1.0 : w->second;
      const double sc = column_scale(v);
      f->measured.push_back(v);
      f->col_factor.push_back(weight / sc);
      res.columns.push_back({d.file, c, v.size(), sc, weight, 0.0, 0.0});
    }
    files.push_back(f);
    res.residuals += f->count();
    auto* cost = new ceres::DynamicNumericDiffCostFunction<FileResiduals, ceres::FORWARD>(f);
    cost->AddParameterBlock(static_cast<int>(n));
    cost->SetNumResiduals(static_cast<int>(f->count()));
    problem.AddResidualBlock(cost, nullptr, x.data());
  }
  for (std::size_t k = 0; k < n; ++k) {
    auto [lo, hi] = domain_bounds(*find_scenario_key(res.parameters[k].keys.front()));
    if (std::isfinite(lo)) problem.SetParameterLowerBound(x.data(), static_cast<int>(k), lo / scale[k]);
    if (std::isfinite(hi)) problem.SetParameterUpperBound(x.data(), static_cast<int>(k), hi / scale[k]);
  }
  {
    // the base values must run: a failure there is the scenario's, not the fit's
    std::vector<std::vector<std::vector<double>>> pred;
    if (!predict_outputs(start, data, pred)) {
      throw InputError(SourcePos{data.front().file, 0, 0}, "", "the model does not run on this data at the start values",
                       "a scenario that `ddmr simulate` runs with these voltages", "a failed simulation",
                       "check the base scenario's values and the data's voltages");
    }
  }
  if (res.residuals <= n) {
    throw InputError(SourcePos{data.front().file, 0, 0}, "--fit", "more parameters than data points",
                     fmt::format("more than {} measured values", n), fmt::format("{}", res.residuals));
  }

  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = spec.max_iterations;
  opt.function_tolerance = 1e-12;
  opt.parameter_tolerance = 1e-12;
  opt.gradient_tolerance = 1e-14;
  opt.num_threads = 2;
  opt.logging_type = ceres::SILENT;
  // a signal ends the solver after the iteration it arrives in (each simulation runs to its end)
  class StopCallback : public ceres::IterationCallback {
   public:
    explicit StopCallback(bool (*stop)()) : stop_(stop) {}
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
      return stop_ != nullptr && stop_() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
    }

   private:
    bool (*stop_)();
  } stop_callback(spec.stop);
  opt.callbacks.push_back(&stop_callback);
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  res.interrupted = spec.stop != nullptr && spec.stop();
  res.iterations = static_cast<int>(summary.iterations.size()) - 1;
  res.initial_cost = summary.initial_cost;
  res.final_cost = summary.final_cost;
  res.converged = summary.termination_type == ceres::CONVERGENCE;
  res.solver_message = summary.message;

  // the Jacobian at the solution, columns scaled to unit norm: its singular values tell whether
  // the data separates the parameters
  double cost = 0.0;
  ceres::CRSMatrix jac;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &jac);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(jac.num_rows, jac.num_cols);
  for (int row = 0; row < jac.num_rows; ++row)
    for (int i = jac.rows[row]; i < jac.rows[row + 1]; ++i) J(row, jac.cols[i]) = jac.values[i];
  for (Eigen::Index c = 0; c < J.cols(); ++c) {
    const double norm = J.col(c).norm();
    if (norm > 0.0) J.col(c) /= norm;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const Eigen::VectorXd sv = svd.singularValues();
  res.condition_number = sv(sv.size() - 1) > 0.0 ? sv(0) / sv(sv.size() - 1)
                                                 : std::numeric_limits<double>::infinity();
  res.rank = 0;
  for (Eigen::Index i = 0; i < sv.size(); ++i) res.rank += sv(i) > sv(0) * 1e-10 ? 1 : 0;

  // covariance of x: (J^T J)^-1 scaled by the residual variance SSR / (m - n)
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = -1;  // a rank-deficient J gives the pseudo-inverse, and a warning below
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
  std::vector<double> cov(n * n, kNaN);
  const bool have_cov = covariance.Compute(blocks, &problem) &&
                        covariance.GetCovarianceBlock(x.data(), x.data(), cov.data());
  const double sigma2 = 2.0 * summary.final_cost / static_cast<double>(res.residuals - n);
  res.correlation.assign(n, std::vector<double>(n, kNaN));
  for (std::size_t a = 0; a < n; ++a) {
    FitParameter& p = res.parameters[a];
    p.value = x[a] * scale[a];
    const auto [lo, hi] = domain_bounds(*find_scenario_key(p.keys.front()));
    p.at_bound = (std::isfinite(lo) && p.value <= lo + 1e-9 * scale[a]) ||
                 (std::isfinite(hi) && p.value >= hi - 1e-9 * scale[a]);
    p.std_error = have_cov && res.rank == static_cast<int>(n)
                      ? scale[a] * std::sqrt(std::max(cov[a * n + a], 0.0) * sigma2)
                      : kNaN;
    for (std::size_t b = 0; b < n; ++b) {
      const double d = std::sqrt(cov[a * n + a] * cov[b * n + b]);
      res.correlation[a][b] = have_cov && d > 0.0 ? cov[a * n + b] / d : kNaN;
    }
  }
  // identifiability: rank, conditioning, correlations
  if (res.rank < static_cast<int>(n)) {
    res.warnings.push_back(fmt::format(
        "the data cannot separate the parameters: the Jacobian has rank {} of {} (a combination "
        "of them changes nothing the data measures); fit fewer keys or add data that moves them "
        "differently (e.g. a time series beside a steady table)",
        res.rank, n));
  } else if (res.condition_number > kConditionLimit) {
    res.warnings.push_back(fmt::format(
        "the data hardly separates the parameters: condition number {:.3g} of the scaled "
        "Jacobian (above {:.0e}); the values are determined only in combination",
        res.condition_number, kConditionLimit));
  }
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      if (std::abs(res.correlation[a][b]) > kCorrelationLimit)
        res.warnings.push_back(fmt::format(
            "{} and {} are correlated {:+.4f} (|r| > {}): the data determines them only together",
            res.parameters[a].name(), res.parameters[b].name(), res.correlation[a][b],
            kCorrelationLimit));
  for (const FitParameter& p : res.parameters)
    if (p.at_bound)
      res.warnings.push_back(fmt::format("{} ended on the bound of its domain ({}): the data asks "
                                         "for less than the model allows",
                                         p.name(), text::num_text(p.value)));
  if (!res.converged)
    res.warnings.push_back("the solver did not converge: " + res.solver_message);

  // the fitted scenario, and the residual RMS of each column before and after
  res.fitted = base;
  for (std::size_t k = 0; k < n; ++k) set_parameter(res.fitted, res.parameters[k], res.parameters[k].value);
  // a steady point is the model's steady state only if the supply and the driver can hold it:
  // the closed form knows no saturation, so a point beyond them is flagged, not silently fitted
  {
    const DriveModel m = make_drive_model(res.fitted.robot);
    for (const MeasuredData& d : data) {
      if (d.kind == DataKind::timeseries) continue;
      const bool power = d.kind == DataKind::steady_power;
      const auto& speeds = d.values[d.column(power ? "speed_mps" : "wheel_speed_radps")];
      std::size_t beyond = 0;
      std::string first;
      for (double xk : speeds) {
        const SteadyStraight st = steady_straight(m, power ? xk : xk * m.r);
        const bool volts = std::abs(st.voltage_V) > res.fitted.supply.voltage;
        const bool amps = m.has_current_limit() && std::abs(st.current_A) > m.current_limit;
        if (!volts && !amps) continue;
        if (beyond++ == 0)
          first = volts ? fmt::format("at {} m/s a motor needs {:.4g} V > supply.voltage {:.4g} V",
                                      text::num_text(st.speed_mps), st.voltage_V,
                                      res.fitted.supply.voltage)
                        : fmt::format("at {} m/s a motor needs {:.4g} A > driver.current_limit {:.4g} A",
                                      text::num_text(st.speed_mps), st.current_A, m.current_limit);
      }
      if (beyond > 0)
        res.warnings.push_back(fmt::format(
            "{}: {} of {} steady points are beyond what the supply and driver can hold at the "
            "fitted values ({}): the model cannot reach them, so they were fitted as if it could",
            d.file, beyond, speeds.size(), first));
    }
  }
  std::vector<std::vector<std::vector<double>>> before, after;
  predict_outputs(start, data, before);
  predict_outputs(res.fitted, data, after);
  std::size_t col = 0;
  for (std::size_t f = 0; f < data.size(); ++f) {
    for (std::size_t c = 0; c < files[f]->measured.size(); ++c, ++col) {
      double s0 = 0.0, s1 = 0.0;
      const auto& m = files[f]->measured[c];
      for (std::size_t k = 0; k < m.size(); ++k) {
        s0 += (before[f][c][k] - m[k]) * (before[f][c][k] - m[k]);
        s1 += (after[f][c][k] - m[k]) * (after[f][c][k] - m[k]);
      }
      res.columns[col].rms_initial = std::sqrt(s0 / static_cast<double>(m.size()));
      res.columns[col].rms = std::sqrt(s1 / static_cast<double>(m.size()));
    }
  }
  return res;
}

std::string fit_summary_text(const FitResult& r) {
  std::string t = fmt::format("fit: {} parameters, {} residuals, {} iterations, cost {:.6g} -> "
                              "{:.6g}{}\n",
                              r.parameters.size(), r.residuals, r.iterations, r.initial_cost,
                              r.final_cost, r.converged ? "" : " (not converged)");
  t += "parameters (value ± standard error; start):\n";
  for (const FitParameter& p : r.parameters) {
    t += fmt::format("  {:<48} {:.8g} ± {:.3g}  ({:.3g} %; start {:.6g}){}\n", p.name(), p.value,
                     p.std_error, 100.0 * p.std_error / std::abs(p.value), p.initial,
                     p.at_bound ? "  at bound" : "");
  }
  if (r.parameters.size() > 1) {
    t += "correlation:\n";
    for (std::size_t a = 0; a < r.parameters.size(); ++a) {
      t += "  ";
      for (std::size_t b = 0; b < r.parameters.size(); ++b) t += fmt::format(" {:+.3f}", r.correlation[a][b]);
      t += "   " + r.parameters[a].name() + "\n";
    }
  }
  t += fmt::format("condition number {:.3g}, rank {} of {}\n", r.condition_number, r.rank,
                   r.parameters.size());
  t += "residual RMS per column (fitted; at the start):\n";
  for (const ColumnFit& c : r.columns)
    t += fmt::format("  {}: {:<24} {:.4g} ({:.3g} % of its RMS; start {:.4g})\n", c.file, c.column,
                     c.rms, 100.0 * c.rms / c.scale, c.rms_initial);
  for (const std::string& w : r.warnings) t += "warning: " + w + "\n";
  return t;
}

}  // namespace ddmr
