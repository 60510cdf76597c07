"""simulate_batch: the runs of `ddmr sweep`, column for column; the same for any thread count; the
GIL released while it runs; bad overrides refused with the registry's messages.

The speed-up from 1 to 2 threads is not asserted here (timing in a unit test would be noise on a
shared machine where CTest runs tests in parallel): bench/bench_python.py measures it."""
import csv
import math
import threading
import time

import numpy as np
import pytest

import ddmr
from conftest import run_cli


def read_sweep(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_matches_sweep_csv(batch, path):
    header, rows = read_sweep(path)
    assert list(batch) == header  # the same columns, in sweep.csv's order
    n = len(rows)
    for i, name in enumerate(header):
        col = batch[name]
        assert col.shape == (n,), name
        for r in range(n):
            cell = rows[r][i]
            if name == "status":
                assert col[r] == cell
            elif cell == "":
                assert math.isnan(col[r]), (name, r)
            else:
                # sweep.csv writes the shortest round-trip decimal: exact equality
                assert col[r] == float(cell), (name, r, col[r], cell)


def test_grid_matches_ddmr_sweep(exe, tmp_path):
    (tmp_path / "sweep.toml").write_text(
        'mode = "grid"\n[axes]\n"payload.mass" = [0.0, 5.0, 10.0]\n'
        '"input.right.amplitude" = [6.0, 9.0, 12.0, 14.0]\n')
    run_cli(exe, "sweep", tmp_path / "sweep.toml", "--out", tmp_path / "out", "--threads", 2)
    b = ddmr.simulate_batch(ddmr.preset("p3dx"),
                            {"payload.mass": np.array([0.0, 5.0, 10.0]),
                             "input.right.amplitude": [6.0, 9.0, 12.0, 14.0]},
                            mode="grid", threads=2)
    assert_matches_sweep_csv(b, tmp_path / "out" / "sweep.csv")


def test_zip_of_a_motion_matches_ddmr_sweep(exe, tmp_path):
    # a motion keeps its output clock (tracking columns), as ddmr sweep runs it
    base = tmp_path / "base.toml"
    base.write_text((__import__("conftest").EXAMPLES / "motion_straight.toml").read_text())
    (tmp_path / "sweep.toml").write_text(
        'base = "base.toml"\nmode = "zip"\n[axes]\n"payload.mass" = [0.0, 10.0, 40.0]\n'
        '"supply.voltage" = [12.0, 12.0, 6.0]\n')
    run_cli(exe, "sweep", tmp_path / "sweep.toml", "--out", tmp_path / "out")
    b = ddmr.simulate_batch(ddmr.load_scenario(str(base)),
                            {"payload.mass": [0.0, 10.0, 40.0], "supply.voltage": [12.0, 12.0, 6.0]})
    assert_matches_sweep_csv(b, tmp_path / "out" / "sweep.csv")
    assert list(b["status"]) == ["ok", "ok", "saturated"]  # 40 kg on 6 V cannot follow the move


def test_thread_count_does_not_change_results():
    base = ddmr.preset("p3dx")
    rng = np.random.default_rng(7)
    n = 3000
    o = {"payload.mass": rng.uniform(0, 20, n), "motor.resistance": rng.uniform(0.5, 0.9, n),
         "input.left.amplitude": rng.uniform(4, 12, n)}
    a = ddmr.simulate_batch(base, o, threads=1)
    b = ddmr.simulate_batch(base, o, threads=2)
    assert list(a) == list(b)
    for k in a:
        if k == "status":
            assert list(a[k]) == list(b[k])
        else:
            assert np.array_equal(a[k], b[k], equal_nan=True), k
    assert set(a["status"]) == {"ok"}


def test_a_refused_run_is_a_row_not_an_exception():
    b = ddmr.simulate_batch(ddmr.preset("p3dx"), {"motor.resistance": [0.7, -1.0, 0.8]})
    assert list(b["status"][[0, 2]]) == ["ok", "ok"]
    # as ddmr sweep words a run its scenario refuses
    assert b["status"][1] == "invalid: motor.resistance: must be > 0; expected > 0, got -1"
    assert math.isnan(b["net_J"][1]) and b["motor.resistance"][1] == -1.0
    assert b["net_J"][0] > 0


def test_the_gil_is_released_during_a_batch():
    # a Python thread counts while a long batch runs on one worker: with the GIL held it could
    # not run at all until the call returned
    base = ddmr.preset("p3dx")
    n = 50000  # about 0.3 s on one worker
    count = [0]
    inside = threading.Event()
    done = threading.Event()

    def counter():
        inside.wait()
        while not done.is_set():
            count[0] += 1
            time.sleep(0)

    t = threading.Thread(target=counter)
    t.start()
    inside.set()
    c0 = count[0]
    ddmr.simulate_batch(base, {"payload.mass": np.linspace(0, 10, n)}, threads=1)
    c1 = count[0]
    done.set()
    t.join()
    assert c1 - c0 > 100, (c0, c1)


def test_bad_overrides():
    s = ddmr.preset("p3dx")
    with pytest.raises(ddmr.InputError) as info:
        ddmr.simulate_batch(s, {"payload.mas": [1.0]})
    assert info.value.hint == "did you mean payload.mass?"
    with pytest.raises(ddmr.InputError) as info:
        ddmr.simulate_batch(s, {"input.right.type": [1.0]})
    assert info.value.problem == "not a plain numeric key"
    with pytest.raises(ddmr.InputError) as info:
        ddmr.simulate_batch(s, {"payload.mass": [1.0, 2.0], "motor.resistance": [0.7]})
    assert str(info.value) == ("motor.resistance: zipped arrays of different lengths; expected 2 "
                               "values, as payload.mass has, got 1 [hint: use mode=\"grid\" for "
                               "every combination]")
    with pytest.raises(ddmr.InputError) as info:
        ddmr.simulate_batch(s, {"payload.mass": [1.0]}, mode="cross")
    assert info.value.key == "mode"
    with pytest.raises(ddmr.InputError):
        ddmr.simulate_batch(s, {"payload.mass": np.zeros((2, 2))})
