"""ddmr.optimize is `ddmr optimize`: its summary equals the CLI's summary.json (one C++ function
writes both), its profile equals profile.csv bit for bit (the file holds 17 significant digits,
which read back to the same doubles), and its errors are the CLI's, with their fields."""
import csv
import json
import os

import numpy as np
import pytest

import ddmr
from conftest import ROOT, run_cli


def read_profile(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return header, {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}


@pytest.mark.parametrize("sets", [[], ["optimize.objective=\"drawn\""]])
def test_optimize_matches_cli(exe, tmp_path, monkeypatch, sets):
    rel = os.path.join("examples", "optimize_p3dx.toml")
    flags = [a for s in sets for a in ("--set", s)]
    run_cli(exe, "optimize", rel, *flags, "--out", tmp_path, "--quiet", "--force")
    monkeypatch.chdir(ROOT)
    r = ddmr.optimize(ddmr.load_scenario(rel, set=sets))
    assert r.method == ("closed_form" if not sets else "collocation")
    with open(tmp_path / "summary.json") as f:
        assert r.summary == json.load(f)
    header, parsed = read_profile(tmp_path / "profile.csv")
    assert list(r.profile) == header == ["time_s", "wheel_speed_right_radps", "wheel_speed_left_radps"]
    for name in header:
        a = r.profile[name]
        assert np.array_equal(a.view(np.uint64), parsed[name].view(np.uint64)), name
        assert not a.flags.owndata and a.base is not None  # a view of the capsule's memory


def test_the_optimum_saves_against_both_trapezoids():
    s = ddmr.load_scenario(str(ROOT / "examples" / "optimize_p3dx.toml"))
    r = ddmr.optimize(s)
    opt, trap, best = (r.summary[k]["net_J"] for k in ("optimal", "trapezoid", "best_trapezoid"))
    assert opt < best <= trap  # the optimum beats the best trapezoid, which beats the given one
    assert r.summary["saving_percent"]["trapezoid"] == pytest.approx(100 * (trap - opt) / trap, rel=1e-9)


def test_an_infeasible_move_raises_with_the_cli_message(exe, tmp_path):
    text = ('preset = "p3dx"\n[motion]\ntype = "trapezoid"\ndistance = 2.0\n'
            'duration = 1.0\naccel_fraction = 0.25\n')
    path = tmp_path / "fast.toml"
    path.write_text(text)
    cli = run_cli(exe, "optimize", path, "--out", tmp_path / "o", check=False)
    assert cli.returncode == 2
    with pytest.raises(ddmr.InputError) as e:
        ddmr.optimize(ddmr.load_scenario(str(path)))
    err = e.value
    assert (err.key, err.line, err.column) == ("motion.duration", 5, 12)
    assert err.expected.startswith(">= 1.7")  # the shortest feasible duration
    assert str(err) in cli.stderr + cli.stdout


def test_warnings_are_a_list_of_the_cli_lines():
    s = ddmr.load_scenario(str(ROOT / "examples" / "optimize_p3dx.toml"))
    assert ddmr.optimize(s).warnings == []
    s["supply.voltage"] = 6.0  # the given trapezoid saturates; the optimum fits
    r = ddmr.optimize(s)
    assert any("breaks the limits" in w for w in r.warnings)
    assert r.summary["saving_percent"]["trapezoid"] is None
    assert r.summary["warnings"] == r.warnings
