// Uses three layers of an installed ddmr: a scenario from TOML text written to a file (scenario,
// io), then the paper trapezoid simulated (sim). Prints the net energy, which the test compares
// with the paper's closed-form 78.47538 J.
#include <cstdio>
#include <filesystem>
#include <string>

#include "ddmr/io/output.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::filesystem::path file = std::filesystem::path(argv[1]) / "robot.toml";
  ddmr::write_file_atomic(file, "preset = \"p3dx\"\n[simulation]\nduration = 10.0\n");
  const ddmr::Scenario s = ddmr::load_scenario(file, std::nullopt, {});
  const ddmr::SimulationResult r = ddmr::simulate(s);
  if (!r.ok()) return 1;
  std::printf("%.5f\n", r.energy.net_J);
  return 0;
}
