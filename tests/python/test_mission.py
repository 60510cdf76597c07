"""ddmr.run_mission is `ddmr mission`: its summary equals the CLI's summary.json (one C++ function
writes both), its timeseries equals timeseries.csv bit for bit (the CSV writer and the arrays take
the same shortest round-trip decimals), run_missions gives what run_mission gives one at a time,
and a bad mission raises the CLI's located error."""
import csv
import json

import numpy as np
import pytest

import ddmr
from conftest import ROOT, run_cli

# two short legs: a line with a stop, a turn and a line with a payload; the ideal follower
MISSION = """preset = "p3dx_measured"
[limits]
max_speed = 0.4
[follower]
type = "ideal"
[[leg]]
segments = [{type = "line", length = 0.6}]
dwell = 0.5
[[leg]]
segments = [{type = "turn", angle = 1.5707963267948966}, {type = "line", length = 0.4}]
payload_mass = 3.0
"""


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}


def test_run_mission_matches_the_cli(exe, tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(MISSION)
    out = tmp_path / "out"
    run_cli(exe, "mission", path, "--out", out, "--quiet")
    m = ddmr.load_mission(path)
    assert m.legs == 2 and m.repeat == 1
    r = ddmr.run_mission(m, timeseries=True)
    assert r.ok and r.status == "ok" and r.failure == ""
    with open(out / "summary.json") as f:
        assert r.summary == json.load(f)
    header, parsed = read_csv(out / "timeseries.csv")
    assert list(r.timeseries) == header
    for name in header:
        a = r.timeseries[name]
        assert np.array_equal(a.view(np.uint64), parsed[name].view(np.uint64)), name


def test_summary_only_has_no_timeseries_and_the_same_energy(tmp_path):
    m = ddmr.load_mission(MISSION)
    full = ddmr.run_mission(m, timeseries=True)
    short = ddmr.run_mission(m)
    assert short.timeseries is None
    # the rows do not change the steps: the same energy to the last digit
    assert short.summary["totals"]["net_J"] == full.summary["totals"]["net_J"]


def test_run_missions_equals_one_at_a_time():
    ms = [ddmr.load_mission(MISSION, set={"limits.max_speed": v}) for v in (0.2, 0.3, 0.4)]
    batch = ddmr.run_missions(ms, threads=2)
    assert [r.summary["totals"] for r in batch] == [ddmr.run_mission(x).summary["totals"] for x in ms]
    # slower plans take longer
    durations = [r.summary["totals"]["duration_s"] for r in batch]
    assert durations[0] > durations[1] > durations[2]


def test_a_bad_value_raises_the_located_error(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(MISSION.replace("max_speed = 0.4", "max_speed = -0.4"))
    with pytest.raises(ddmr.InputError) as e:
        ddmr.load_mission(path)
    assert e.value.line == 3 and e.value.key == "limits.max_speed"
    assert str(e.value).startswith(f"{path}:3:")
