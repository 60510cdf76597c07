"""ddmr.InputError carries the CLI's message and its parts: wording and position are tested, as the
C++ tests do (tests/scenario/test_scenario.cpp), and the message is the line `ddmr` prints."""
import pytest

import ddmr
from conftest import ROOT, run_cli


def write(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


def test_a_bad_value_in_a_file(tmp_path, exe):
    p = write(tmp_path, "[motor]\nresistance = -0.7\n")
    with pytest.raises(ddmr.InputError) as info:
        ddmr.load_scenario(str(p))
    e = info.value
    assert str(e) == f"{p}:2:14: motor.resistance: must be > 0; expected > 0, got -0.7"
    assert (e.file, e.line, e.column) == (str(p), 2, 14)
    assert (e.key, e.problem, e.expected, e.got) == ("motor.resistance", "must be > 0", "> 0", "-0.7")
    assert isinstance(e, ValueError)
    # the same line as `ddmr simulate` prints on stderr (exit 2)
    cli = run_cli(exe, "simulate", p, "--out", tmp_path / "out", check=False)
    assert cli.returncode == 2
    assert cli.stderr.strip() == str(e)


def test_a_bad_set_value_is_a_set_flag():
    with pytest.raises(ddmr.InputError) as info:
        ddmr.load_scenario(set={"motor.inductance": 0.001, "motor.resistance": "abc"})
    e = info.value
    assert str(e) == ('--set #2:1:18: motor.resistance: must be a number; expected a number, '
                      'got a string "abc"')
    assert (e.file, e.line, e.column, e.key) == ("--set #2", 1, 18, "motor.resistance")


def test_toml_text_is_named_string():
    with pytest.raises(ddmr.InputError) as info:
        ddmr.load_scenario("[motor]\nresistance = 0\n")
    e = info.value
    assert str(e) == "<string>:2:14: motor.resistance: must be > 0; expected > 0, got 0"
    assert (e.line, e.column, e.got) == (2, 14, "0")


def test_an_unknown_key_has_a_hint():
    with pytest.raises(ddmr.InputError) as info:
        ddmr.load_scenario(set={"motor.resistanse": 1.0})
    assert info.value.hint == "did you mean motor.resistance?"
    s = ddmr.preset("p3dx")
    with pytest.raises(ddmr.InputError) as info:
        s["motor.resistanse"]
    assert "did you mean motor.resistance?" in str(info.value)
    assert info.value.key == "motor.resistanse"


def test_a_missing_file():
    with pytest.raises(ddmr.InputError) as info:
        ddmr.load_scenario("no/such/file.toml")
    assert str(info.value).startswith("no/such/file.toml: cannot open scenario file (")


def test_setitem_checks_the_domain_and_keeps_the_scenario():
    s = ddmr.preset("p3dx")
    before = s["motor.resistance"]
    with pytest.raises(ddmr.InputError) as info:
        s["motor.resistance"] = -1.0
    e = info.value
    assert str(e) == "motor.resistance: must be > 0; expected > 0, got -1"
    assert (e.key, e.expected, e.got, e.line, e.column) == ("motor.resistance", "> 0", "-1", 0, 0)
    assert s["motor.resistance"] == before  # unchanged


def test_an_unknown_preset():
    with pytest.raises(ddmr.InputError) as info:
        ddmr.preset("p4dx")
    assert info.value.problem == "unknown preset"


def test_compare_takes_a_battery(exe, tmp_path, monkeypatch):
    # each model's bus power through the same pack: the mixed model's chemical energy is the full
    # model's to the rows' quadrature (voltage-driven, the same motion)
    rel = "examples/battery_p3dx.toml"
    monkeypatch.chdir(ROOT)
    c = ddmr.compare(ddmr.load_scenario(rel))
    full, mixed = c.summary["models"]["full"]["pack"], c.summary["models"]["mixed"]["pack"]
    assert full["chemical_J"] > 10.0
    assert abs(mixed["chemical_J"] - full["chemical_J"]) < 1e-4 * full["chemical_J"]
    cli = run_cli(exe, "compare", rel, "--out", tmp_path / "out", check=False)
    assert cli.returncode == 0
    assert "pack    chemical J" in cli.stdout