// (scenario, timeseries?) => ddmr.Result: the run of `ddmr simulate` (and of `ddmr compare`), its
// summary.json as a dict and its timeseries.csv as numpy arrays, the GIL released while it runs
#include <optional>
#include <string>

#include "bindings.hpp"
#include "columns.hpp"
#include "convert.hpp"
#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/sim/compare.hpp"
#include "ddmr/sim/simulate.hpp"

namespace ddmr::python {
namespace {

/// Takes each output row into columns, as timeseries.csv holds them: kSampleColumns, then
/// kBatteryColumns for a run with a battery, each value through text::csv_number (as the CSV
/// writer formats it), so that the arrays equal the file's values bit for bit.
class ColumnSink : public SampleSink {
 public:
  ColumnSink(bool with_battery, std::size_t rows) {
    for (const SampleColumn& c : kSampleColumns) store_.add_column(c.name);
    if (with_battery)
      for (const SampleColumn& c : kBatteryColumns) store_.add_column(c.name);
    store_.reserve(rows);
    with_battery_ = with_battery;
  }
  void on_sample(const Sample& s) override {
    std::size_t i = 0;
    for (const SampleColumn& c : kSampleColumns) store_.columns[i++].push_back(text::csv_number(s.*c.field));
    if (with_battery_)
      for (const SampleColumn& c : kBatteryColumns) store_.columns[i++].push_back(text::csv_number(s.*c.field));
  }
  ColumnStore& store() { return store_; }

 private:
  ColumnStore store_;
  bool with_battery_ = false;
};

/// The rows of a comparison, as its timeseries.csv holds them (kCompareColumns).
class CompareColumnSink : public CompareSink {
 public:
  explicit CompareColumnSink(std::size_t rows) {
    for (const CompareColumn& c : kCompareColumns) store_.add_column(c.name);
    store_.reserve(rows);
  }
  void on_row(const CompareRow& r) override {
    std::size_t i = 0;
    for (const CompareColumn& c : kCompareColumns) store_.columns[i++].push_back(text::csv_number(c.value(r)));
  }
  ColumnStore& store() { return store_; }

 private:
  ColumnStore store_;
};

/// Rows a run on its output clock writes (for the reserve; a guess is fine).
std::size_t expected_rows(const Scenario& s) {
  const double n = s.simulation.duration / s.simulation.output_interval;
  return n > 0 && n < 1e7 ? static_cast<std::size_t>(n) + 2 : 0;
}

/// A run's outcome as `ddmr simulate` treats it: a signal during an ok run marks it interrupted.
void mark_interrupted(SimulationResult& r) {
  r.status = IntegrationStatus::interrupted;
  r.failure_time_s = r.final.time_s;
  r.failure_cause = "interrupted";
}

/// ddmr.Result: a run's scenario and result; the summary dict is built on first use.
struct Result {
  Scenario scenario;
  SimulationResult result;
  py::object timeseries = py::none();
  py::object summary_cache;

  py::object summary() {
    if (!summary_cache) summary_cache = to_python(summary_json(scenario, result));
    return summary_cache;
  }
};

/// ddmr.CompareResult: a comparison's scenario and result.
struct Comparison {
  Scenario scenario;
  CompareResult result;
  py::object timeseries = py::none();
  py::object summary_cache;

  py::object summary() {
    if (!summary_cache) summary_cache = to_python(compare_summary_json(scenario, result));
    return summary_cache;
  }
};

Result run_simulate(const Scenario& s, bool timeseries) {
  Result out;
  out.scenario = s;
  // as `ddmr simulate`: the output clock runs for the time series, and for a speed-controlled run
  // always (its tracking error is measured at the rows); otherwise summary only
  RunOptions options;
  options.output_clock = timeseries || s.motion.has_value();
  std::optional<ColumnSink> sink;
  if (timeseries) sink.emplace(s.battery.has_value(), expected_rows(s));
  StopGuard guard;
  options.stop = guard.stop();
  {
    py::gil_scoped_release unlocked;
    out.result = simulate(out.scenario, sink ? &*sink : nullptr, options);
  }
  if (out.result.ok() && guard.interrupted()) mark_interrupted(out.result);
  guard.finish();  // Ctrl-C: KeyboardInterrupt
  if (sink) out.timeseries = to_dict(std::move(sink->store()));
  return out;
}

Comparison run_compare(const Scenario& s, bool timeseries) {
  Comparison out;
  out.scenario = s;
  // the mixed and motor models are costed over the rows, so the rows are computed either way
  CompareColumnSink sink(timeseries ? expected_rows(s) : 0);
  StopGuard guard;
  RunOptions options;
  options.stop = guard.stop();
  {
    py::gil_scoped_release unlocked;
    out.result = compare_models(out.scenario, timeseries ? &sink : nullptr, options);
  }
  if (out.result.ok() && guard.interrupted()) mark_interrupted(out.result.full);
  guard.finish();
  if (timeseries) out.timeseries = to_dict(std::move(sink.store()));
  return out;
}

}  // namespace

void bind_run(py::module_& m) {
  py::class_<Result>(m, "Result", "The outcome of ddmr.simulate: ok, status, summary, timeseries.")
      .def_property_readonly("ok", [](const Result& r) { return r.result.ok(); },
                             "True if the run finished (status == \"ok\").")
      .def_property_readonly("status", [](const Result& r) { return integration_status_name(r.result.status); },
                             "\"ok\", or what stopped the run (\"step size underflow\", \"interrupted\", ...).")
      .def_property_readonly("failure_cause", [](const Result& r) { return r.result.failure_cause; },
                             "Why the run failed, as `ddmr simulate` prints it; \"\" when ok.")
      .def_property_readonly("failure_hint", [](const Result& r) { return r.result.failure_hint; },
                             "What usually causes the failure and what to change; \"\" when ok.")
      .def_property_readonly("summary", &Result::summary,
                             "summary.json as a dict (the function that writes the file; built on first use).")
      .def_property_readonly("timeseries", [](const Result& r) { return r.timeseries; },
                             "timeseries.csv as {column: numpy array} (views of one buffer, no copy), "
                             "or None for timeseries=False.")
      .def("__repr__", [](const Result& r) {
        return "<ddmr.Result status=" + integration_status_name(r.result.status) + ">";
      });
  py::class_<Comparison>(m, "CompareResult", "The outcome of ddmr.compare: ok, status, summary, timeseries.")
      .def_property_readonly("ok", [](const Comparison& r) { return r.result.ok(); },
                             "True if the full model's run finished.")
      .def_property_readonly("status", [](const Comparison& r) { return integration_status_name(r.result.full.status); },
                             "\"ok\", or what stopped the full model's run.")
      .def_property_readonly("summary", &Comparison::summary,
                             "summary.json of `ddmr compare` as a dict (built on first use).")
      .def_property_readonly("timeseries", [](const Comparison& r) { return r.timeseries; },
                             "timeseries.csv of `ddmr compare` as {column: numpy array}, or None.")
      .def("__repr__", [](const Comparison& r) {
        return "<ddmr.CompareResult status=" + integration_status_name(r.result.full.status) + ">";
      });

  m.def("simulate", &run_simulate, py::arg("scenario"), py::kw_only(), py::arg("timeseries") = true,
        R"doc(Simulates a scenario, as `ddmr simulate` does (timeseries=False: `--summary-only`).

Returns a ddmr.Result: .ok, .status, .summary (summary.json as a dict) and .timeseries
(timeseries.csv as numpy arrays keyed by column name; None without timeseries). The GIL is
released during the run; Ctrl-C (SIGINT on the main thread) stops it and raises KeyboardInterrupt.
A numerical failure is a result (ok False), never an exception; bad input raises ddmr.InputError.)doc");
  m.def("compare", &run_compare, py::arg("scenario"), py::kw_only(), py::arg("timeseries") = true,
        R"doc(The full, mixed and motor energy models on the scenario's motion, as `ddmr compare`.

Returns a ddmr.CompareResult: .ok, .status, .summary (its summary.json) and .timeseries
(power_full_W, power_mixed_W, power_motor_W, ...: the paper's Fig. 11 and 12). A scenario with a
[battery] raises ddmr.InputError, as the CLI refuses it.)doc");
}

}  // namespace ddmr::python
