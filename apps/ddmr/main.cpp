// ddmr: the command line. A thin layer: parse flags, call the library, map errors to exit codes.
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "ddmr/compare.hpp"
#include "ddmr/error.hpp"
#include "ddmr/interrupt.hpp"
#include "ddmr/output.hpp"
#include "ddmr/reproduce.hpp"
#include "ddmr/scenario.hpp"
#include "ddmr/simulate.hpp"
#include "ddmr/version.hpp"

namespace {

constexpr const char* kExitCodes =
    "Exit codes:\n"
    "  0  success\n"
    "  1  a reproduce check failed, or the integration failed (time, cause and hint on stderr)\n"
    "  2  bad input: scenario file, --set flag, table file, command line or output folder\n"
    "     (one line: FILE:LINE:COL: key.path: problem; expected ..., got ...)\n"
    "  130, 143  interrupted by SIGINT or SIGTERM: nothing of the run is written, and earlier\n"
    "     outputs in the folder are unchanged\n";

struct ScenarioArgs {
  std::string file;
  std::string preset;
  std::vector<std::string> sets;
};

void add_scenario_options(CLI::App* cmd, ScenarioArgs& a) {
  cmd->add_option("scenario", a.file, "scenario file (TOML); omitted: the preset's default run");
  cmd->add_option("--preset", a.preset, "robot preset to start from (see `ddmr presets`)");
  cmd->add_option("--set", a.sets, "override one key, KEY=VALUE (repeatable; wins over the file)")
      ->take_all()
      ->allow_extra_args(false);
}

ddmr::Scenario load(const ScenarioArgs& a) {
  std::optional<std::filesystem::path> file;
  if (!a.file.empty()) file = a.file;
  std::optional<std::string> preset;
  if (!a.preset.empty()) preset = a.preset;
  return ddmr::load_scenario(file, preset, a.sets);
}

/// Reports a failed run on stderr and returns its exit code: 128 + the signal for an interrupt,
/// else kExitFailed.
int report_failure(const ddmr::SimulationResult& r, double duration, const std::string& out) {
  if (r.status == ddmr::IntegrationStatus::interrupted) {
    const int sig = ddmr::interrupt_signal();
    std::fprintf(stderr,
                 "ddmr: interrupted by %s at t = %.9g s of %.9g s; nothing was written to %s "
                 "(earlier outputs there are unchanged)\n",
                 ddmr::signal_name(sig), r.failure_time_s, duration, out.c_str());
    return ddmr::kExitInterruptedBase + sig;
  }
  std::fprintf(stderr, "ddmr: integration failed: %s\n  hint: %s\n", r.failure_cause.c_str(),
               r.failure_hint.c_str());
  return ddmr::kExitFailed;
}

int run_simulate(const ScenarioArgs& a, const std::string& out, bool quiet) {
  const ddmr::Scenario s = load(a);
  const ddmr::SimulationResult r = ddmr::simulate_to_dir(s, out);
  if (!r.ok()) return report_failure(r, s.simulation.duration, out);
  std::fputs(ddmr::saturation_warning(r).c_str(), stderr);
  if (!quiet) {
    std::fputs(ddmr::human_summary(r).c_str(), stdout);
    const std::filesystem::path dir(out);
    std::printf("wrote %s, %s, %s\n", (dir / "timeseries.csv").c_str(),
                (dir / "summary.json").c_str(), (dir / "scenario.toml").c_str());
  }
  return ddmr::kExitOk;
}

int run_compare(const ScenarioArgs& a, const std::string& out, bool quiet) {
  const ddmr::Scenario s = load(a);
  const ddmr::CompareResult r = ddmr::compare_to_dir(s, out);
  if (!r.ok()) return report_failure(r.full, s.simulation.duration, out);
  std::fputs(ddmr::saturation_warning(r.full).c_str(), stderr);
  if (!quiet) {
    std::fputs(ddmr::compare_human_summary(r).c_str(), stdout);
    const std::filesystem::path dir(out);
    std::printf("wrote %s, %s, %s\n", (dir / "timeseries.csv").c_str(),
                (dir / "summary.json").c_str(), (dir / "scenario.toml").c_str());
  }
  return ddmr::kExitOk;
}

int run_reproduce(const std::string& out) {
  const ddmr::ReproduceReport rep = ddmr::reproduce(out);
  if (const int sig = ddmr::interrupt_signal(); sig != 0) {
    std::fprintf(stderr,
                 "ddmr: interrupted by %s; the runs finished before it are complete in %s, the "
                 "others and checks.json were not written\n",
                 ddmr::signal_name(sig), out.c_str());
    return ddmr::kExitInterruptedBase + sig;
  }
  std::fputs(ddmr::format_report(rep).c_str(), stdout);
  std::printf("results in %s/ (checks.json and one folder per run)\n", out.c_str());
  return rep.all_passed() ? ddmr::kExitOk : ddmr::kExitFailed;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ddmr: energy of a differential-drive mobile robot from the physics of its DC motors "
               "and its body"};
  app.footer(kExitCodes);
  app.set_version_flag("--version", std::string("ddmr ") + ddmr::kVersion);
  app.require_subcommand(1);

  ScenarioArgs sim_args;
  std::string sim_out = "out";
  bool quiet = false;
  CLI::App* sim = app.add_subcommand("simulate", "simulate a scenario; writes DIR/timeseries.csv, "
                                                 "DIR/summary.json and DIR/scenario.toml");
  add_scenario_options(sim, sim_args);
  sim->add_option("--out", sim_out, "output folder")->capture_default_str();
  sim->add_flag("--quiet", quiet, "print nothing on success");
  sim->footer(kExitCodes);

  ScenarioArgs cmp_args;
  std::string cmp_out = "out";
  bool cmp_quiet = false;
  CLI::App* cmp = app.add_subcommand(
      "compare", "run the full, mixed and motor energy models on the same motion (the paper's Fig. "
                 "11, 12); writes DIR/timeseries.csv, DIR/summary.json and DIR/scenario.toml");
  add_scenario_options(cmp, cmp_args);
  cmp->add_option("--out", cmp_out, "output folder")->capture_default_str();
  cmp->add_flag("--quiet", cmp_quiet, "print nothing on success");
  cmp->footer(kExitCodes);

  std::string rep_out = "results";
  CLI::App* rep = app.add_subcommand("reproduce", "run the paper's three tests and check them");
  rep->add_option("--out", rep_out, "output folder")->capture_default_str();
  rep->footer(kExitCodes);

  ScenarioArgs par_args;
  CLI::App* par = app.add_subcommand("params", "print the resolved scenario as TOML to copy and edit");
  add_scenario_options(par, par_args);
  par->footer(kExitCodes);

  CLI::App* pre = app.add_subcommand("presets", "list the robot presets");
  pre->footer(kExitCodes);
  for (CLI::App* cmd : {sim, cmp, rep, par, pre}) {
    cmd->set_version_flag("--version", std::string("ddmr ") + ddmr::kVersion);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return ddmr::kExitBadInput;
  }

  // SIGINT and SIGTERM stop a run cleanly: its temporary files are removed (interrupt.hpp).
  const ddmr::InterruptScope interrupts;
  try {
    if (sim->parsed()) return run_simulate(sim_args, sim_out, quiet);
    if (cmp->parsed()) return run_compare(cmp_args, cmp_out, cmp_quiet);
    if (rep->parsed()) return run_reproduce(rep_out);
    if (par->parsed()) {
      std::fputs(ddmr::scenario_to_toml(load(par_args)).c_str(), stdout);
      return ddmr::kExitOk;
    }
    if (pre->parsed()) {
      for (const ddmr::Preset& p : ddmr::presets()) {
        std::printf("%-8s %s\n", p.name.c_str(), p.description.c_str());
      }
      return ddmr::kExitOk;
    }
  } catch (const ddmr::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return ddmr::kExitBadInput;
  }
  return ddmr::kExitOk;
}
