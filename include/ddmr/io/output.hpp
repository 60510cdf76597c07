// Outputs of a run: timeseries.csv, summary.json and the scenario as resolved, each written whole
// or not at all (a temporary file in the same folder, then a rename).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "ddmr/io/atomic_file.hpp"

#include "ddmr/sim/compare.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

/// The header line of timeseries.csv (kSampleColumns' names, with units).
std::string timeseries_header(bool with_battery = false);

/// Streams output rows into DIR/timeseries.csv; the file appears on commit().
class CsvTimeseriesWriter : public SampleSink {
 public:
  /// with_battery: the battery columns (kBatteryColumns) after the others.
  explicit CsvTimeseriesWriter(const std::filesystem::path& path, bool with_battery = false);
  void on_sample(const Sample& s) override;
  void commit();

 private:
  void flush_buffer();
  AtomicFile file_;
  std::string buffer_;
  bool with_battery_ = false;
};

/// summary.json of a run: energy, final, peak, solver, status and the resolved parameters.
nlohmann::json summary_json(const Scenario& scenario, const SimulationResult& result);

/// The resolved scenario as JSON (the same keys as the TOML scenario).
nlohmann::json scenario_json(const Scenario& scenario);

/// The warnings of a run that did not do what its inputs ask: the driver's current limit held a
/// motor, or a speed-controlled run's motors saturated (the profile is not reachable); "" when
/// neither. The CLI prints them on stderr, even with --quiet.
std::string saturation_warning(const SimulationResult& result);

/// A few lines for the terminal: energies (net, drawn, returned, and what the source gives with
/// the regeneration efficiency assumed, supply.regen_efficiency), final pose, peaks, solver work.
/// regeneration: driver.regeneration (false: nothing returns to the supply, source = drawn).
std::string human_summary(const SimulationResult& result, double regen_efficiency,
                          bool regeneration = true);

/// Simulates and writes DIR/timeseries.csv, DIR/summary.json and DIR/scenario.toml; each row also
/// goes to `also` if given. On an integration failure nothing is written (earlier outputs stay as
/// they were) and the failed result is returned.
/// With write_timeseries false (--summary-only) no timeseries.csv is written and, but for a
/// speed-controlled run, no output clock runs: the energies and final state are the same, the
/// peaks are those of the solver's steps and the inputs' corners.
SimulationResult simulate_to_dir(const Scenario& scenario, const std::filesystem::path& dir,
                                 SampleSink* also = nullptr, bool write_timeseries = true);

/// The header line of a comparison's timeseries.csv.
std::string compare_header();

/// summary.json of a comparison: models.full / mixed / motor, their differences, the protocol,
/// the full run's summary and the resolved parameters.
nlohmann::json compare_summary_json(const Scenario& scenario, const CompareResult& result);

/// A few lines for the terminal: each model's energies and the differences; the source column
/// uses supply.regen_efficiency (given, for the note under the table).
std::string compare_human_summary(const CompareResult& result, double regen_efficiency);

/// Runs compare_models and writes DIR/timeseries.csv, DIR/summary.json and DIR/scenario.toml,
/// all or nothing, as simulate_to_dir.
/// With write_timeseries false no timeseries.csv is written (the rows are computed all the same).
CompareResult compare_to_dir(const Scenario& scenario, const std::filesystem::path& dir,
                             bool write_timeseries = true);

}  // namespace ddmr
