// (path or TOML text, set flags) => ddmr.Scenario; s["key"] get and set through the key registry
#include <filesystem>
#include <optional>
#include <string>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "ddmr/base/error.hpp"
#include "ddmr/io/output.hpp"
#include "ddmr/scenario/load.hpp"
#include "ddmr/sim/keys.hpp"

namespace ddmr::python {
namespace {

/// The name messages and Scenario::source give to a scenario read from a string.
constexpr const char* kTextName = "<string>";

/// True if `arg` (a str) is TOML text rather than a path: it holds a line break, or an '=' and
/// names no existing file.
bool is_toml_text(const std::string& arg) {
  if (arg.find('\n') != std::string::npos) return true;
  std::error_code ec;
  return arg.find('=') != std::string::npos && !std::filesystem::exists(arg, ec);
}

Scenario load(const py::object& arg, const py::object& sets, const std::optional<std::string>& preset) {
  const std::vector<std::string> flags = set_flags(sets);
  if (arg.is_none()) return load_scenario(std::nullopt, preset, flags);
  if (!py::isinstance<py::str>(arg)) {  // os.PathLike
    const std::string path = py::module_::import("os").attr("fspath")(arg).cast<std::string>();
    return load_scenario(std::filesystem::path(path), preset, flags);
  }
  const std::string s = arg.cast<std::string>();
  if (is_toml_text(s)) return load_scenario_text(s, kTextName, preset, flags);
  return load_scenario(std::filesystem::path(s), preset, flags);
}

/// The value of a dotted key in a JSON object, or nullptr.
const nlohmann::json* find_dotted(const nlohmann::json& j, const std::string& key) {
  const nlohmann::json* node = &j;
  std::size_t b = 0;
  for (;;) {
    const std::size_t d = key.find('.', b);
    const std::string part = key.substr(b, d == std::string::npos ? std::string::npos : d - b);
    if (!node->is_object()) return nullptr;
    const auto it = node->find(part);
    if (it == node->end()) return nullptr;
    node = &*it;
    if (d == std::string::npos) return node;
    b = d + 1;
  }
}

py::object get_item(const Scenario& s, const std::string& key) {
  if (const ScenarioKey* k = find_scenario_key(key)) {
    switch (k->kind) {
      case KeyKind::number:
      case KeyKind::optional_number:
        if (k->get != nullptr) return py::float_(k->get(s));
        break;
      case KeyKind::boolean: return py::bool_(k->get_choice(s) == 1);
      case KeyKind::choice: return py::str(k->choices[k->get_choice(s)]);
      default: break;
    }
  }
  const auto& names = all_scenario_key_names();
  if (std::find(names.begin(), names.end(), key) == names.end()) {
    (void)scenario_key_help(key);  // throws the CLI's "unknown key" with its did-you-mean
  }
  // every other key (preset, signal and motion parameters, tables): the resolved scenario as
  // `ddmr params` writes it
  const nlohmann::json j = scenario_json(s);
  if (const nlohmann::json* v = find_dotted(j, key)) return to_python(*v);
  throw InputError(SourcePos{}, key, "not set in this scenario", {}, {},
                   "a signal or motion key exists only for the types that take it (ddmr help " +
                       key + ")");
}

void set_item(Scenario& s, const std::string& key, const py::object& value) {
  const bool number = !py::isinstance<py::bool_>(value) && !py::isinstance<py::str>(value) &&
                      py::hasattr(value, "__float__");
  if (number) {
    if (const auto f = NumericOverride::find(key)) {
      // the sweep's fast path: the field set directly, its domain and the cross-key rules checked
      Scenario t = s;
      f->apply(t, value.cast<double>());
      check_scenario_limits(t);
      s = std::move(t);
      return;
    }
  }
  // any other key: the resolved scenario read back with the value as a --set flag
  py::dict one;
  one[py::str(key)] = value;
  const std::string source = s.source;
  Scenario t = load_scenario_text(scenario_to_toml(s), source.empty() ? kTextName : source,
                                  std::nullopt, set_flags(one));
  t.source = source;
  s = std::move(t);
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", R"doc(A resolved scenario: the robot, its inputs, the supply and the solver settings.

Read and set any scenario key (docs/scenario.md) by its dotted name::

    s["motor.resistance"]          # 0.7 (ohm)
    s["motor.resistance"] = 0.8    # checked against the key's domain and the cross-key rules

A bad value raises ddmr.InputError and leaves the scenario as it was.)doc")
      .def("__getitem__", &get_item, py::arg("key"),
           "The value of a scenario key: a float for a number key (the derived value when not "
           "given), a str for a choice, a bool, or the table `ddmr params` writes.")
      .def("__setitem__", &set_item, py::arg("key"), py::arg("value"),
           "Sets a scenario key, with the checks and messages of `ddmr simulate --set KEY=VALUE`.")
      .def_static("keys", &scenario_keys,
                  "Every scenario key that holds a number, a string or a signal table.")
      .def("to_toml", &scenario_to_toml,
           "The resolved scenario as TOML (what `ddmr params` prints and scenario.toml holds).")
      .def_property_readonly("source", [](const Scenario& s) { return s.source; },
                             "The scenario file as given (\"<string>\" for TOML text), or \"\".")
      .def("copy", [](const Scenario& s) { return Scenario(s); }, "An independent copy.")
      .def("__copy__", [](const Scenario& s) { return Scenario(s); })
      .def("__deepcopy__", [](const Scenario& s, py::dict) { return Scenario(s); }, py::arg("memo"))
      .def("__repr__", [](const Scenario& s) {
        return "<ddmr.Scenario preset=" + s.preset +
               (s.source.empty() ? std::string() : " source=" + s.source) + ">";
      });

  m.def("load_scenario", &load, py::arg("path_or_toml_text") = py::none(), py::kw_only(),
        py::arg("set") = py::none(), py::arg("preset") = py::none(),
        R"doc(Reads a scenario, as `ddmr simulate FILE --preset P --set KEY=VALUE ...` does.

path_or_toml_text: a scenario file (str or os.PathLike), TOML text (a str with a line break, or
    with '=' that names no file), or None for the preset's default run.
set: {key: value} (or "KEY=VALUE" strings), applied after the file in order, as --set flags.
preset: the robot preset to start from (wins over the file's `preset` key).
Raises ddmr.InputError with the CLI's message and position.)doc");
  m.def("preset", [](const std::string& name) { return load_scenario(std::nullopt, name, {}); },
        py::arg("name"), "The preset's default run (the paper trapezoid), as `ddmr simulate --preset NAME`.");
  m.def("presets", [] {
    std::vector<std::string> names;
    for (const Preset& p : presets()) names.push_back(p.name);
    return names;
  }, "The preset names, as `ddmr presets` lists them.");
}

}  // namespace ddmr::python
