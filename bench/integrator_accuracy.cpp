// Prints, as Markdown, the work, wall time and energy accuracy of dopri5 and rosenbrock4 against
// the relative tolerance on the benchmark scenarios (docs/integrators.md). Each run samples only at
// the end (output_interval = duration), so the time is the solver's; atol = rtol / 10 throughout
// (the library's default pair is rtol 1e-8, atol 1e-9).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench_cases.hpp"
#include "ddmr/sim/simulate.hpp"
#include "uncorrected_rosenbrock4.hpp"

namespace {

using ddmr::IntegratorMethod;
using ddmr::Scenario;
using ddmr::SimulationResult;
using Clock = std::chrono::steady_clock;

constexpr int kMaxRuns = 20;              // timed runs per row, at most
constexpr double kTimeBudget_s = 0.25;    // stop repeating a row once its runs took this long
constexpr double kReferenceRtol = 1e-12;  // tolerance of the reference solutions
const double kRtols[] = {1e-6, 1e-8, 1e-10};
const IntegratorMethod kMethods[] = {IntegratorMethod::dopri5, IntegratorMethod::rosenbrock4};

/// A named scenario of the table.
struct Case {
  std::string name;
  Scenario scenario;
};

/// The median wall time of repeated runs, and how many were made.
struct Timing {
  double median_us = 0.0;
  int runs = 0;
};

/// The scenarios: the paper trapezoid at three inductances, and the turning (Coriolis) run.
std::vector<Case> cases() {
  using namespace ddmr::bench;
  return {{"trapezoid, L = 0", trapezoid_scenario(0.0)},
          {"trapezoid, L = 0.66 mH", trapezoid_scenario(kPaperInductance_H)},
          {"trapezoid, L = 1e-6 H", trapezoid_scenario(kTinyInductance_H)},
          {"12 V / 0 V, d = 0.05 m, L = 0", coriolis_scenario(0.0)},
          {"12 V / 0 V, d = 0.05 m, L = 0.66 mH", coriolis_scenario(kPaperInductance_H)}};
}

/// The scenario with this method and tolerance, sampled only at its end.
Scenario configured(Scenario s, IntegratorMethod method, double rtol) {
  s.simulation.method = method;
  s.simulation.rtol = rtol;
  s.simulation.atol = 0.1 * rtol;
  s.simulation.output_interval = s.simulation.duration;
  return s;
}

/// Runs `run` up to kMaxRuns times (once, if one run exceeds the budget); the median wall time.
template <class Run>
Timing time_runs(Run&& run) {
  std::vector<double> us;
  double total_s = 0.0;
  while (static_cast<int>(us.size()) < kMaxRuns && total_s < kTimeBudget_s) {
    const auto t0 = Clock::now();
    run();
    const std::chrono::duration<double> dt = Clock::now() - t0;
    us.push_back(dt.count() * 1e6);
    total_s += dt.count();
  }
  std::sort(us.begin(), us.end());
  const std::size_t n = us.size();
  const double median = n % 2 == 1 ? us[n / 2] : 0.5 * (us[n / 2 - 1] + us[n / 2]);
  return {median, static_cast<int>(n)};
}

/// |value - reference| / |reference|.
double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

/// A wall time in us with a sensible number of digits.
std::string format_us(double us) {
  return us >= 100.0 ? fmt::format("{:.0f}", us) : fmt::format("{:.1f}", us);
}

/// One Markdown table row of a run.
void print_row(const std::string& name, const char* method, double rtol,
               const ddmr::IntegratorStats& st, const Timing& tm, double net_J, double drawn_J,
               double residual_J, double reference_J) {
  fmt::print("| {} | {} | {:.0e} | {} | {} | {} | {} | {} | {} | {:.1e} | {:.1e} |\n", name, method,
             rtol, st.steps, st.rejected_steps, st.rhs_evaluations, st.jacobian_evaluations,
             format_us(tm.median_us), tm.runs, relative_error(net_J, reference_J),
             std::abs(residual_J) / drawn_J);
}

/// The header of the run tables.
void print_header() {
  fmt::print(
      "| case | method | rtol | steps | rejected | rhs evals | Jacobians | us/run (median) | runs | "
      "energy error vs ref | balance residual / drawn |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
}

/// A run that must succeed; stops the tool otherwise, since the table would be meaningless.
SimulationResult checked_simulate(const Scenario& s) {
  SimulationResult r = ddmr::simulate(s, nullptr);
  if (!r.ok()) {
    fmt::print(stderr, "simulation failed: {} ({})\n", r.failure_cause, r.failure_hint);
    std::exit(1);
  }
  return r;
}

/// dopri5 against rosenbrock4 on the trapezoid over a range of inductances, at each rtol.
void print_crossover() {
  const double inductances[] = {1e-6, 1e-5, 1e-4, 2e-4, 3e-4, 5e-4, 0.66e-3, 1e-3, 1e-2};
  fmt::print(
      "| L (H) | L/R (ms) | rtol | dopri5 steps | dopri5 us | rosenbrock4 steps | rosenbrock4 us | "
      "dopri5 time / rosenbrock4 time |\n|---|---|---|---|---|---|---|---|\n");
  for (double l : inductances) {
    const Scenario base = ddmr::bench::trapezoid_scenario(l);
    for (double rtol : kRtols) {
      SimulationResult dop, ros;
      const Scenario sd = configured(base, IntegratorMethod::dopri5, rtol);
      const Scenario sr = configured(base, IntegratorMethod::rosenbrock4, rtol);
      const Timing td = time_runs([&] { dop = checked_simulate(sd); });
      const Timing tr = time_runs([&] { ros = checked_simulate(sr); });
      fmt::print("| {:.2g} | {:.3g} | {:.0e} | {} | {} | {} | {} | {:.2f} |\n", l,
                 1e3 * l / base.robot.motor.resistance, rtol, dop.solver.stats.steps,
                 format_us(td.median_us), ros.solver.stats.steps, format_us(tr.median_us),
                 td.median_us / tr.median_us);
    }
  }
}

}  // namespace

int main() {
  const auto start = Clock::now();
  const std::vector<Case> all = cases();

  fmt::print("## References (rtol {:.0e}, atol {:.0e})\n\n", kReferenceRtol, 0.1 * kReferenceRtol);
  fmt::print(
      "| case | net energy, rosenbrock4 (J) | steps | net energy, dopri5 (J) | steps | "
      "dopri5 vs rosenbrock4 |\n|---|---|---|---|---|---|\n");
  std::vector<double> references;
  for (const Case& c : all) {
    const SimulationResult ros =
        checked_simulate(configured(c.scenario, IntegratorMethod::rosenbrock4, kReferenceRtol));
    const SimulationResult dop =
        checked_simulate(configured(c.scenario, IntegratorMethod::dopri5, kReferenceRtol));
    references.push_back(ros.energy.net_J);
    fmt::print("| {} | {:.12f} | {} | {:.12f} | {} | {:.1e} |\n", c.name, ros.energy.net_J,
               ros.solver.stats.steps, dop.energy.net_J, dop.solver.stats.steps,
               relative_error(dop.energy.net_J, ros.energy.net_J));
  }

  fmt::print("\n## Work, time and accuracy against rtol (atol = rtol / 10)\n\n");
  print_header();
  for (std::size_t k = 0; k < all.size(); ++k) {
    for (IntegratorMethod m : kMethods) {
      for (double rtol : kRtols) {
        const Scenario s = configured(all[k].scenario, m, rtol);
        SimulationResult r;
        const Timing tm = time_runs([&] { r = checked_simulate(s); });
        const auto& e = r.energy;
        print_row(all[k].name, ddmr::bench::method_name(m), rtol, r.solver.stats, tm, e.net_J,
                  e.drawn_J, e.balance_residual_J, references[k]);
      }
    }
  }

  fmt::print("\n## rosenbrock4 with Boost 1.74's uncorrected coefficients (d4 = +0.0362)\n\n");
  print_header();
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (all[k].scenario.robot.motor.inductance == ddmr::bench::kTinyInductance_H) continue;
    for (double rtol : {1e-6, 1e-8}) {
      const Scenario s = configured(all[k].scenario, IntegratorMethod::rosenbrock4, rtol);
      ddmr::bench::UncorrectedRun r;
      const Timing tm = time_runs([&] { r = ddmr::bench::simulate_uncorrected_rosenbrock4(s); });
      if (r.outcome.status != ddmr::IntegrationStatus::ok) {
        fmt::print(stderr, "uncorrected run failed: {}\n",
                   ddmr::integration_status_name(r.outcome.status));
        return 1;
      }
      print_row(all[k].name, "rosenbrock4, Boost d4", rtol, r.outcome.stats, tm, r.net_J,
                r.drawn_J, r.balance_residual_J, references[k]);
    }
  }

  fmt::print("\n## Which is faster: the trapezoid against the inductance\n\n");
  print_crossover();

  const std::chrono::duration<double> total = Clock::now() - start;
  fmt::print("\nTotal time of this tool: {:.1f} s\n", total.count());
  return 0;
}
