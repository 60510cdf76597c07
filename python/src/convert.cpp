// (JSON, C++ InputError, signals) => (Python objects, ddmr.InputError, KeyboardInterrupt)
#include "convert.hpp"

#include <csignal>

#include <fmt/format.h>
#include <pythread.h>

#include "ddmr/base/error.hpp"
#include "ddmr/base/text.hpp"

namespace ddmr::python {

py::object to_python(const nlohmann::json& j) {
  using V = nlohmann::json::value_t;
  switch (j.type()) {
    case V::null: return py::none();
    case V::boolean: return py::bool_(j.get<bool>());
    case V::number_integer: return py::int_(j.get<std::int64_t>());
    case V::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case V::number_float: return py::float_(j.get<double>());
    case V::string: return py::str(j.get_ref<const std::string&>());
    case V::array: {
      py::list l;
      for (const auto& e : j) l.append(to_python(e));
      return l;
    }
    case V::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    default: return py::none();  // binary and discarded values: summary.json has none
  }
}

namespace {

PyObject* g_input_error = nullptr;  // ddmr.InputError, owned by the module
unsigned long g_main_thread = 0;

}  // namespace

void register_errors(py::module_& m) {
  // A ValueError: bad input, as for int("x"); `except ValueError` catches it too.
  g_input_error = PyErr_NewExceptionWithDoc(
      "ddmr.InputError",
      "Bad input: a scenario, a key, a value or a combination of keys.\n\n"
      "str(e) is the message `ddmr` prints (FILE:LINE:COL: key.path: problem; expected ..., got ...\n"
      "[hint: ...]); the parts are attributes: file, line, column (1-based, 0 = unknown), key,\n"
      "problem, expected, got and hint (empty strings when they do not apply).",
      PyExc_ValueError, nullptr);
  m.add_object("InputError", py::handle(g_input_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object type = py::reinterpret_borrow<py::object>(g_input_error);
      py::object err = type(py::str(e.what()));
      err.attr("file") = py::str(e.where().file);
      err.attr("line") = py::int_(e.where().line);
      err.attr("column") = py::int_(e.where().column);
      err.attr("key") = py::str(e.key());
      err.attr("problem") = py::str(e.problem());
      err.attr("expected") = py::str(e.expected());
      err.attr("got") = py::str(e.got());
      err.attr("hint") = py::str(e.hint());
      PyErr_SetObject(g_input_error, err.ptr());
    }
  });
}

void remember_main_thread() {
  g_main_thread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
}

StopGuard::StopGuard() {
  if (PyThread_get_thread_ident() == g_main_thread) {
    request_interrupt(0);
    scope_.emplace();
  }
}

bool StopGuard::finish() {
  if (!scope_) return false;
  const int sig = interrupt_signal();
  scope_.reset();  // Python's handlers are back
  if (sig == 0) return false;
  request_interrupt(0);
  std::raise(sig);  // to Python's handler: SIGINT sets its flag, SIGTERM does what it would
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  return true;
}

StopGuard::~StopGuard() {
  if (scope_) {
    scope_.reset();
    request_interrupt(0);
  }
}

namespace {

/// A Python value as TOML: bool, int, a number in its shortest round-trip form (inf, nan), a
/// quoted string, a list as an array, a dict as an inline table; anything else as its str().
std::string toml_value(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::str>(v)) return text::toml_quote(v.cast<std::string>());
  if (py::isinstance<py::dict>(v)) {
    std::string t = "{ ";
    for (const auto& [k, x] : v.cast<py::dict>()) {
      if (t.size() > 2) t += ", ";
      t += py::str(k).cast<std::string>() + " = " + toml_value(x);
    }
    return t + (t.size() > 2 ? " }" : "}");
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string a = "[";
    for (const auto& x : v) a += (a.size() > 1 ? ", " : "") + toml_value(x);
    return a + "]";
  }
  if (py::hasattr(v, "__float__")) return fmt::format("{}", v.cast<double>());
  return py::str(v).cast<std::string>();
}

}  // namespace

std::vector<std::string> set_flags(const py::object& sets) {
  std::vector<std::string> out;
  if (sets.is_none()) return out;
  if (py::isinstance<py::dict>(sets)) {
    for (const auto& [k, v] : sets.cast<py::dict>())
      out.push_back(py::str(k).cast<std::string>() + "=" + toml_value(v));
    return out;
  }
  if (py::isinstance<py::str>(sets)) return {sets.cast<std::string>()};
  for (const auto& item : sets) out.push_back(py::str(item).cast<std::string>());
  return out;
}

}  // namespace ddmr::python
