// The output folder of `ddmr endurance` (docs/endurance.md): endurance.json, cycles.csv and
// scenario.toml, each written whole or not at all.
//
// (scenario, endurance result) => (endurance.json, cycles.csv, scenario.toml)
#pragma once
#include <filesystem>
#include <string>
#include <nlohmann/json.hpp>
#include "ddmr/sim/endurance.hpp"

namespace ddmr {

/// The columns of cycles.csv, in file order.
inline constexpr const char* kEnduranceCycleHeader =
    "cycle,start_time_s,soc_start,soc_end,min_voltage_V,chemical_J,bus_J,distance_m,"
    "mean_current_A,simulated";

/// endurance.json's document.
nlohmann::json endurance_json(const Scenario& scenario, const EnduranceResult& r);

/// cycles.csv's text: the header and one row per cycle.
std::string endurance_cycles_csv(const EnduranceResult& r);

/// Runs the endurance of the scenario and writes its folder (only when the run is ok).
EnduranceResult endurance_to_dir(const Scenario& scenario, const std::filesystem::path& dir,
                                 const EnduranceOptions& options = {});

/// The terminal summary of an endurance run.
std::string endurance_human_summary(const EnduranceResult& r);

}  // namespace ddmr
