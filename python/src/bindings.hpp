// The parts of the module, one function per file, called by module.cpp in this order: each
// command of the CLI is one such function (a new one, e.g. ddmr.optimize, is one more file and
// one more line in module.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace ddmr::python {

/// ddmr.Scenario, ddmr.load_scenario, ddmr.preset, ddmr.presets, ddmr.keys (scenario.cpp).
void bind_scenario(pybind11::module_& m);
/// ddmr.simulate, ddmr.compare and their results (run.cpp).
void bind_run(pybind11::module_& m);
/// ddmr.simulate_batch (batch.cpp).
void bind_batch(pybind11::module_& m);
/// ddmr.optimize and its result (optimize.cpp).
void bind_optimize(pybind11::module_& m);
/// ddmr.fit and its result (fit.cpp).
void bind_fit(pybind11::module_& m);
/// ddmr.load_mission, ddmr.run_mission, ddmr.run_missions and their results (mission.cpp).
void bind_mission(pybind11::module_& m);

}  // namespace ddmr::python
