// (data files, keys, base scenario) => ddmr.FitResult: the fit of `ddmr fit`, its fit.json as a
// dict and the fitted scenario, the GIL released while Ceres runs
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "ddmr/fit/fit.hpp"
#include "ddmr/fit/fit_output.hpp"
#include "ddmr/scenario/load.hpp"

namespace ddmr::python {
namespace {

/// ddmr.FitResult: the fit and its fit.json as a dict (built on first use).
struct Fit {
  FitResult result;
  py::object summary_cache;

  py::object summary() {
    if (!summary_cache) summary_cache = to_python(nlohmann::json::parse(fit_json(result)));
    return summary_cache;
  }
};

/// A path (str or os.PathLike) as a string.
std::string path_of(const py::handle& p) {
  return py::module_::import("os").attr("fspath")(p).cast<std::string>();
}

/// `data`: one path or a list of paths, read as `ddmr fit` reads its DATA arguments.
std::vector<MeasuredData> read_data(const py::object& data) {
  std::vector<MeasuredData> out;
  if (py::isinstance<py::str>(data) || py::hasattr(data, "__fspath__")) {
    out.push_back(read_measured_data(path_of(data)));
  } else {
    for (const py::handle& p : data) out.push_back(read_measured_data(path_of(p)));
  }
  return out;
}

/// `fit`: "A,B=C" as --fit takes it, or a list of "A" / "B=C".
std::string fit_keys(const py::object& fit) {
  if (py::isinstance<py::str>(fit)) return fit.cast<std::string>();
  std::string joined;
  for (const py::handle& k : fit) {
    if (!joined.empty()) joined += ',';
    joined += k.cast<std::string>();
  }
  return joined;
}

Fit run_fit(const py::object& data, const py::object& fit, const std::optional<Scenario>& scenario,
            const std::map<std::string, double>& weights, int max_iterations) {
  const Scenario base = scenario ? *scenario : load_scenario(std::nullopt, std::nullopt, {});
  FitSpec spec;
  spec.parameters = parse_fit_keys(fit_keys(fit), "--fit");
  spec.weights = weights;
  spec.max_iterations = max_iterations;
  const std::vector<MeasuredData> files = read_data(data);
  Fit out;
  std::exception_ptr failure;
  StopGuard guard;
  spec.stop = guard.stop();
  {
    py::gil_scoped_release unlocked;
    try {
      out.result = fit_scenario(base, files, spec);
    } catch (...) {
      failure = std::current_exception();
    }
  }
  // Ctrl-C: KeyboardInterrupt wins over what the interrupted runs made of the fit
  if (guard.finish() || out.result.interrupted)
    throw std::runtime_error("ddmr.fit: interrupted; no result");
  if (failure) std::rethrow_exception(failure);
  return out;
}

}  // namespace

void bind_fit(py::module_& m) {
  py::class_<Fit>(m, "FitResult", "The outcome of ddmr.fit: summary (fit.json), scenario, converged, warnings.")
      .def_property_readonly("summary", &Fit::summary,
                             "fit.json of `ddmr fit` as a dict: parameters (value, std_error), "
                             "correlation, columns (RMS), warnings, solver (built on first use).")
      .def_property_readonly("scenario", [](const Fit& f) { return f.result.fitted; },
                             "The base scenario with the fitted values (ddmr fit's scenario.toml).")
      .def_property_readonly("converged", [](const Fit& f) { return f.result.converged; },
                             "True if the solver converged (`ddmr fit` exits 1 otherwise).")
      .def_property_readonly("warnings", [](const Fit& f) { return f.result.warnings; },
                             "Identifiability and bound warnings, one line each, as `ddmr fit` prints them.")
      .def("__repr__", [](const Fit& f) {
        return std::string("<ddmr.FitResult converged=") + (f.result.converged ? "True" : "False") + ">";
      });
  m.def("fit", &run_fit, py::arg("data"), py::arg("fit"), py::kw_only(),
        py::arg("scenario") = std::nullopt, py::arg("weights") = std::map<std::string, double>{},
        py::arg("max_iterations") = 100,
        R"doc(Estimates scenario keys from measured data, as `ddmr fit DATA... --fit KEYS`.

data: a data file (str or os.PathLike) or a list of them (time series or steady-state tables,
docs/fit.md). fit: "A,B=C" as --fit takes it (B=C fits one value for both), or a list of keys.
scenario: the base scenario (--scenario; default the preset's). weights: {column: weight} as
--weight. Returns a ddmr.FitResult; bad data or keys raise ddmr.InputError with the CLI's
message. The GIL is released while the solver runs.)doc");
}

}  // namespace ddmr::python
