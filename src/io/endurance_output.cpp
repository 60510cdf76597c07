// (scenario, endurance result) => (endurance.json, cycles.csv, scenario.toml, terminal summary)
#include "ddmr/io/endurance_output.hpp"
#include <fmt/format.h>
#include "ddmr/base/interrupt.hpp"
#include "ddmr/io/atomic_file.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/scenario/load.hpp"

namespace ddmr {

nlohmann::json endurance_json(const Scenario& scenario, const EnduranceResult& r) {
  using nlohmann::json;
  json j;
  j["time_to_cutoff_s"] = r.time_to_cutoff_s;
  j["distance_m"] = r.distance_m;
  j["cycles"] = r.cycles;
  j["whole_cycles"] = r.whole_cycles;
  j["cycle_time_s"] = r.cycle_time_s;
  j["energy_per_cycle_J"] = {
      {"first", r.first_chemical_J},
      {"last", r.last_chemical_J},
      {"mean", r.mean_chemical_J},
  };
  j["bus_energy_per_cycle_J"] = {
      {"first", r.first_bus_J},
      {"last", r.last_bus_J},
      {"mean", r.mean_bus_J},
  };
  j["chemical_energy_J"] = r.chemical_energy_J;
  j["bus_energy_J"] = r.bus_energy_J;
  j["cutoff_reason"] = endurance_end_name(r.end);
  j["soc_initial"] = r.soc_initial;
  j["soc_final"] = r.soc_final;
  j["min_voltage_V"] = r.min_voltage_V;
  j["stepped_cycles"] = r.stepped_cycles;
  j["simulated_cycles"] = r.simulated_cycles;
  j["cycle_runs"] = r.cycle_runs;
  if (!r.warning.empty()) j["warning"] = r.warning;
  const json sc = scenario_json(scenario);
  if (sc.contains("battery")) j["battery"] = sc["battery"];
  return j;
}

std::string endurance_cycles_csv(const EnduranceResult& r) {
  std::string out = std::string(kEnduranceCycleHeader) + "\n";
  for (const EnduranceCycle& c : r.rows) {
    out += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n",
                       c.cycle, c.start_time_s, c.soc_start, c.soc_end, c.min_voltage_V,
                       c.chemical_J, c.bus_J, c.distance_m, c.mean_current_A,
                       c.simulated ? 1 : 0);
  }
  return out;
}

EnduranceResult endurance_to_dir(const Scenario& scenario, const std::filesystem::path& dir,
                                 const EnduranceOptions& options) {
  prepare_output_dir(dir);
  EnduranceResult r = run_endurance(scenario, options);
  if (r.ok() && interrupt_signal() != 0) r.status = IntegrationStatus::interrupted;
  if (!r.ok()) return r;
  const std::string json_text = endurance_json(scenario, r).dump(2) + "\n";
  const std::string csv = endurance_cycles_csv(r);
  const std::string toml = scenario_to_toml(scenario);
  AtomicFile json_file(dir / "endurance.json");
  json_file.write(json_text);
  AtomicFile csv_file(dir / "cycles.csv");
  csv_file.write(csv);
  AtomicFile scenario_file(dir / "scenario.toml");
  scenario_file.write(toml);
  json_file.commit();
  csv_file.commit();
  scenario_file.commit();
  return r;
}

std::string endurance_human_summary(const EnduranceResult& r) {
  std::string s;
  s += fmt::format("time to {}: {:.6g} s ({:.4g} h)\n",
                   r.end == EnduranceEnd::empty ? "empty" : "cutoff", r.time_to_cutoff_s,
                   r.time_to_cutoff_s / 3600.0);
  s += fmt::format("cycles:        {:.6g} ({} whole, each {:.6g} s)\n", r.cycles, r.whole_cycles,
                   r.cycle_time_s);
  s += fmt::format("distance:      {:.6g} m\n", r.distance_m);
  s += fmt::format("energy/cycle:  chemical {:.6g} J first, {:.6g} J last, {:.6g} J mean; bus "
                   "{:.6g} J mean\n",
                   r.first_chemical_J, r.last_chemical_J, r.mean_chemical_J, r.mean_bus_J);
  s += fmt::format("chemical:      {:.6g} J over the run; SoC {:.6g} -> {:.6g}\n",
                   r.chemical_energy_J, r.soc_initial, r.soc_final);
  s += fmt::format("cycles:        {} simulated, {} stepped over ({} cycle runs)\n",
                   r.simulated_cycles, r.stepped_cycles, r.cycle_runs);
  return s;
}

}  // namespace ddmr
