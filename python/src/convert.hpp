// The pieces every binding file shares: JSON to Python objects, ddmr.InputError, and the guard
// that lets a long call release the GIL and still stop on Ctrl-C (docs/python.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

#include "ddmr/base/interrupt.hpp"
#include "ddmr/sim/run.hpp"

namespace ddmr::python {

namespace py = pybind11;

/// The JSON value as Python objects: dict, list, str, int, float, bool, None (a summary.json
/// read by json.load gives the same objects).
py::object to_python(const nlohmann::json& j);

/// Registers ddmr.InputError (a ValueError with .file, .line, .column, .key, .problem, .expected,
/// .got, .hint; str() is the CLI's message) and the translation of the C++ InputError into it.
void register_errors(py::module_& m);

/// Records the id of the interpreter's main thread (at import): only calls made on it install
/// the SIGINT handler, since Python delivers signals to the main thread alone.
void remember_main_thread();

/// A long call: constructed and finished with the GIL held, it installs ddmr's SIGINT/SIGTERM
/// recorder for the call (main thread only; InterruptScope) and gives the stop predicate the run
/// polls. finish() hands a recorded signal back to Python's own handler, so that Ctrl-C raises
/// KeyboardInterrupt as it would in Python code (throws py::error_already_set then).
class StopGuard {
 public:
  StopGuard();
  StopGuard(const StopGuard&) = delete;
  StopGuard& operator=(const StopGuard&) = delete;
  /// The RunOptions::stop of the call: the signal record on the main thread, never elsewhere.
  bool (*stop() const)() { return scope_ ? &interrupt_requested : nullptr; }
  /// True if a signal arrived during the call (so far).
  bool interrupted() const { return scope_ && interrupt_signal() != 0; }
  /// Restores Python's handlers; re-raises a recorded signal into them and throws if Python's
  /// handler raised (KeyboardInterrupt). Returns true if a signal was recorded (and Python's
  /// handler did not raise).
  bool finish();
  ~StopGuard();

 private:
  std::optional<InterruptScope> scope_;
};

/// `set=` of load_scenario: a dict {key: value} or an iterable of "KEY=VALUE" strings, as --set
/// flags (numbers in their shortest round-trip form, strings TOML-quoted, booleans true/false, a
/// dict as an inline table, a list as an array).
std::vector<std::string> set_flags(const py::object& sets);

}  // namespace ddmr::python
