// (base scenario, {key: values}, zip | grid, threads) => {sweep.csv column: numpy array}: the runs
// of `ddmr sweep` without the file, on the C++ batch (sim/batch.hpp) with the GIL released
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"
#include "ddmr/base/thread_pool.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/batch.hpp"
#include "ddmr/sim/keys.hpp"
#include "ddmr/sweep/sweep.hpp"

namespace ddmr::python {
namespace {

using Values = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Runs above this are refused before anything runs (the outputs alone would take 170 GB).
constexpr double kMaxRuns = 1e9;

/// One override axis: its key, the registry's fast path that sets it, its values.
struct Axis {
  std::string key;
  NumericOverride field;
  Values values;
  const double* data = nullptr;
  std::size_t size = 0;
};

/// The status cell of a run that did not finish cleanly, exactly as sweep.csv writes it: the last
/// cell of sweep_result_cells (after one empty cell per number), without its CSV quoting.
std::string failure_status(const SimulationResult& r) {
  const std::string cells = sweep_result_cells(r);
  std::size_t at = 0;
  for (std::size_t k = 0; k < sweep_result_columns().size(); ++k) at = cells.find(',', at) + 1;
  std::string cell = cells.substr(at);
  if (cell.size() >= 2 && cell.front() == '"') {  // csv_cell's quoting: "" inside
    std::string out;
    for (std::size_t i = 1; i + 1 < cell.size(); ++i) {
      out += cell[i];
      if (cell[i] == '"') ++i;
    }
    cell = out;
  }
  return cell;
}

/// The distinct status texts of a batch (most runs share "ok"), indexed per run.
class StatusTable {
 public:
  StatusTable() {
    index("ok");  // 0
    index(kSweepSaturatedStatus);  // 1
  }
  std::uint32_t index(const std::string& s) {
    const auto [it, added] = ids_.try_emplace(s, static_cast<std::uint32_t>(texts_.size()));
    if (added) texts_.push_back(s);
    return it->second;
  }
  const std::vector<std::string>& texts() const { return texts_; }

 private:
  std::unordered_map<std::string, std::uint32_t> ids_;
  std::vector<std::string> texts_;
};

/// Where a run's outputs go: one double per result column, and its status index.
struct Outputs {
  std::vector<double*> columns;
  std::vector<std::uint32_t> status;
};

/// Writes a finished run's numbers and status ("ok", or "saturated" for a motion whose motors
/// sat), as sweep.csv writes them; false (nothing meaningful written) for a failed run or one with
/// a non-finite number, which sweep.csv reports as failed: store_failed then.
bool store_finished(const SimulationResult& r, std::size_t row, Outputs& out) {
  if (!r.ok()) return false;
  const auto cols = sweep_result_columns();
  for (std::size_t k = 0; k < cols.size(); ++k) {
    const SweepColumn& c = cols[k];
    if (c.has != nullptr && !c.has(r)) {
      out.columns[k][row] = std::numeric_limits<double>::quiet_NaN();  // an empty cell
      continue;
    }
    const double v = c.value(r);
    if (!std::isfinite(v)) return false;
    out.columns[k][row] = v;
  }
  out.status[row] = r.tracking && r.tracking->saturated() ? 1 : 0;
  return true;
}

/// A failed run: empty cells (NaN) and the failure's status text, as sweep.csv writes them.
void store_failed(const SimulationResult& r, std::size_t row, Outputs& out, StatusTable& statuses) {
  for (double* col : out.columns) col[row] = std::numeric_limits<double>::quiet_NaN();
  out.status[row] = statuses.index(failure_status(r));
}

std::vector<Axis> read_axes(const py::dict& overrides) {
  std::vector<Axis> axes;
  for (const auto& [k, v] : overrides) {
    const std::string key = py::str(k);
    const auto& names = all_scenario_key_names();
    if (std::find(names.begin(), names.end(), key) == names.end())
      (void)scenario_key_help(key);  // the CLI's "unknown key" with its did-you-mean
    const auto field = NumericOverride::find(key);
    if (!field) {
      throw InputError(SourcePos{}, key, "not a plain numeric key",
                       "a number key or an input level, such as payload.mass or "
                       "input.right.amplitude",
                       key, "set other keys on the base scenario (s[key] = value), or run ddmr sweep");
    }
    Values values = Values::ensure(v);
    if (!values) {
      PyErr_Clear();
      throw InputError(SourcePos{}, key, "must be an array of numbers", "a 1-D array of floats",
                       py::str(py::type::of(v).attr("__name__")).cast<std::string>());
    }
    if (values.ndim() != 1) {
      throw InputError(SourcePos{}, key, "must be a one-dimensional array", "shape (n,)",
                       fmt::format("{} dimensions", values.ndim()));
    }
    if (values.size() == 0) {
      throw InputError(SourcePos{}, key, "has no values", "at least one value", "an empty array");
    }
    Axis a{key, *field, values, values.data(), static_cast<std::size_t>(values.size())};
    axes.push_back(std::move(a));
  }
  return axes;
}

std::size_t run_count(const std::vector<Axis>& axes, bool grid) {
  if (axes.empty()) return 1;
  if (!grid) {
    for (const Axis& a : axes) {
      if (a.size != axes.front().size) {
        throw InputError(SourcePos{}, a.key, "zipped arrays of different lengths",
                         fmt::format("{} values, as {} has", axes.front().size, axes.front().key),
                         fmt::format("{}", a.size), "use mode=\"grid\" for every combination");
      }
    }
    return axes.front().size;
  }
  double runs = 1;
  for (const Axis& a : axes) runs *= static_cast<double>(a.size);
  if (runs > kMaxRuns) {
    throw InputError(SourcePos{}, "overrides", "too many runs", "at most 1e9 runs",
                     fmt::format("{:g}", runs));
  }
  return static_cast<std::size_t>(runs);
}

/// Makes the scenario of run i into `s`: the base with each axis's value of the run set (grid:
/// the first axis varies slowest, as in ddmr sweep; zip: the i-th of each), written to the axis
/// columns too. A value the scenario refuses leaves its message in `refused` (as ddmr sweep
/// words it) instead.
void make_run(const Scenario& base, const std::vector<Axis>& axes, bool grid, std::size_t i,
              const std::vector<double*>& axis_out, Scenario& s, std::string& refused) {
  s = base;
  std::size_t rest = i;
  for (std::size_t k = axes.size(); k-- > 0;) {
    const Axis& a = axes[k];
    const std::size_t j = grid ? rest % a.size : i;
    if (grid) rest /= a.size;
    axis_out[k][i] = a.data[j];
  }
  try {
    for (std::size_t k = 0; k < axes.size(); ++k) axes[k].field.apply(s, axis_out[k][i]);
    check_scenario_limits(s);
  } catch (const InputError& e) {
    refused = "invalid: " + format_input_error(SourcePos{}, e.key(), e.problem(), e.expected(),
                                               e.got(), e.hint());
  }
}

py::dict run_batch(const Scenario& base, const py::dict& overrides, const std::string& mode,
                   unsigned threads) {
  if (mode != "zip" && mode != "grid") {
    throw InputError(SourcePos{}, "mode", "unknown value", "\"zip\" or \"grid\"",
                     text::in_quotes(mode));
  }
  const bool grid = mode == "grid";
  std::vector<Axis> axes = read_axes(overrides);
  const std::size_t n = run_count(axes, grid);

  // the outputs, allocated by numpy and filled without the GIL
  py::dict out;
  std::vector<double*> axis_out;
  for (const Axis& a : axes) {
    py::array_t<double> col(static_cast<py::ssize_t>(n));
    axis_out.push_back(col.mutable_data());
    out[py::str(a.key)] = col;
  }
  Outputs res;
  for (const SweepColumn& c : sweep_result_columns()) {
    py::array_t<double> col(static_cast<py::ssize_t>(n));
    res.columns.push_back(col.mutable_data());
    out[py::str(c.name)] = col;
  }
  res.status.assign(n, 0);
  StatusTable statuses;

  if (threads == 0) threads = default_thread_count();
  StopGuard guard;
  // a motion run keeps its output clock, as `ddmr sweep` runs it (its tracking error is measured
  // at the rows); every other run is summary only
  const RunOptions options{.output_clock = base.motion.has_value(), .stop = guard.stop()};
  {
    py::gil_scoped_release unlocked;
    // every worker takes chunks of consecutive runs from a shared counter, makes their scenarios
    // in its own buffer (fast path: the base's fields set directly, then the cross-key rules
    // checked) and simulates them with simulate_batch: one pool and one join for the batch
    constexpr std::size_t kChunk = 64;
    std::atomic<std::size_t> next{0};
    std::mutex status_mutex;  // a failure's status text (rare); every other write is per row
    ThreadPool pool(threads);
    pool.run([&](unsigned) {
      std::vector<Scenario> scenarios(std::min(kChunk, n), base);
      std::vector<SimulationResult> results(scenarios.size());
      std::vector<std::size_t> rows(scenarios.size());
      std::string refused;
      for (std::size_t c0; !guard.interrupted() &&
                           (c0 = next.fetch_add(kChunk, std::memory_order_relaxed)) < n;) {
        std::size_t m = 0;  // the chunk's runs that are simulated (not refused)
        for (std::size_t i = c0; i < std::min(n, c0 + kChunk); ++i) {
          make_run(base, axes, grid, i, axis_out, scenarios[m], refused);
          if (refused.empty()) {
            rows[m++] = i;
            continue;
          }
          SimulationResult bad;  // as ddmr sweep reports a run its scenario refuses
          bad.status = IntegrationStatus::invalid_input;
          bad.failure_cause = std::move(refused);
          refused.clear();
          const std::lock_guard lock(status_mutex);
          store_failed(bad, i, res, statuses);
        }
        simulate_batch(std::span<const Scenario>(scenarios.data(), m),
                       std::span<SimulationResult>(results.data(), m), 1, options);
        for (std::size_t j = 0; j < m; ++j) {
          if (store_finished(results[j], rows[j], res)) continue;
          const std::lock_guard lock(status_mutex);
          store_failed(results[j], rows[j], res, statuses);
        }
      }
    });
  }
  guard.finish();  // Ctrl-C: KeyboardInterrupt

  // the status column: one str object per distinct text, shared by its runs
  py::list texts;
  for (const std::string& t : statuses.texts()) texts.append(py::str(t));
  py::array status = py::module_::import("numpy").attr("empty")(n, py::arg("dtype") = "O");
  auto** cells = static_cast<PyObject**>(status.mutable_data());
  for (std::size_t i = 0; i < n; ++i) {
    PyObject* t = texts[res.status[i]].ptr();
    Py_INCREF(t);
    Py_XDECREF(cells[i]);
    cells[i] = t;
  }
  out[py::str(kSweepStatusColumn)] = status;
  return out;
}

}  // namespace

void bind_batch(py::module_& m) {
  m.def("simulate_batch", &run_batch, py::arg("base"), py::arg("overrides"), py::kw_only(),
        py::arg("mode") = "zip", py::arg("threads") = 0u,
        R"doc(Many runs of a base scenario with some keys varied: the runs of `ddmr sweep`, in memory.

overrides: {key: 1-D array of values}; each key a plain number key of the registry or an input
    level (payload.mass, motor.resistance, input.right.amplitude, ...).
mode: "zip" (the i-th value of every array; equal lengths) or "grid" (every combination, the
    first key varying slowest, as ddmr sweep's grid).
threads: workers (0: one per core). The results do not depend on it.

Returns {column: numpy array} with the columns of sweep.csv: each override key (its value per run),
then net_J, drawn_J, ... (NaN where sweep.csv has an empty cell) and "status" (an object array of
str: "ok", "saturated" or the failure's cause). Runs with the GIL released; Ctrl-C stops the
batch and raises KeyboardInterrupt.)doc");
}

}  // namespace ddmr::python
