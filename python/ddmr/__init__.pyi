# Type stubs of the Python module ddmr (docs/python.md); installed next to the module.
from os import PathLike
from typing import Any, Iterable, Literal, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class InputError(ValueError):
    """Bad input; str(e) is the CLI's one-line message."""
    file: str
    line: int  # 1-based, 0 = unknown
    column: int  # 1-based, 0 = unknown
    key: str
    problem: str
    expected: str
    got: str
    hint: str

class Scenario:
    """A resolved scenario; s["key"] reads and sets scenario keys (docs/scenario.md)."""
    def __getitem__(self, key: str) -> Any: ...
    def __setitem__(self, key: str, value: Any) -> None: ...
    @staticmethod
    def keys() -> list[str]: ...
    def to_toml(self) -> str: ...
    @property
    def source(self) -> str: ...
    def copy(self) -> Scenario: ...
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, memo: dict) -> Scenario: ...

class Result:
    """The outcome of ddmr.simulate."""
    @property
    def ok(self) -> bool: ...
    @property
    def status(self) -> str: ...
    @property
    def failure_cause(self) -> str: ...
    @property
    def failure_hint(self) -> str: ...
    @property
    def summary(self) -> dict[str, Any]:
        """summary.json as a dict."""
    @property
    def timeseries(self) -> Optional[dict[str, npt.NDArray[np.float64]]]:
        """timeseries.csv as {column: array}; None for timeseries=False."""

class CompareResult:
    """The outcome of ddmr.compare."""
    @property
    def ok(self) -> bool: ...
    @property
    def status(self) -> str: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def timeseries(self) -> Optional[dict[str, npt.NDArray[np.float64]]]: ...

class FitResult:
    """The outcome of ddmr.fit."""
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def converged(self) -> bool: ...
    @property
    def warnings(self) -> list[str]: ...

class OptimizeResult:
    """The outcome of ddmr.optimize."""
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def profile(self) -> dict[str, npt.NDArray[np.float64]]: ...
    @property
    def method(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...

class Mission:
    """A mission file resolved: its robot and its planned legs."""
    @property
    def legs(self) -> int: ...
    @property
    def repeat(self) -> int: ...
    @property
    def robot(self) -> Scenario: ...
    @property
    def source(self) -> str: ...

class MissionResult:
    """The outcome of ddmr.run_mission."""
    @property
    def ok(self) -> bool: ...
    @property
    def status(self) -> str: ...
    @property
    def failure(self) -> str: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def timeseries(self) -> Optional[dict[str, npt.NDArray[np.float64]]]: ...

SetFlags = Union[Mapping[str, Union[float, int, bool, str]], Iterable[str], None]

def load_scenario(path_or_toml_text: Union[str, PathLike[str], None] = None, *,
                  set: SetFlags = None, preset: Optional[str] = None) -> Scenario:
    """A scenario file, TOML text or the preset's default run, with --set overrides."""

def preset(name: str) -> Scenario:
    """The preset's default run (the paper trapezoid)."""

def presets() -> list[str]: ...

def simulate(scenario: Scenario, *, timeseries: bool = True) -> Result:
    """`ddmr simulate` (timeseries=False: --summary-only); GIL released, Ctrl-C honoured."""

def compare(scenario: Scenario, *, timeseries: bool = True) -> CompareResult:
    """`ddmr compare`: the full, mixed and motor energy models."""

def fit(data: Union[str, PathLike[str], Sequence[Union[str, PathLike[str]]]],
        fit: Union[str, Sequence[str]], *, scenario: Optional[Scenario] = None,
        weights: Mapping[str, float] = ..., max_iterations: int = 100) -> FitResult:
    """`ddmr fit`: scenario keys estimated from measured data."""

def optimize(scenario: Scenario) -> OptimizeResult:
    """`ddmr optimize`: the minimum-energy profile of the scenario's [motion] move."""

def simulate_batch(base: Scenario, overrides: Mapping[str, npt.ArrayLike], *,
                   mode: Literal["zip", "grid"] = "zip",
                   threads: int = 0) -> dict[str, npt.NDArray[Any]]:
    """The runs of `ddmr sweep` in memory: {sweep.csv column: array}."""

def load_mission(path_or_toml_text: Union[str, PathLike[str]], *,
                 set: SetFlags = None) -> Mission:
    """A mission file or TOML text, with --set overrides of mission and robot keys."""

def run_mission(mission: Mission, *, timeseries: bool = False) -> MissionResult:
    """`ddmr mission` (timeseries=False: the summary only); GIL released, Ctrl-C honoured."""

def run_missions(missions: Sequence[Mission], *, threads: int = 0) -> list[MissionResult]:
    """Many missions summary-only on the C++ batch, in order."""
