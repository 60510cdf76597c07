// (scenario) => ddmr.OptimizeResult: the run of `ddmr optimize`, its summary.json as a dict and
// its profile.csv as numpy arrays, the GIL released while it runs
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "columns.hpp"
#include "convert.hpp"
#include "ddmr/optimize/optimize_run.hpp"

namespace ddmr::python {
namespace {

/// ddmr.OptimizeResult: the scenario, the optimizer's run and profile.csv's columns.
struct Optimization {
  Scenario scenario;
  OptimizeRun run;
  py::object profile = py::none();
  py::object summary_cache;

  py::object summary() {
    if (!summary_cache) summary_cache = to_python(optimize_summary_json(scenario, run));
    return summary_cache;
  }
};

/// The scenario's file, if it came from one that still exists (a scenario read from a string or
/// a preset has none): errors are located in it as the CLI locates them.
std::optional<std::filesystem::path> scenario_file(const Scenario& s) {
  std::error_code ec;
  if (s.source.empty() || !std::filesystem::is_regular_file(s.source, ec)) return std::nullopt;
  return std::filesystem::path(s.source);
}

Optimization run_optimize(const Scenario& s) {
  Optimization out;
  out.scenario = s;
  const std::optional<std::filesystem::path> file = scenario_file(s);
  const SourcePos where{file ? file->string() : std::string("command line")};
  const SourcePos duration = locate_scenario_key(file, {}, "motion.duration");
  StopGuard guard;
  bool stopped = false;
  {
    py::gil_scoped_release unlocked;
    try {
      out.run = optimize_scenario(out.scenario, where, duration, [&](const std::string& key) {
        return locate_scenario_key(file, {}, key);
      });
    } catch (const OptimizeInterrupted&) {
      stopped = true;
    }
  }
  // Ctrl-C: KeyboardInterrupt from Python's handler; a signal it let pass still leaves no result
  const bool signalled = guard.finish();
  if (stopped || signalled) throw std::runtime_error("ddmr.optimize: interrupted; no result");
  // profile.csv's columns: its values are written with 17 significant digits, so the file reads
  // back to these doubles exactly
  ColumnStore store;
  store.add_column("time_s");
  store.add_column("wheel_speed_right_radps");
  store.add_column("wheel_speed_left_radps");
  store.columns[0] = out.run.time_s;
  store.columns[1] = out.run.wheel_right_radps;
  store.columns[2] = out.run.wheel_left_radps;
  out.profile = to_dict(std::move(store));
  return out;
}

}  // namespace

void bind_optimize(py::module_& m) {
  py::class_<Optimization>(m, "OptimizeResult",
                           "The outcome of ddmr.optimize: summary (summary.json) and profile (profile.csv).")
      .def_property_readonly("summary", &Optimization::summary,
                             "summary.json of `ddmr optimize` as a dict: optimal.*, trapezoid.*, "
                             "best_trapezoid.*, saving_percent.*, resimulated.* (built on first use).")
      .def_property_readonly("profile", [](const Optimization& r) { return r.profile; },
                             "profile.csv as {column: numpy array}: time_s, wheel_speed_right_radps, "
                             "wheel_speed_left_radps (views of one buffer, no copy).")
      .def_property_readonly("method", [](const Optimization& r) { return r.run.optimum.method; },
                             "\"closed_form\" or \"collocation\".")
      .def_property_readonly("warnings", [](const Optimization& r) { return r.run.warnings; },
                             "The warnings `ddmr optimize` prints (e.g. a re-simulation that disagrees).")
      .def("__repr__", [](const Optimization& r) {
        return "<ddmr.OptimizeResult method=" + r.run.optimum.method + ">";
      });
  m.def("optimize", &run_optimize, py::arg("scenario"),
        R"doc(The minimum-energy profile of the scenario's [motion] move, as `ddmr optimize`.

Returns a ddmr.OptimizeResult: .summary (its summary.json as a dict), .profile (profile.csv as
numpy arrays), .method and .warnings. An infeasible move, or a scenario the optimizer does not
take, raises ddmr.InputError (the CLI's exit 2) with the CLI's message. The GIL is released;
Ctrl-C stops the full-model runs and raises KeyboardInterrupt.)doc");
}

}  // namespace ddmr::python
