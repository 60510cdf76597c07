"""ddmr.fit is `ddmr fit`: its summary equals the CLI's fit.json for the README's example (one C++
function writes both), its fitted scenario is the CLI's scenario.toml, and bad input raises
ddmr.InputError with the CLI's message and fields."""
import json

import pytest

import ddmr
from conftest import ROOT, run_cli

STEP = ROOT / "examples" / "data" / "fit_step_test.csv"
KEYS = "motor.resistance,motor.torque_constant=motor.back_emf_constant,motor.viscous_friction,motor.coulomb_friction"


def test_fit_matches_cli(exe, tmp_path):
    run_cli(exe, "fit", STEP, "--fit", KEYS, "--out", tmp_path, "--quiet")
    r = ddmr.fit(STEP, KEYS)
    assert r.converged
    with open(tmp_path / "fit.json") as f:
        assert r.summary == json.load(f)
    # the fitted scenario is the CLI's scenario.toml: each fitted key reads back the same double
    cli = ddmr.load_scenario(str(tmp_path / "scenario.toml"))
    for key in ("motor.resistance", "motor.torque_constant", "motor.back_emf_constant",
                "motor.viscous_friction", "motor.coulomb_friction"):
        assert r.scenario[key] == cli[key], key


def test_fit_takes_a_list_of_keys_and_files_and_a_base_scenario():
    base = ddmr.load_scenario(str(ROOT / "examples" / "fit_truth.toml"))
    truth = base["motor.resistance"]
    base["motor.resistance"] = 1.2 * truth  # start 20 % off
    r = ddmr.fit([STEP], ["motor.resistance"], scenario=base)
    p = r.summary["parameters"][0]
    assert p["keys"] == ["motor.resistance"] and p["initial"] == pytest.approx(1.2 * truth)
    # the log has 1 % noise: the README's four-key fit recovers R to 0.05 % of the truth; R alone,
    # the other keys at their true values, from 20 % off must land within 1 % (fails if it stalls)
    assert p["value"] == pytest.approx(truth, rel=1e-2)


def test_bad_keys_and_weights_raise_the_cli_error(exe, tmp_path):
    cli = run_cli(exe, "fit", STEP, "--fit", "motor.resistanse", "--out", tmp_path, check=False)
    assert cli.returncode == 2
    with pytest.raises(ddmr.InputError) as e:
        ddmr.fit(STEP, "motor.resistanse")
    assert str(e.value) == cli.stderr.strip()
    assert e.value.file == "--fit"
    with pytest.raises(ddmr.InputError) as w:
        ddmr.fit(STEP, "motor.resistance", weights={"power_W": 1.0})
    assert w.value.key == "power_W" and "no such output column" in str(w.value)
    with pytest.raises(ddmr.InputError) as n:
        ddmr.fit(STEP, "motor.resistance", weights={"current_right_A": -1.0})
    assert n.value.key == "current_right_A" and n.value.got == "-1"
