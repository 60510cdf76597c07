// Internal to the optimize layer: the collocation NLP (collocation.cpp) and its interpolant.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ddmr/optimize/min_energy.hpp"

namespace ddmr::optimize_detail {

/// What the NLP is asked: the objective's credit eta, the limits (0: none) and the mesh.
struct CollocationOptions {
  double eta = 1.0;
  /// A pack (docs/models.md, "A battery in the optimizer"): its terminal voltage bounds |V_j|
  /// (voltage_limit is then ignored); with `chemical` the objective is its chemical energy.
  std::optional<PackModel> pack;
  bool chemical = false;
  /// The gear's smoothing width eps (A), > 0 when the gear has losses.
  double gear_smoothing = 0.0;
  double voltage_limit = 0.0, current_limit = 0.0, max_speed = 0.0, max_accel = 0.0;
  int intervals = 100;
  double tolerance = 1e-10;
  int max_iterations = 3000;
};

/// The solution: nodal path rate v_k and acceleration a_k at t_k = k T / N.
struct CollocationResult {
  bool ok = false;
  bool infeasible = false;
  double objective = 0.0;  ///< J (the discretised drawn - eta returned)
  int iterations = 0;
  std::string message;
  std::vector<double> v, a;
  /// The whole primal-dual point (variables with the slacks, bound and constraint multipliers):
  /// a warm start for the next solve of the same mesh.
  std::vector<double> x, z_L, z_U, lambda;
};

/// Solves the move in duration T from the start (v0, a0) given at the N + 1 nodes.
/// With `warm` (a solution of the same mesh and limits), Ipopt starts from its primal-dual point.
CollocationResult solve_collocation(const PathModel& m, double T, const CollocationOptions& o,
                                    const std::vector<double>& v0, const std::vector<double>& a0,
                                    const CollocationResult* warm = nullptr);

/// The Hermite cubic through the nodes at time t (0 outside (0, T)); its derivative in *accel.
double hermite_rate(const std::vector<double>& v, const std::vector<double>& a, double T,
                    double t, double* accel);

}  // namespace ddmr::optimize_detail
