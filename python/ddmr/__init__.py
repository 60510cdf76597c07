"""ddmr: the energy of a differential-drive robot (Pioneer 3-DX) from DC-motor physics.

The module mirrors the command line (docs/python.md)::

    import ddmr
    s = ddmr.load_scenario("examples/paper_trapezoid.toml", set={"motor.inductance": 6.6e-4})
    r = ddmr.simulate(s)
    r.summary["energy"]["net_J"], r.timeseries["power_W"]
"""
from ._ddmr import (  # noqa: F401
    CompareResult,
    FitResult,
    InputError,
    Mission,
    MissionResult,
    OptimizeResult,
    Result,
    Scenario,
    __version__,
    compare,
    fit,
    load_mission,
    load_scenario,
    optimize,
    preset,
    presets,
    run_mission,
    run_missions,
    simulate,
    simulate_batch,
)

# the classes and the error are ddmr's, not the extension's (repr, help, pickling names)
for _name in ("CompareResult", "FitResult", "InputError", "Mission", "MissionResult",
              "OptimizeResult", "Result", "Scenario"):
    globals()[_name].__module__ = "ddmr"
del _name

__all__ = [
    "CompareResult",
    "FitResult",
    "InputError",
    "Mission",
    "MissionResult",
    "OptimizeResult",
    "Result",
    "Scenario",
    "compare",
    "fit",
    "load_mission",
    "load_scenario",
    "optimize",
    "preset",
    "presets",
    "run_mission",
    "run_missions",
    "simulate",
    "simulate_batch",
]
