// Wall and CPU time of `ddmr fit`'s engine (ddmr::fit_scenario) on a 10-s step-test log at 1 kHz
// (examples/fit_truth.toml sampled every 1 ms, 1 % noise, four output columns), fitting five
// parameters from the p3dx preset's values: R, K_t = K_e, B_m, tau_c and, from a steady table fitted
// with it, P_e. The budget: 2 s.
#include <benchmark/benchmark.h>

#include <string>

#include "ddmr/fit/fit.hpp"
#include "ddmr/fit/synth.hpp"
#include "ddmr/scenario/load.hpp"

namespace {

void bm_fit_step_test_1khz(benchmark::State& state) {
  const ddmr::Scenario truth = ddmr::load_scenario(
      std::string(DDMR_SOURCE_DIR) + "/examples/fit_truth.toml", std::nullopt,
      {"simulation.output_interval=0.001", "electronics.power=4.0"});
  const ddmr::MeasuredData log = ddmr::parse_measured_data(
      ddmr::synthesize_timeseries(truth, {"current_right_A", "current_left_A",
                                          "wheel_speed_right_radps", "wheel_speed_left_radps"},
                                  0.01, 7),
      "step_1khz.csv");
  const ddmr::MeasuredData steady = ddmr::parse_measured_data(
      ddmr::synthesize_steady_power(truth, {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0},
                                    0.01, 8),
      "steady.csv");
  ddmr::FitSpec spec;
  spec.parameters = ddmr::parse_fit_keys(
      "motor.resistance,motor.torque_constant=motor.back_emf_constant,motor.viscous_friction,"
      "motor.coulomb_friction,electronics.power",
      "--fit");
  const ddmr::Scenario start = ddmr::load_scenario(std::nullopt, std::nullopt, {});
  ddmr::FitResult r;
  for (auto _ : state) {
    r = ddmr::fit_scenario(start, {log, steady}, spec);
    benchmark::DoNotOptimize(r.final_cost);
  }
  state.counters["rows"] = static_cast<double>(log.rows());
  state.counters["iterations"] = r.iterations;
  state.counters["R_ohm"] = r.parameters[0].value;
}

BENCHMARK(bm_fit_step_test_1khz)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

namespace {

/// One evaluation of the residuals: the simulation of the 10-s log at 1 kHz and its
/// interpolation at the measured times (a fit does about 11 of these per iteration).
void bm_fit_one_prediction(benchmark::State& state) {
  const ddmr::Scenario truth = ddmr::load_scenario(
      std::string(DDMR_SOURCE_DIR) + "/examples/fit_truth.toml", std::nullopt,
      {"simulation.output_interval=0.001"});
  const ddmr::MeasuredData log = ddmr::parse_measured_data(
      ddmr::synthesize_timeseries(truth, {"current_right_A", "wheel_speed_right_radps"}, 0.01, 7),
      "step_1khz.csv");
  const ddmr::Scenario start = ddmr::load_scenario(std::nullopt, std::nullopt, {});
  std::vector<std::vector<std::vector<double>>> out;
  for (auto _ : state) {
    ddmr::predict_outputs(start, {log}, out);
    benchmark::DoNotOptimize(out[0][0][0]);
  }
}

BENCHMARK(bm_fit_one_prediction)->Unit(benchmark::kMillisecond);

}  // namespace
