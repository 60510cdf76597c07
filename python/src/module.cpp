// The Python module ddmr._ddmr (re-exported by ddmr/__init__.py); docs/python.md.
//
// (Python calls) => (the library's calls, GIL released for the long ones) => (dicts, numpy arrays)
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "ddmr/base/version.hpp"

PYBIND11_MODULE(_ddmr, m) {
  namespace py = pybind11;
  m.doc() = "ddmr: the energy of a differential-drive robot from DC-motor physics (docs/python.md)";
  m.attr("__version__") = ddmr::kVersion;
  ddmr::python::remember_main_thread();
  ddmr::python::register_errors(m);
  ddmr::python::bind_scenario(m);
  ddmr::python::bind_run(m);
  ddmr::python::bind_batch(m);
  ddmr::python::bind_optimize(m);
  ddmr::python::bind_fit(m);
  ddmr::python::bind_mission(m);
}
