#include "ddmr/fit/synth.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/model/steady_state.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

namespace {

class Rows final : public SampleSink {
 public:
  std::vector<Sample> rows;
  void on_sample(const Sample& s) override { rows.push_back(s); }
};

/// Adds noise * RMS(v) * N(0, 1) to each value.
void add_noise(std::vector<double>& v, double noise, std::mt19937_64& rng) {
  if (noise <= 0.0) return;
  double ss = 0.0;
  for (double x : v) ss += x * x;
  const double sigma = noise * std::sqrt(ss / static_cast<double>(v.size()));
  std::normal_distribution<double> n(0.0, 1.0);
  for (double& x : v) x += sigma * n(rng);
}

}  // namespace

std::string synthesize_timeseries(const Scenario& s, const std::vector<std::string>& outputs,
                                  double noise, std::uint64_t seed) {
  std::vector<const SampleColumn*> cols;
  for (const std::string& c : outputs) {
    const SampleColumn* sc = find_sample_column(c);
    if (!sc || c == "time_s" || c == "voltage_right_V" || c == "voltage_left_V")
      throw InputError(SourcePos{"--columns"}, c, "not an output column of timeseries.csv",
                       "e.g. current_right_A, wheel_speed_left_radps, power_W", text::in_quotes(c));
    cols.push_back(sc);
  }
  Rows sink;
  RunOptions o;
  o.stop = nullptr;
  const SimulationResult r = simulate(s, &sink, o);
  if (!r.ok())
    throw InputError(SourcePos{s.source.empty() ? std::string("scenario") : s.source}, "",
                     "the run failed", "a scenario that runs", r.failure_cause);
  std::mt19937_64 rng(seed);
  std::vector<std::vector<double>> v(cols.size());
  for (std::size_t c = 0; c < cols.size(); ++c) {
    for (const Sample& row : sink.rows) v[c].push_back(row.*(cols[c]->field));
    add_noise(v[c], noise, rng);
  }
  std::string out = fmt::format("# ddmr synth: {} noise {} (of each column's RMS), seed {}\n",
                                s.source.empty() ? std::string("preset ") + s.preset : s.source,
                                text::num_text(noise), seed);
  out += "time_s,voltage_right_V,voltage_left_V";
  for (const std::string& c : outputs) out += "," + c;
  out += "\n";
  for (std::size_t k = 0; k < sink.rows.size(); ++k) {
    const Sample& row = sink.rows[k];
    out += fmt::format("{:.10g},{:.10g},{:.10g}", row.time_s, row.voltage_right_V, row.voltage_left_V);
    for (std::size_t c = 0; c < cols.size(); ++c) out += fmt::format(",{:.8g}", v[c][k]);
    out += "\n";
  }
  return out;
}

std::string synthesize_steady_power(const Scenario& s, const std::vector<double>& speeds,
                                    double noise, std::uint64_t seed) {
  const DriveModel m = make_drive_model(s.robot);
  std::vector<double> p;
  for (double v : speeds) p.push_back(steady_straight(m, v).power_W);
  std::mt19937_64 rng(seed);
  add_noise(p, noise, rng);
  std::string out = fmt::format("# ddmr synth --steady: noise {} (of the RMS), seed {}\n",
                                text::num_text(noise), seed);
  out += "speed_mps,power_W\n";
  for (std::size_t k = 0; k < speeds.size(); ++k) out += fmt::format("{:.10g},{:.8g}\n", speeds[k], p[k]);
  return out;
}

}  // namespace ddmr
