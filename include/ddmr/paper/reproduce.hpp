// The paper's three tests (docs/models.md section 8), each run, checked against closed forms and
// independent references, and set beside the paper's own statements.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ddmr/sim/compare.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr {

/// One check: a computed value, what it is compared with, and the verdict.
struct Check {
  std::string test;       ///< "straight", "circle", "circle_planar", "trapezoid" or "compare"
  std::string name;       ///< what is checked
  double computed = 0.0;  ///< the value from the run
  double expected = 0.0;  ///< the reference value
  double tolerance = 0.0; ///< allowed |computed - expected| (relation "equal"), or 0
  std::string relation;   ///< "equal" (within tolerance), "less" (computed < expected), "greater"
  std::string unit;       ///< unit of computed and expected
  std::string reference;  ///< where the expected value comes from
  std::string paper;      ///< the paper's statement on this point, or empty
  bool pass = false;
  /// How the paper's statement relates to the check, apart from PASS (which is against the
  /// reference): "agrees", "differs" or "not comparable"; empty without a statement
  std::string paper_verdict;
  std::string paper_reason;  ///< why it differs or cannot be compared (empty when it agrees)
};

/// The verdict and reason of a paper statement of a check (paper_statement_verdicts in
/// reproduce.cpp); {"", ""} for a statement with no entry, which a test refuses.
std::pair<std::string, std::string> paper_verdict(const std::string& statement);

/// One of the paper's runs: its name, scenario and outputs.
struct ReproduceRun {
  std::string name;
  std::string title;
  Scenario scenario;
  SimulationResult result;     ///< the forward run (for "compare": the full model's run)
  std::optional<CompareResult> comparison;  ///< the three models, for the "compare" run
  std::filesystem::path dir;  ///< where its outputs were written
};

/// Every run and check of `ddmr reproduce`.
struct ReproduceReport {
  std::vector<ReproduceRun> runs;
  std::vector<Check> checks;
  std::vector<std::string> notes;  ///< the paper's statements that are reported, not checked
  bool all_passed() const;
};

/// The scenario of each paper test on the preset, by name (straight, circle, circle_planar,
/// trapezoid); examples/paper_*.toml hold the same runs.
Scenario paper_scenario(const std::string& name, const Preset& preset);

/// Runs the paper's tests on the P3-DX, and the comparison of the three energy models on the
/// trapezoid (the paper's Fig. 11 and 12), and writes each run's outputs under out_dir/NAME/, and
/// out_dir/checks.json. Throws InputError if out_dir cannot be written.
ReproduceReport reproduce(const std::filesystem::path& out_dir);

/// The report as text: one line per check (computed, expected, PASS/FAIL) with the paper's
/// statement beside it.
std::string format_report(const ReproduceReport& report);

/// Radius of the least-squares circle through the points (Kasa fit), m.
double fit_circle_radius(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace ddmr
