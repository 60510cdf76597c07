// ddmr: the command line. A thin layer: parse flags, call the library, map errors to exit codes.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "ddmr/sim/compare.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/base/error.hpp"
#include "ddmr/base/interrupt.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/io/endurance_output.hpp"
#include "ddmr/io/output_dir.hpp"
#include "ddmr/optimize/optimize_run.hpp"
#include "ddmr/report/plot.hpp"
#include "ddmr/report/report.hpp"
#include "ddmr/paper/reproduce.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/simulate.hpp"
#include "ddmr/sweep/sweep.hpp"
#include "ddmr/base/version.hpp"
#include "command_line.hpp"
// ---- fit and motor (docs/fit.md)
#include "ddmr/fit/fit_output.hpp"
#include "ddmr/fit/motor_sheet.hpp"
#include "ddmr/fit/synth.hpp"
#include "ddmr/io/atomic_file.hpp"
// ---- mission (docs/mission.md)
#include "ddmr/mission/mission.hpp"
#include "ddmr/mission/mission_output.hpp"
#include "ddmr/mission/mission_report.hpp"

namespace {

// Exit codes, per command (the table for all of them is in docs/errors.md).
constexpr const char* kBadInputLine =
    "  2  bad input: the scenario, a --set flag, a table file, the command line or the output\n"
    "     folder (a full disk too); one line: FILE:LINE:COL: key.path: problem; expected ...,\n"
    "     got ... [hint: ...]\n";
constexpr const char* kInterruptLines =
    "  130, 143  interrupted by SIGINT or SIGTERM: nothing of the run is written, and earlier\n"
    "     outputs in the folder are unchanged\n";
constexpr const char* kKeysLine =
    "Scenario keys, units and domains: docs/scenario.md; `ddmr params` prints every value.\n";

std::string footer_of(const std::string& one, bool interrupts, bool keys, bool plot,
                      const char* bad_input = kBadInputLine) {
  std::string f = "Exit codes:\n  0  success\n";
  f += one;
  if (plot) f += "  1  (--plot) gnuplot is missing or failed\n";
  f += bad_input;
  if (interrupts) f += kInterruptLines;
  if (keys) f += kKeysLine;
  return f;
}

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

/// Draws the figures and report.html of an output folder; prints where they are.
void plot_dir(const std::string& dir, bool quiet) {
  const std::filesystem::path report = ddmr::output_kind(dir) == ddmr::OutputKind::mission
                                           ? ddmr::write_mission_report(dir)  // ---- mission
                                           : ddmr::write_report(dir);
  if (!quiet) std::printf("wrote %s and the figures\n", report.c_str());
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

/// The options simulate and compare share beyond the scenario.
struct RunArgs {
  std::string out = "out";
  bool quiet = false, plot = false, force = false, summary_only = false;
};

/// Above this estimated size of timeseries.csv a run needs --force (docs/errors.md, "Limits").
constexpr double kLargeOutputBytes = 1e9;
/// Bytes a CSV field takes on average, with its comma (measured: 13.6 B a field for simulate's
/// 16 columns, 17 B for compare's 23); the estimate takes a little more.
constexpr double kBytesPerField = 18.0;

/// Refuses --summary-only with --plot, and a time series estimated over 1 GB without --force.
void check_run_size(const ddmr::Scenario& s, const RunArgs& r, std::size_t columns) {
  if (r.summary_only && r.plot) {
    throw ddmr::InputError(ddmr::SourcePos{"command line"}, "--plot", "needs the time series",
                           "--plot or --summary-only, not both", {},
                           "ddmr plot DIR draws a folder written without --summary-only");
  }
  if (r.summary_only || r.force) return;
  const double rows = static_cast<double>(
      ddmr::SampleClock(s.simulation.duration, s.simulation.output_interval).count());
  const double bytes = rows * static_cast<double>(columns) * kBytesPerField;
  if (bytes > kLargeOutputBytes) {
    throw ddmr::InputError(
        ddmr::SourcePos{"command line"}, "", "the time series would be too large to write unasked",
        "at most 1 GB without --force",
        fmt::format("about {:.3g} GB ({:.4g} rows of {} columns)", bytes / 1e9, rows, columns),
        "raise simulation.output_interval, use --summary-only, or --force to write it");
  }
}

int run_simulate(const ScenarioArgs& a, const RunArgs& o) {
  const ddmr::Scenario s = load(a);
  check_run_size(s, o, ddmr::kSampleColumns.size() + (s.battery ? ddmr::kBatteryColumns.size() : 0));
  const ddmr::OutputKind before = ddmr::output_kind(o.out);
  ddmr::claim_output_dir(o.out, ddmr::OutputKind::simulate, o.force);
  const ddmr::SimulationResult r = ddmr::simulate_to_dir(s, o.out, nullptr, !o.summary_only);
  if (!r.ok()) return report_failure(r, s.simulation.duration, o.out);
  ddmr::remove_stale_outputs(o.out, before, ddmr::OutputKind::simulate, !o.summary_only);
  std::fputs(ddmr::saturation_warning(r).c_str(), stderr);
  if (!o.quiet) {
    std::fputs(ddmr::human_summary(r, s.supply.regen_efficiency, s.robot.driver.regeneration).c_str(),
               stdout);
    const std::filesystem::path dir(o.out);
    std::printf("wrote %s%s, %s\n", o.summary_only ? "" : ((dir / "timeseries.csv").string() + ", ").c_str(),
                (dir / "summary.json").c_str(), (dir / "scenario.toml").c_str());
  }
  if (o.plot) plot_dir(o.out, o.quiet);
  return ddmr::kExitOk;
}

int run_compare(const ScenarioArgs& a, const RunArgs& o) {
  const ddmr::Scenario s = load(a);
  check_run_size(s, o, ddmr::kCompareColumns.size());
  const ddmr::OutputKind before = ddmr::output_kind(o.out);
  ddmr::claim_output_dir(o.out, ddmr::OutputKind::compare, o.force);
  const ddmr::CompareResult r = ddmr::compare_to_dir(s, o.out, !o.summary_only);
  if (!r.ok()) return report_failure(r.full, s.simulation.duration, o.out);
  ddmr::remove_stale_outputs(o.out, before, ddmr::OutputKind::compare, !o.summary_only);
  std::fputs(ddmr::saturation_warning(r.full).c_str(), stderr);
  if (!o.quiet) {
    std::fputs(ddmr::compare_human_summary(r, s.supply.regen_efficiency).c_str(), stdout);
    const std::filesystem::path dir(o.out);
    std::printf("wrote %s%s, %s\n", o.summary_only ? "" : ((dir / "timeseries.csv").string() + ", ").c_str(),
                (dir / "summary.json").c_str(), (dir / "scenario.toml").c_str());
  }
  if (o.plot) plot_dir(o.out, o.quiet);
  return ddmr::kExitOk;
}

/// The options of simulate and compare.
void add_run_options(CLI::App* cmd, RunArgs& r) {
  cmd->add_option("--out", r.out, "output folder")->capture_default_str();
  cmd->add_flag("--quiet", r.quiet, "print nothing on success");
  cmd->add_flag("--plot", r.plot, "also draw the figures (DIR/figures/) and DIR/report.html");
  cmd->add_flag("--summary-only", r.summary_only,
                "write summary.json and scenario.toml only, no timeseries.csv");
  cmd->add_flag("--force", r.force,
                "replace another command's outputs in the folder; write a time series over 1 GB");
}

struct SweepArgs {
  std::string file;
  std::string preset;              ///< --preset: the base scenario's preset
  std::vector<std::string> sets;   ///< --set KEY=VALUE on the base scenario
  std::string out = "out";
  unsigned threads = 0;
  bool resume = false, force = false, quiet = false;
  bool progress = false;  ///< --progress: draw the progress bar even when stderr is no terminal
};

/// The rank an MPI launcher gave this process (0 without one): only rank 0 talks.
int launcher_rank() {
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    if (const char* v = std::getenv(var)) return std::atoi(v);
  }
  return 0;
}

int run_sweep(const SweepArgs& a) {
  const bool talk = launcher_rank() == 0;
  std::optional<std::string> preset;
  if (!a.preset.empty()) preset = a.preset;
  const ddmr::SweepSpec spec = ddmr::load_sweep(a.file, preset, a.sets);
  ddmr::claim_output_dir(a.out, ddmr::OutputKind::sweep, a.force);
  ddmr::SweepOptions opt;
  opt.threads = a.threads;
  opt.resume = a.resume;
  opt.force = a.force;
  opt.progress = talk && !a.quiet && (a.progress || ::isatty(STDERR_FILENO) != 0);
  // runaway work: a new sweep estimated at more than an hour needs --force
  opt.max_estimated_s = a.force ? 0.0 : 3600.0;
  const ddmr::SweepReport rep = ddmr::run_sweep(spec, a.out, opt);
  if (!talk) return rep.interrupted ? 128 + rep.signal : ddmr::kExitOk;
  const std::filesystem::path dir(a.out);
  if (rep.interrupted) {
    std::fprintf(stderr,
                 "ddmr: sweep interrupted after %llu of %llu runs; the rows are in %s; "
                 "`ddmr sweep %s --out %s --resume` continues\n",
                 static_cast<unsigned long long>(rep.runs),
                 static_cast<unsigned long long>(spec.runs()), (dir / "sweep.csv.part").c_str(),
                 a.file.c_str(), a.out.c_str());
    return 128 + rep.signal;
  }
  if (!a.quiet) {
    const std::uint64_t ran = rep.runs - rep.resumed_from;
    std::printf("%llu runs (%llu failed, %llu saturated) in %.3g s: %.4g runs/s on %d process%s x "
                "%u thread%s%s\n",
                static_cast<unsigned long long>(ran), static_cast<unsigned long long>(rep.failed),
                static_cast<unsigned long long>(rep.saturated),
                rep.seconds, rep.seconds > 0 ? static_cast<double>(ran) / rep.seconds : 0.0,
                rep.processes, rep.processes == 1 ? "" : "es", rep.threads,
                rep.threads == 1 ? "" : "s",
                rep.resumed_from > 0
                    ? fmt::format(" (resumed after {} rows)", rep.resumed_from).c_str()
                    : "");
    std::printf("wrote %s\n", (dir / "sweep.csv").c_str());
  }
  return ddmr::kExitOk;
}

struct EnduranceArgs {
  std::string out = "out";
  bool quiet = false, plot = false, force = false;
  bool progress = false;     ///< --progress: the bar even when stderr is no terminal
  bool every_cycle = false;  ///< --every-cycle: simulate every cycle (no stepping)
};

/// A progress bar on stderr: the share of the state of charge used.
class SocBar {
 public:
  explicit SocBar(bool on) : on_(on) {}
  ~SocBar() { finish(); }
  /// Clears the bar's line.
  void finish() {
    if (on_ && drawn_) std::fputs("\r\033[K", stderr);
    drawn_ = false;
  }
  void operator()(double f) {
    if (!on_) return;
    const int pct = static_cast<int>(std::floor(100.0 * f));
    if (drawn_ && pct == last_) return;
    last_ = pct;
    drawn_ = true;
    const int width = 40, filled = pct * width / 100;
    std::fprintf(stderr, "\r[%s%s] %3d%% of the charge used", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), pct);
    std::fflush(stderr);
  }

 private:
  bool on_;
  bool drawn_ = false;
  int last_ = -1;
};

int run_endurance_cmd(const ScenarioArgs& a, const EnduranceArgs& o) {
  const ddmr::Scenario s = load(a);
  if (!s.battery) {
    throw ddmr::InputError(ddmr::SourcePos{a.file.empty() ? "command line" : a.file}, "battery",
                           "an endurance run needs a battery", "a [battery] section",
                           "an ideal supply",
                           "add a [battery] (docs/scenario.md; examples/battery_p3dx.toml)");
  }
  const ddmr::OutputKind before = ddmr::output_kind(o.out);
  ddmr::claim_output_dir(o.out, ddmr::OutputKind::endurance, o.force);
  SocBar bar(!o.quiet && (o.progress || ::isatty(STDERR_FILENO) != 0));
  ddmr::EnduranceOptions opt;
  opt.stepping = !o.every_cycle;
  opt.progress = [&bar](double f) { bar(f); };
  const ddmr::EnduranceResult r = ddmr::endurance_to_dir(s, o.out, opt);
  bar.finish();
  if (r.status == ddmr::IntegrationStatus::interrupted) {
    const int sig = ddmr::interrupt_signal();
    std::fprintf(stderr,
                 "ddmr: interrupted by %s; nothing was written to %s (earlier outputs there are "
                 "unchanged)\n",
                 ddmr::signal_name(sig), o.out.c_str());
    return ddmr::kExitInterruptedBase + sig;
  }
  if (!r.ok()) {
    std::fprintf(stderr, "ddmr: endurance failed: %s\n", r.failure.c_str());
    return ddmr::kExitFailed;
  }
  ddmr::remove_stale_outputs(o.out, before, ddmr::OutputKind::endurance);
  if (!r.warning.empty()) std::fprintf(stderr, "warning: %s\n", r.warning.c_str());
  if (!o.quiet) {
    std::fputs(ddmr::endurance_human_summary(r).c_str(), stdout);
    const std::filesystem::path dir(o.out);
    std::printf("wrote %s, %s, %s\n", (dir / "endurance.json").c_str(),
                (dir / "cycles.csv").c_str(), (dir / "scenario.toml").c_str());
  }
  if (o.plot) plot_dir(o.out, o.quiet);
  return ddmr::kExitOk;
}

// ---- ddmr optimize (docs/models.md, "Minimum-energy motion")
struct OptimizeArgs {
  std::string out = "out";
  bool quiet = false, plot = false, force = false;
};

int run_optimize_cmd(const ScenarioArgs& a, const OptimizeArgs& o) {
  const ddmr::Scenario s = load(a);
  std::optional<std::filesystem::path> file;
  if (!a.file.empty()) file = a.file;
  const ddmr::SourcePos where{a.file.empty() ? "command line" : a.file};
  const ddmr::SourcePos duration = ddmr::locate_scenario_key(file, a.sets, "motion.duration");
  const ddmr::OutputKind before = ddmr::output_kind(o.out);
  ddmr::claim_output_dir(o.out, ddmr::OutputKind::optimize, o.force);
  auto interrupted = [&o]() {
    const int sig = ddmr::interrupt_signal();
    std::fprintf(stderr,
                 "ddmr: interrupted by %s; nothing was written to %s (earlier outputs there are "
                 "unchanged)\n",
                 ddmr::signal_name(sig), o.out.c_str());
    return ddmr::kExitInterruptedBase + sig;
  };
  ddmr::OptimizeRun r;
  try {
    r = ddmr::optimize_scenario(s, where, duration, [&](const std::string& key) {
      return ddmr::locate_scenario_key(file, a.sets, key);
    });
  } catch (const ddmr::OptimizeInterrupted&) {
    return interrupted();
  }
  if (ddmr::interrupt_signal() != 0) return interrupted();
  ddmr::write_optimize_outputs(s, r, o.out);
  ddmr::remove_stale_outputs(o.out, before, ddmr::OutputKind::optimize);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!o.quiet) {
    std::fputs(ddmr::optimize_human_summary(r).c_str(), stdout);
    const std::filesystem::path dir(o.out);
    std::printf("wrote %s, %s, %s\n", (dir / "profile.csv").c_str(), (dir / "summary.json").c_str(),
                (dir / "scenario.toml").c_str());
  }
  if (o.plot) {
    ddmr::write_optimize_figures(r, o.out);
    if (!o.quiet) std::printf("wrote the figures in %s\n", (std::filesystem::path(o.out) / "figures").c_str());
  }
  return ddmr::kExitOk;
}
// ---- end ddmr optimize

int run_reproduce(const std::string& out, bool quiet, bool plot, bool force) {
  const ddmr::OutputKind before = ddmr::output_kind(out);
  ddmr::claim_output_dir(out, ddmr::OutputKind::reproduce, force);
  const ddmr::ReproduceReport rep = ddmr::reproduce(out);
  if (const int sig = ddmr::interrupt_signal(); sig != 0) {
    std::fprintf(stderr,
                 "ddmr: interrupted by %s; the runs finished before it are complete in %s, the "
                 "others and checks.json were not written\n",
                 ddmr::signal_name(sig), out.c_str());
    return ddmr::kExitInterruptedBase + sig;
  }
  ddmr::remove_stale_outputs(out, before, ddmr::OutputKind::reproduce);
  if (!quiet) {
    std::fputs(ddmr::format_report(rep).c_str(), stdout);
    std::printf("results in %s/ (checks.json and one folder per run)\n", out.c_str());
  } else if (!rep.all_passed()) {
    std::fputs("ddmr: a reproduce check failed; run without --quiet to see which\n", stderr);
  }
  if (plot) plot_dir(out, quiet);
  return rep.all_passed() ? ddmr::kExitOk : ddmr::kExitFailed;
}

// ---- fit and motor (docs/fit.md)

struct FitArgs {
  std::vector<std::string> data;
  ScenarioArgs scenario;
  std::string fit;
  std::vector<std::string> weights;
  std::string out = "out/fit";
  bool plot = false, quiet = false, force = false;
};

int run_fit(const FitArgs& a) {
  const ddmr::Scenario base = load(a.scenario);
  ddmr::FitSpec spec;
  spec.parameters = ddmr::parse_fit_keys(a.fit, "--fit");
  for (const std::string& w : a.weights) {
    const auto eq = w.find('=');
    double v = -1.0;
    char* end = nullptr;
    const std::string value = eq == std::string::npos ? std::string() : w.substr(eq + 1);
    if (!value.empty()) v = std::strtod(value.c_str(), &end);
    if (eq == std::string::npos || value.empty() || *end != '\0' || !(v >= 0.0) ||
        !std::isfinite(v)) {
      throw ddmr::InputError(ddmr::SourcePos{"--weight"}, "", "must be COLUMN=WEIGHT",
                             "a column name and a finite weight >= 0, e.g. current_right_A=2",
                             ddmr::text::in_quotes(w));
    }
    spec.weights[w.substr(0, eq)] = v;
  }
  std::vector<ddmr::MeasuredData> data;
  for (const std::string& f : a.data) data.push_back(ddmr::read_measured_data(f));
  const ddmr::OutputKind before = ddmr::output_kind(a.out);
  ddmr::claim_output_dir(a.out, ddmr::OutputKind::fit, a.force);
  const ddmr::FitResult r = ddmr::fit_scenario(base, data, spec);
  if (r.interrupted || ddmr::interrupt_signal() != 0) {
    const int sig = ddmr::interrupt_signal();
    std::fprintf(stderr,
                 "ddmr: interrupted by %s; nothing was written to %s (earlier outputs there are "
                 "unchanged)\n",
                 ddmr::signal_name(sig), a.out.c_str());
    return ddmr::kExitInterruptedBase + sig;
  }
  ddmr::write_fit_outputs(a.out, r, data);
  ddmr::remove_stale_outputs(a.out, before, ddmr::OutputKind::fit, true, data.size());
  if (!a.quiet) {
    std::fputs(ddmr::fit_summary_text(r).c_str(), stdout);
    std::printf("wrote %s/fit.json, %s/scenario.toml and the fit_N.csv tables\n", a.out.c_str(),
                a.out.c_str());
  }
  for (const std::string& w : r.warnings)
    if (a.quiet) std::fprintf(stderr, "ddmr: warning: %s\n", w.c_str());
  if (a.plot) {
    const auto report = ddmr::write_fit_report(a.out, r, data);
    if (!a.quiet) std::printf("wrote %s and the figures\n", report.c_str());
  }
  return r.converged ? ddmr::kExitOk : ddmr::kExitFailed;
}

int run_motor(const ScenarioArgs& a, const std::string& out, bool plot) {
  const ddmr::Scenario s = load(a);
  std::fputs(ddmr::motor_sheet_text(s).c_str(), stdout);
  if (plot) {
    const auto figs = ddmr::write_xy_figures(out, ddmr::motor_sheet_figures(s));
    for (const auto& f : figs) std::printf("wrote %s\n", f.svg.c_str());
  }
  return ddmr::kExitOk;
}

struct SynthArgs {
  ScenarioArgs scenario;
  std::string columns, speeds, out;
  double noise = 0.0;
  std::uint64_t seed = 1;
};

/// Splits "a,b,c" on commas.
std::vector<std::string> comma_list(const std::string& s) {
  std::vector<std::string> v;
  std::size_t a = 0;
  while (a <= s.size()) {
    auto b = s.find(',', a);
    if (b == std::string::npos) b = s.size();
    if (b > a) v.push_back(s.substr(a, b - a));
    a = b + 1;
  }
  return v;
}

int run_synth(const SynthArgs& a) {
  const ddmr::Scenario s = load(a.scenario);
  std::string text;
  if (!a.speeds.empty()) {
    std::vector<double> v;
    for (const std::string& x : comma_list(a.speeds)) {
      char* end = nullptr;
      const double d = std::strtod(x.c_str(), &end);
      if (*end != '\0' || !std::isfinite(d) || d < 0.0)
        throw ddmr::InputError(ddmr::SourcePos{"--speeds"}, "", "must be speeds >= 0 in m/s",
                               "a list such as 0.1,0.2,0.5", ddmr::text::in_quotes(x));
      v.push_back(d);
    }
    text = ddmr::synthesize_steady_power(s, v, a.noise, a.seed);
  } else {
    text = ddmr::synthesize_timeseries(s, comma_list(a.columns), a.noise, a.seed);
  }
  ddmr::write_file_atomic(a.out, text);
  return ddmr::kExitOk;
}

// ---- mission (docs/mission.md)
struct MissionArgs {
  std::string file;
  std::vector<std::string> sets;
  std::string out = "out";
  bool quiet = false, plot = false, force = false, summary_only = false;
};

int run_mission_cmd(const MissionArgs& a) {
  if (a.summary_only && a.plot) {
    throw ddmr::InputError(ddmr::SourcePos{"command line"}, "--plot", "needs the time series",
                           "--plot or --summary-only, not both");
  }
  const ddmr::MissionSpec m = ddmr::load_mission(a.file, a.sets);
  const ddmr::OutputKind before = ddmr::output_kind(a.out);
  ddmr::claim_output_dir(a.out, ddmr::OutputKind::mission, a.force);
  const ddmr::MissionResult r = ddmr::run_mission_to_dir(m, a.out, !a.summary_only);
  if (r.status == ddmr::IntegrationStatus::interrupted) {
    const int sig = ddmr::interrupt_signal();
    std::fprintf(stderr,
                 "ddmr: interrupted by %s; nothing was written to %s (earlier outputs there are "
                 "unchanged)\n",
                 ddmr::signal_name(sig), a.out.c_str());
    return ddmr::kExitInterruptedBase + sig;
  }
  if (!r.ok()) {
    std::fprintf(stderr, "ddmr: integration failed: %s\n", r.failure.c_str());
    return ddmr::kExitFailed;
  }
  ddmr::remove_stale_outputs(a.out, before, ddmr::OutputKind::mission, !a.summary_only);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!a.quiet) {
    std::fputs(ddmr::mission_human_summary(m, r).c_str(), stdout);
    const std::filesystem::path dir(a.out);
    std::printf("wrote %s%s, %s, %s, %s\n",
                a.summary_only ? "" : ((dir / "timeseries.csv").string() + ", ").c_str(),
                (dir / "legs.csv").c_str(), (dir / "path.csv").c_str(),
                (dir / "summary.json").c_str(), (dir / "scenario.toml").c_str());
  }
  if (a.plot) plot_dir(a.out, a.quiet);
  return ddmr::kExitOk;
}
// ---- end mission

}  // namespace

// Longer than 80 lines because it is the list of the commands and their options (the CLI11
// tree), then one dispatch; the work of each command is in its run_* function above.
int main(int argc, char** argv) {
  CLI::App app{"ddmr: energy of a differential-drive mobile robot from the physics of its DC motors "
               "and its body"};
  app.footer(footer_of("  1  a check or a run failed (see the command's --help)\n", true, true,
                       false));
  app.set_version_flag("--version", std::string("ddmr ") + ddmr::kVersion);
  app.require_subcommand(1);

  ScenarioArgs sim_args;
  RunArgs sim_run;
  CLI::App* sim = app.add_subcommand("simulate", "simulate a scenario; writes DIR/timeseries.csv, "
                                                 "DIR/summary.json and DIR/scenario.toml");
  add_scenario_options(sim, sim_args);
  add_run_options(sim, sim_run);
  sim->footer(footer_of("  1  the integration failed: the time, the cause and a hint go to stderr\n",
                        true, true, true));

  ScenarioArgs cmp_args;
  RunArgs cmp_run;
  CLI::App* cmp = app.add_subcommand(
      "compare", "run the full, mixed and motor energy models on the same motion (the paper's Fig. "
                 "11, 12); writes DIR/timeseries.csv, DIR/summary.json and DIR/scenario.toml");
  add_scenario_options(cmp, cmp_args);
  add_run_options(cmp, cmp_run);
  cmp->footer(footer_of("  1  the full model's integration failed (time, cause and hint on stderr)\n",
                        true, true, true));

  std::string rep_out = "results";
  CLI::App* rep = app.add_subcommand("reproduce", "run the paper's three tests and check them");
  rep->add_option("--out", rep_out, "output folder")->capture_default_str();
  bool rep_force = false;
  rep->add_flag("--force", rep_force, "replace another command's outputs in the folder");
  bool rep_quiet = false;
  rep->add_flag("--quiet", rep_quiet, "print nothing unless a check fails");
  bool rep_plot = false;
  rep->add_flag("--plot", rep_plot,
                "also draw each run's figures (DIR/NAME/figures/) and DIR/report.html");
  rep->footer(footer_of("  1  a check failed, or a run's integration failed\n", true, false, true));

  std::string plot_in;
  bool plot_quiet = false;
  CLI::App* plt = app.add_subcommand(
      "plot", "draw the figures (DIR/figures/) and DIR/report.html of an existing output folder "
              "of simulate, compare, reproduce, endurance or mission");
  plt->add_option("dir", plot_in, "output folder")->required();
  plt->add_flag("--quiet", plot_quiet, "print nothing on success");
  plt->footer(footer_of("  1  gnuplot is missing or failed\n", false, false, false,
                        "  2  bad input: the command line, or the folder is missing or is not an\n"
                        "     output folder of ddmr simulate, compare, reproduce, endurance or\n"
                        "     mission (a mission folder written with --summary-only has no time\n"
                        "     series to draw)\n"));

  ScenarioArgs par_args;
  CLI::App* par = app.add_subcommand("params", "print the resolved scenario as TOML to copy and edit");
  add_scenario_options(par, par_args);
  par->footer(footer_of("", false, true, false));

  SweepArgs swp_args;
  CLI::App* swp = app.add_subcommand(
      "sweep", "run a base scenario over axes of parameter values (grid or zip), in parallel; "
               "writes DIR/sweep.csv, one row per run (docs/sweep.md)");
  swp->add_option("sweep", swp_args.file, "sweep file (TOML)")->required();
  swp->add_option("--preset", swp_args.preset, "robot preset of the base scenario (see `ddmr presets`)");
  swp->add_option("--set", swp_args.sets,
                  "override one key of the base scenario, KEY=VALUE (repeatable; an axis of the "
                  "same key wins)")
      ->take_all()
      ->allow_extra_args(false);
  swp->add_option("--out", swp_args.out, "output folder")->capture_default_str();
  swp->add_option("--threads", swp_args.threads, "worker threads per process (0: one per core)")
      ->capture_default_str();
  swp->add_flag("--resume", swp_args.resume, "continue an interrupted sweep in the output folder");
  swp->add_flag("--force", swp_args.force,
                "overwrite a sweep already in the output folder, and run a sweep estimated at "
                "more than an hour");
  swp->add_flag("--progress", swp_args.progress,
                "draw the progress bar (rate, time left) even when stderr is not a terminal");
  swp->add_flag("--quiet", swp_args.quiet, "no progress bar and no summary");
  swp->footer(std::string("Exit codes:\n  0  success (a run that fails is a row with its cause in "
                          "`status`)\n") +
              kBadInputLine +
              "  2  also: a new sweep estimated at more than an hour (from timed sample runs),\n"
              "     without --force\n"
              "  130, 143  interrupted: every finished run stays in DIR/sweep.csv.part, and --resume\n"
              "     continues\nSweep files: docs/sweep.md; scenario keys: docs/scenario.md.\n");

  ScenarioArgs end_args;
  EnduranceArgs end_run;
  CLI::App* endu = app.add_subcommand(
      "endurance", "repeat the scenario as a cycle until the battery's cutoff; writes "
                   "DIR/endurance.json, DIR/cycles.csv and DIR/scenario.toml (docs/endurance.md)");
  add_scenario_options(endu, end_args);
  endu->add_option("--out", end_run.out, "output folder")->capture_default_str();
  endu->add_flag("--quiet", end_run.quiet, "no progress bar and no summary");
  endu->add_flag("--plot", end_run.plot,
                 "also draw the figures (DIR/figures/) and DIR/report.html");
  endu->add_flag("--force", end_run.force, "replace another command's outputs in the folder");
  endu->add_flag("--progress", end_run.progress,
                 "draw the progress bar even when stderr is not a terminal");
  endu->add_flag("--every-cycle", end_run.every_cycle,
                 "simulate every cycle instead of stepping over repeating ones");
  endu->footer(footer_of("  1  a cycle's integration failed, or a cycle uses no charge (the "
                         "cutoff is never reached)\n",
                         true, true, true,
                         "  2  bad input: as for simulate, and a scenario without a [battery]\n"));
  // ---- ddmr optimize
  ScenarioArgs opt_args;
  OptimizeArgs opt_run;
  CLI::App* optc = app.add_subcommand(
      "optimize", "the minimum-energy wheel-speed profile of the scenario's [motion] move; writes "
                  "DIR/profile.csv, DIR/summary.json and DIR/scenario.toml");
  add_scenario_options(optc, opt_args);
  optc->add_option("--out", opt_run.out, "output folder")->capture_default_str();
  optc->add_flag("--quiet", opt_run.quiet, "print nothing but warnings");
  optc->add_flag("--plot", opt_run.plot,
                 "also draw speed, voltage and power of the optimum against the trapezoid "
                 "(DIR/figures/)");
  optc->add_flag("--force", opt_run.force, "replace another command's outputs in the folder");
  optc->footer(footer_of("", true, true, true,
                         "  2  bad input: as for simulate; a move that is infeasible in its\n"
                         "     duration within the limits (the message gives the shortest feasible\n"
                         "     duration); a scenario the optimizer does not take (no trapezoid\n"
                         "     or sequence [motion] with durations, inductance, Stribeck\n"
                         "     friction, a slope on a turn), located at the key\n"));
  // ---- end ddmr optimize
  // ---- fit and motor (docs/fit.md)
  FitArgs fit_args;
  CLI::App* fitc = app.add_subcommand(
      "fit", "estimate scenario keys from measured data (time series or steady-state tables); "
             "writes DIR/fit.json, DIR/scenario.toml and DIR/fit_N.csv (docs/fit.md)");
  fitc->add_option("data", fit_args.data, "data files (CSV), fitted together")->required();
  fitc->add_option("--scenario", fit_args.scenario.file, "base scenario (TOML); omitted: the preset's");
  fitc->add_option("--preset", fit_args.scenario.preset, "robot preset to start from (see `ddmr presets`)");
  fitc->add_option("--set", fit_args.scenario.sets, "override one key, KEY=VALUE (repeatable)")
      ->take_all()
      ->allow_extra_args(false);
  fitc->add_option("--fit", fit_args.fit,
                   "keys to fit, KEY[,KEY...]; KEY=KEY2 fits one value for both (K_t = K_e)")
      ->required();
  fitc->add_option("--weight", fit_args.weights,
                   "weight of a measured column, COLUMN=W (repeatable; default 1 after scaling "
                   "each column by its RMS)")
      ->take_all()
      ->allow_extra_args(false);
  fitc->add_option("--out", fit_args.out, "output folder")->capture_default_str();
  fitc->add_flag("--plot", fit_args.plot,
                 "also draw measured against fitted and the residuals (DIR/figures/, DIR/report.html)");
  fitc->add_flag("--quiet", fit_args.quiet, "print nothing but warnings");
  fitc->add_flag("--force", fit_args.force,
                 "replace another command's outputs in DIR (refused otherwise)");
  fitc->footer(footer_of("  1  the solver did not converge (the outputs are written, with its "
                         "message in fit.json)\n",
                         false, true, true,
                         "  2  bad input: a data file (FILE:LINE:COL: column: problem), the base "
                         "scenario,\n     --set, --fit (an unknown or non-numeric key), --weight, "
                         "or the output folder\n"));
  fitc->set_version_flag("--version", std::string("ddmr ") + ddmr::kVersion);

  ScenarioArgs mot_args;
  std::string mot_out = "out/motor";
  bool mot_plot = false;
  CLI::App* mot = app.add_subcommand(
      "motor", "print the motor's datasheet and constants (motor.datasheet derives them); --plot "
               "draws its speed, current, efficiency and power against torque");
  add_scenario_options(mot, mot_args);
  mot->add_option("--out", mot_out, "folder of the figures (--plot)")->capture_default_str();
  mot->add_flag("--plot", mot_plot, "draw DIR/figures/motor_*.svg and .png");
  mot->footer(footer_of("", false, true, true,
                        "  2  bad input: the scenario or a --set flag (a datasheet that implies "
                        "creating\n     energy, or given beside the constants it derives)\n"));
  mot->set_version_flag("--version", std::string("ddmr ") + ddmr::kVersion);

  SynthArgs syn_args;
  CLI::App* syn = app.add_subcommand(
      "synth", "write a synthetic data file for `ddmr fit` from a run of the scenario, with "
               "seeded noise (docs/fit.md)");
  add_scenario_options(syn, syn_args.scenario);
  syn->add_option("--columns", syn_args.columns,
                  "measured outputs of the time series, e.g. current_right_A,wheel_speed_right_radps")
      ->default_str("current_right_A,current_left_A,wheel_speed_right_radps,wheel_speed_left_radps");
  syn_args.columns = "current_right_A,current_left_A,wheel_speed_right_radps,wheel_speed_left_radps";
  syn->add_option("--speeds", syn_args.speeds,
                  "a steady-state table (speed_mps, power_W) at these speeds instead, m/s");
  syn->add_option("--noise", syn_args.noise,
                  "Gaussian noise, a fraction of each column's RMS (e.g. 0.01)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  syn->add_option("--seed", syn_args.seed, "seed of the noise")->capture_default_str();
  syn->add_option("--out", syn_args.out, "the CSV file to write")->required();
  syn->footer(footer_of("", false, true, false));
  syn->set_version_flag("--version", std::string("ddmr ") + ddmr::kVersion);
  // ---- end fit and motor
  // ---- mission
  MissionArgs mis_args;
  CLI::App* misc = app.add_subcommand(
      "mission", "drive a mission's legs (paths, payloads, dwells) with a path follower; writes "
                 "DIR/timeseries.csv, DIR/legs.csv, DIR/path.csv, DIR/summary.json and "
                 "DIR/scenario.toml (docs/mission.md)");
  misc->add_option("mission", mis_args.file, "mission file (TOML)")->required();
  misc->add_option("--set", mis_args.sets,
                   "override one key, KEY=VALUE: a mission key (limits.max_speed=0.4, "
                   "leg[2].payload_mass=3) or a robot key (motor.resistance=0.8); repeatable")
      ->take_all()
      ->allow_extra_args(false);
  misc->add_option("--out", mis_args.out, "output folder")->capture_default_str();
  misc->add_flag("--quiet", mis_args.quiet, "print nothing but warnings");
  misc->add_flag("--plot", mis_args.plot,
                 "also draw the map, speed and power along s, energy per leg and SoC (DIR/figures/) "
                 "and DIR/report.html");
  misc->add_flag("--summary-only", mis_args.summary_only,
                 "write legs.csv, summary.json and scenario.toml only, no timeseries.csv");
  misc->add_flag("--force", mis_args.force, "replace another command's outputs in the folder");
  misc->footer(footer_of("  1  a leg's integration failed (the leg and the cause go to stderr)\n",
                         true, false, true,
                         "  2  bad input: the mission file, its robot file, a --set flag or the\n"
                         "     output folder; one line: FILE:LINE:COL: key.path: problem; expected\n"
                         "     ..., got ... [hint: ...]\n"));
  misc->set_version_flag("--version", std::string("ddmr ") + ddmr::kVersion);
  // ---- end mission
  CLI::App* pre = app.add_subcommand("presets", "list the robot presets");
  pre->footer("Exit codes:\n  0  success\n");

  std::string help_key;
  CLI::App* hlp = app.add_subcommand(
      "help", "print a scenario key's unit, domain, default and documentation; without KEY, "
              "list the keys");
  hlp->add_option("key", help_key, "a scenario key, e.g. motor.resistance");
  hlp->footer("Exit codes:\n  0  success\n  2  an unknown key (with a did-you-mean)\n");
  for (CLI::App* cmd : {sim, cmp, rep, plt, par, swp, endu, optc, pre, hlp}) {
    cmd->set_version_flag("--version", std::string("ddmr ") + ddmr::kVersion);
  }

  try {
    ddmr::cli::check_command_line(app, argc, argv);
    app.parse(argc, argv);
  } catch (const ddmr::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return ddmr::kExitBadInput;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s\n", ddmr::cli::command_line_error(app, e).what());
    return ddmr::kExitBadInput;
  }

  // SIGINT and SIGTERM stop a run cleanly: its temporary files are removed (interrupt.hpp).
  const ddmr::InterruptScope interrupts;
  try {
    if (sim->parsed()) return run_simulate(sim_args, sim_run);
    if (cmp->parsed()) return run_compare(cmp_args, cmp_run);
    if (rep->parsed()) return run_reproduce(rep_out, rep_quiet, rep_plot, rep_force);
    if (swp->parsed()) return run_sweep(swp_args);
    if (endu->parsed()) return run_endurance_cmd(end_args, end_run);
    if (optc->parsed()) return run_optimize_cmd(opt_args, opt_run);
    if (fitc->parsed()) return run_fit(fit_args);  // ---- fit and motor
    if (mot->parsed()) return run_motor(mot_args, mot_out, mot_plot);
    if (syn->parsed()) return run_synth(syn_args);
    if (misc->parsed()) return run_mission_cmd(mis_args);  // ---- mission
    if (plt->parsed()) {
      plot_dir(plot_in, plot_quiet);
      return ddmr::kExitOk;
    }
    if (par->parsed()) {
      std::fputs(ddmr::scenario_to_toml(load(par_args)).c_str(), stdout);
      return ddmr::kExitOk;
    }
    if (hlp->parsed()) {
      std::fputs((help_key.empty() ? ddmr::scenario_key_list() : ddmr::scenario_key_help(help_key))
                     .c_str(),
                 stdout);
      return ddmr::kExitOk;
    }
    if (pre->parsed()) {
      for (const ddmr::Preset& p : ddmr::presets()) {
        std::printf("%-13s %s\n", p.name.c_str(), p.description.c_str());
      }
      return ddmr::kExitOk;
    }
  } catch (const ddmr::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return ddmr::kExitBadInput;
  } catch (const ddmr::PlotError& e) {
    std::fprintf(stderr, "ddmr: %s\n", e.what());
    return ddmr::kExitFailed;
  }
  return ddmr::kExitOk;
}
