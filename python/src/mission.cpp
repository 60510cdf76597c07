// (mission file or text, --set) => ddmr.Mission; (mission) => ddmr.MissionResult: the run of
// `ddmr mission`, its summary.json as a dict and its timeseries.csv as numpy arrays, the GIL
// released while it runs; (missions) => their results on the C++ batch (run_mission_batch, mission.hpp)
#include <filesystem>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "columns.hpp"
#include "convert.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/mission/mission.hpp"
#include "ddmr/mission/mission_output.hpp"

namespace ddmr::python {
namespace {

/// ddmr.Mission: a mission file resolved (the robot and its planned legs).
struct Mission {
  MissionSpec spec;
};

/// ddmr.MissionResult: the mission, what it did, and its rows if asked for.
struct MissionRun {
  MissionSpec spec;
  MissionResult result;
  py::object timeseries = py::none();
  py::object summary_cache;

  py::object summary() {
    if (!summary_cache) summary_cache = to_python(mission_summary_json(spec, result));
    return summary_cache;
  }
};

/// Takes each row into columns as the mission's timeseries.csv holds them (kSampleColumns, the
/// path's columns, then kBatteryColumns with a battery), each value through text::csv_number as
/// the CSV writer formats it, so that the arrays equal the file's values bit for bit.
class MissionColumnSink final : public MissionSink {
 public:
  explicit MissionColumnSink(bool with_battery) : with_battery_(with_battery) {
    for (const SampleColumn& c : kSampleColumns) store_.add_column(c.name);
    for (std::string_view c : kMissionPathColumns) store_.add_column(c);
    if (with_battery)
      for (const SampleColumn& c : kBatteryColumns) store_.add_column(c.name);
  }
  void on_row(const MissionRow& r) override {
    std::size_t i = 0;
    for (const SampleColumn& c : kSampleColumns) store_.columns[i++].push_back(text::csv_number(r.sample.*c.field));
    store_.columns[i++].push_back(r.leg);
    store_.columns[i++].push_back(text::csv_number(r.s_m));
    store_.columns[i++].push_back(text::csv_number(r.cross_track_m));
    store_.columns[i++].push_back(text::csv_number(r.heading_error_rad));
    if (with_battery_)
      for (const SampleColumn& c : kBatteryColumns) store_.columns[i++].push_back(text::csv_number(r.sample.*c.field));
  }
  ColumnStore& store() { return store_; }

 private:
  ColumnStore store_;
  bool with_battery_ = false;
};

/// A path, or TOML text (a str with a line break, or one that names no file), as load_scenario
/// tells them apart.
Mission load(const py::object& path_or_text, const py::object& sets) {
  const std::vector<std::string> flags = set_flags(sets);
  if (py::isinstance<py::str>(path_or_text)) {
    const std::string s = path_or_text.cast<std::string>();
    std::error_code ec;
    if (s.find('\n') != std::string::npos || !std::filesystem::exists(s, ec)) {
      if (s.find('\n') != std::string::npos || s.find('=') != std::string::npos)
        return Mission{load_mission_text(s, "<string>", flags)};
    }
    return Mission{load_mission(s, flags)};
  }
  const std::string p = py::str(py::module_::import("os").attr("fspath")(path_or_text));
  return Mission{load_mission(p, flags)};
}

MissionRun run(const Mission& m, bool timeseries) {
  MissionRun out;
  out.spec = m.spec;
  std::optional<MissionColumnSink> sink;
  if (timeseries) sink.emplace(out.spec.robot.battery.has_value());
  StopGuard guard;
  RunOptions options;
  options.stop = guard.stop();
  {
    py::gil_scoped_release unlocked;
    out.result = run_mission(out.spec, sink ? &*sink : nullptr, options);
  }
  if (out.result.ok() && guard.interrupted()) {
    out.result.status = IntegrationStatus::interrupted;
    out.result.failure = "interrupted";
  }
  guard.finish();  // Ctrl-C: KeyboardInterrupt
  if (sink) out.timeseries = to_dict(std::move(sink->store()));
  return out;
}

std::vector<MissionRun> run_many(const std::vector<Mission>& ms, unsigned threads) {
  std::vector<MissionSpec> specs;
  specs.reserve(ms.size());
  for (const Mission& m : ms) specs.push_back(m.spec);
  std::vector<MissionResult> results(specs.size());
  StopGuard guard;
  RunOptions options;
  options.stop = guard.stop();
  {
    py::gil_scoped_release unlocked;
    run_mission_batch(specs, results, threads, options);
  }
  guard.finish();
  std::vector<MissionRun> out(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    out[i].spec = std::move(specs[i]);
    out[i].result = std::move(results[i]);
  }
  return out;
}

}  // namespace

void bind_mission(py::module_& m) {
  py::class_<Mission>(m, "Mission", "A mission file resolved: its robot and its planned legs (docs/mission.md).")
      .def_property_readonly("legs", [](const Mission& x) { return x.spec.legs.size(); },
                             "Number of legs in one round.")
      .def_property_readonly("repeat", [](const Mission& x) { return x.spec.repeat; },
                             "Rounds of the legs (`repeat`).")
      .def_property_readonly("robot", [](const Mission& x) { return x.spec.robot; },
                             "The robot as resolved, a ddmr.Scenario (a copy).")
      .def_property_readonly("source", [](const Mission& x) { return x.spec.source; },
                             "The mission file as given (\"<string>\" for TOML text).")
      .def("__repr__", [](const Mission& x) {
        return "<ddmr.Mission legs=" + std::to_string(x.spec.legs.size()) + " source=" + x.spec.source + ">";
      });
  py::class_<MissionRun>(m, "MissionResult", "The outcome of ddmr.run_mission: ok, status, summary, timeseries.")
      .def_property_readonly("ok", [](const MissionRun& r) { return r.result.ok(); },
                             "True if every leg's run finished.")
      .def_property_readonly("status", [](const MissionRun& r) { return integration_status_name(r.result.status); },
                             "\"ok\", or what stopped the failed leg's run.")
      .def_property_readonly("failure", [](const MissionRun& r) { return r.result.failure; },
                             "Which leg failed and why, as `ddmr mission` prints it; \"\" when ok.")
      .def_property_readonly("summary", &MissionRun::summary,
                             "summary.json of `ddmr mission` as a dict (totals, legs, warnings; built on first use).")
      .def_property_readonly("warnings", [](const MissionRun& r) { return r.result.warnings; },
                             "The warnings `ddmr mission` prints (saturated legs, a cutoff, ...).")
      .def_property_readonly("timeseries", [](const MissionRun& r) { return r.timeseries; },
                             "timeseries.csv as {column: numpy array}, or None for timeseries=False.")
      .def("__repr__", [](const MissionRun& r) {
        return "<ddmr.MissionResult status=" + integration_status_name(r.result.status) +
               " legs=" + std::to_string(r.result.legs.size()) + ">";
      });
  m.def("load_mission", &load, py::arg("path_or_toml_text"), py::kw_only(), py::arg("set") = py::none(),
        R"doc(Reads a mission, as `ddmr mission FILE --set KEY=VALUE ...` does.

path_or_toml_text: a mission file (str or os.PathLike) or TOML text (a str with a line break).
set: {key: value} (or "KEY=VALUE" strings): mission keys (limits.max_speed, leg[1].payload_mass,
    follower.lookahead_dist, repeat) and robot keys (motor.resistance), as --set flags.
Raises ddmr.InputError with the CLI's message and position.)doc");
  m.def("run_mission", &run, py::arg("mission"), py::kw_only(), py::arg("timeseries") = false,
        R"doc(Runs a mission, as `ddmr mission` does (timeseries=False: its summary only).

Returns a ddmr.MissionResult: .ok, .status, .failure, .summary (summary.json as a dict: totals,
legs, warnings), .warnings and .timeseries (timeseries.csv as numpy arrays; None without
timeseries). The GIL is released during the run; Ctrl-C raises KeyboardInterrupt.)doc");
  m.def("run_missions", &run_many, py::arg("missions"), py::kw_only(), py::arg("threads") = 0,
        R"doc(Runs many missions summary-only on `threads` workers (0: one per core), the GIL released.

Returns one ddmr.MissionResult per mission, in order; each depends only on its mission, so the
results are the same for any thread count.)doc");
}

}  // namespace ddmr::python
