"""The module's results are the CLI's files: summary.json equals result.summary (one C++ function
writes both) and timeseries.csv equals the arrays bit for bit, for every example scenario.

timeseries.csv holds each value as the shortest decimal that reads back to the same double
(fmt's "{}" of text::csv_number, src/io/output.cpp), so float(cell) is the double the CLI had, and
the comparison is exact: the bit patterns must be equal (no tolerance)."""
import csv
import json
import os

import numpy as np
import pytest

import ddmr
from conftest import EXAMPLES, ROOT, run_cli

SCENARIOS = sorted(p.name for p in EXAMPLES.glob("*.toml"))


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}


def assert_bit_identical(columns, arrays):
    header, parsed = columns
    assert list(arrays) == header  # the same columns, in file order
    for name in header:
        a, b = arrays[name], parsed[name]
        assert a.dtype == np.float64 and a.shape == b.shape, name
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name


def test_every_example_is_checked():
    assert len(SCENARIOS) >= 8  # the examples/ folder is not empty or moved


@pytest.mark.parametrize("name", SCENARIOS)
def test_simulate_matches_cli(exe, tmp_path, monkeypatch, name):
    rel = os.path.join("examples", name)  # as the CLI is given it: summary.json records it
    run_cli(exe, "simulate", rel, "--out", tmp_path, "--quiet", "--force")
    monkeypatch.chdir(ROOT)  # the same relative path for the module (scenario_file)
    r = ddmr.simulate(ddmr.load_scenario(rel))
    assert r.ok and r.status == "ok"
    with open(tmp_path / "summary.json") as f:
        assert r.summary == json.load(f)
    assert_bit_identical(read_csv(tmp_path / "timeseries.csv"), r.timeseries)


@pytest.mark.parametrize("name", ["paper_trapezoid.toml", "motion_straight.toml", "paper_circle.toml"])
def test_summary_only_matches_cli(exe, tmp_path, monkeypatch, name):
    rel = os.path.join("examples", name)
    run_cli(exe, "simulate", rel, "--out", tmp_path, "--quiet", "--force", "--summary-only")
    monkeypatch.chdir(ROOT)
    r = ddmr.simulate(ddmr.load_scenario(rel), timeseries=False)
    assert r.timeseries is None
    with open(tmp_path / "summary.json") as f:
        assert r.summary == json.load(f)


@pytest.mark.parametrize("name", ["paper_trapezoid.toml", "motion_straight.toml"])
def test_compare_matches_cli(exe, tmp_path, monkeypatch, name):
    rel = os.path.join("examples", name)
    run_cli(exe, "compare", rel, "--out", tmp_path, "--quiet", "--force")
    monkeypatch.chdir(ROOT)
    r = ddmr.compare(ddmr.load_scenario(rel))
    assert r.ok
    with open(tmp_path / "summary.json") as f:
        assert r.summary == json.load(f)
    assert_bit_identical(read_csv(tmp_path / "timeseries.csv"), r.timeseries)


def test_set_matches_cli_set(exe, tmp_path):
    # load_scenario(set=...) is --set: the same resolved parameters and results
    run_cli(exe, "simulate", "--set", "motor.inductance=0.00066", "--set", "payload.mass=7.5",
            "--out", tmp_path, "--quiet", "--force", "--summary-only")
    r = ddmr.simulate(ddmr.load_scenario(set={"motor.inductance": 6.6e-4, "payload.mass": 7.5}),
                      timeseries=False)
    with open(tmp_path / "summary.json") as f:
        assert r.summary == json.load(f)


def test_preset_is_the_cli_preset(exe, tmp_path):
    run_cli(exe, "simulate", "--preset", "p3dx", "--out", tmp_path, "--quiet", "--force",
            "--summary-only")
    r = ddmr.simulate(ddmr.preset("p3dx"), timeseries=False)
    with open(tmp_path / "summary.json") as f:
        assert r.summary == json.load(f)
