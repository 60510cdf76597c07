// `ddmr fit`: scenario keys estimated from measured data by nonlinear least squares (Ceres
// Solver), output error: the model is run on the measured inputs and its outputs are compared
// with the measured ones (docs/fit.md).
//
//   time series:   r = w_c (y_c(t_k; p) - y_c,k) / s_c   y from a simulation driven by the log's
//                                                         voltages (the one simulation kernel)
//   steady state:  r = w_c (P(v_k; p) - P_k) / s_c       P from steady_straight (model layer)
//
// s_c is the RMS of the measured column (columns of different units weigh alike), w_c the user's
// weight. Standard errors are sqrt(diag((J^T J)^-1) * SSR / (m - n)) from ceres::Covariance.
//
// (base scenario, data files, keys to fit) => (values, standard errors, correlations, residual
//                                              RMS per column, identifiability warnings, scenario)
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ddmr/base/interrupt.hpp"
#include "ddmr/fit/data.hpp"
#include "ddmr/sim/scenario.hpp"

namespace ddmr {

/// One fitted value: a scenario key, or several keys tied to one value (K_t = K_e).
struct FitParameter {
  std::vector<std::string> keys;  ///< e.g. {"motor.torque_constant", "motor.back_emf_constant"}
  double initial = 0.0;           ///< the base scenario's value (of the first key)
  double value = 0.0;             ///< the fitted value
  double std_error = 0.0;         ///< its standard error (same unit); NaN if not identifiable
  bool at_bound = false;          ///< ended on its domain's bound (e.g. 0 for a friction)
  std::string name() const;       ///< the keys joined by '='
};

/// What to fit and how.
struct FitSpec {
  std::vector<FitParameter> parameters;     ///< keys and nothing else set (parse_fit_keys)
  std::map<std::string, double> weights;    ///< column name -> weight w_c (default 1)
  int max_iterations = 100;
  /// Polled after each solver iteration; true ends the fit as interrupted (FitResult::interrupted).
  /// By default a SIGINT or SIGTERM recorded by an InterruptScope; nullptr never stops.
  bool (*stop)() = &interrupt_requested;
};

/// The parameters of `--fit A,B=C`: A alone, B and C tied. Throws InputError at `where` for an
/// unknown or non-numeric key (with did-you-mean), a key named twice, or an input signal's key.
std::vector<FitParameter> parse_fit_keys(const std::string& arg, const std::string& where);

/// The fit of one column of one file.
struct ColumnFit {
  std::string file, column;
  std::size_t points = 0;
  double scale = 1.0;   ///< s_c, the RMS of the measured column
  double weight = 1.0;  ///< w_c
  double rms = 0.0;     ///< RMS of (model - measured), in the column's unit
  double rms_initial = 0.0;  ///< the same at the base scenario's values
};

/// The result of a fit.
struct FitResult {
  std::vector<FitParameter> parameters;
  std::vector<std::vector<double>> correlation;  ///< n x n; NaN where undefined
  std::vector<ColumnFit> columns;
  std::vector<std::string> warnings;  ///< identifiability and bounds, one line each
  double condition_number = 0.0;      ///< of the column-scaled Jacobian (singular values)
  int rank = 0;                       ///< numerical rank of that Jacobian
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;  ///< 1/2 sum r^2
  bool converged = false;
  bool interrupted = false;           ///< FitSpec::stop ended the solver (the values are partial)
  std::string solver_message;
  std::size_t residuals = 0;
  Scenario fitted;                    ///< the base scenario with the fitted values
};

/// Fits the parameters of `spec` to the data. Throws InputError for a weight that names no
/// measured column or is not a finite number >= 0, for data the base scenario cannot
/// be fitted to (a steady table with a sloped ground, a key outside its domain at the start),
/// and for a simulation that fails at the base values.
FitResult fit_scenario(const Scenario& base, const std::vector<MeasuredData>& data,
                       const FitSpec& spec);

/// The model's value of each output column of each file at scenario `s`: [file][column][row]
/// (columns in MeasuredData::output_columns order); false if a simulation failed.
bool predict_outputs(const Scenario& s, const std::vector<MeasuredData>& data,
                     std::vector<std::vector<std::vector<double>>>& out);

/// The scenario a time-series file runs: `base` driven by the file's voltages (table inputs,
/// time shifted to start at 0), for the file's duration, rows every `interval` s, from the pose
/// of the first row when the file has x_m, y_m, heading_rad.
Scenario timeseries_scenario(const Scenario& base, const MeasuredData& d);

/// The text `ddmr fit` prints: each parameter with its standard error, the correlations, the RMS
/// per column, and the warnings.
std::string fit_summary_text(const FitResult& r);

}  // namespace ddmr
