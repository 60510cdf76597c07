"""Scenarios: read from a path, TOML text or a preset; keys read and set through the registry."""

import pytest

import ddmr
from conftest import EXAMPLES


def test_path_text_and_pathlike_give_the_same_scenario():
    p = EXAMPLES / "paper_straight.toml"
    a = ddmr.load_scenario(str(p))
    b = ddmr.load_scenario(p)  # os.PathLike
    c = ddmr.load_scenario(p.read_text())
    def body(sc):  # the TOML without its header comment, which names the source
        return [line for line in sc.to_toml().splitlines() if "esolved from" not in line]
    assert a.to_toml() == b.to_toml()
    assert body(a) == body(c)
    assert a.source == str(p) and c.source == "<string>"


def test_set_dict_applies_in_order_like_set_flags():
    s = ddmr.load_scenario(set={"motor.inductance": 6.6e-4, "payload.mass": 3})
    assert s["motor.inductance"] == 6.6e-4
    assert s["payload.mass"] == 3.0
    t = ddmr.load_scenario(set=["motor.inductance=0.00066", "payload.mass=3"])
    assert s.to_toml() == t.to_toml()


def test_number_keys_read_and_set_through_the_registry():
    s = ddmr.preset("p3dx")
    assert isinstance(s["motor.resistance"], float)
    s["motor.resistance"] = 0.8
    assert s["motor.resistance"] == 0.8
    # an input level (the sweep's fast path) and a choice key
    s["input.right.amplitude"] = 6.0
    assert s["input.right.amplitude"] == 6.0
    assert s["input.right.type"] == "trapezoid"
    assert s["simulation.method"] in ("auto", "automatic")


def test_other_keys_go_through_the_resolved_toml():
    s = ddmr.preset("p3dx")
    s["input.right.rising"] = 2.0  # a signal timing: not a plain number of the registry
    assert s["input.right.rising"] == 2.0
    s["simulation.method"] = "rosenbrock4"
    assert s["simulation.method"] == "rosenbrock4"
    with pytest.raises(ddmr.InputError) as info:
        s["simulation.method"] = "euler"
    assert info.value.key == "simulation.method"
    assert s["simulation.method"] == "rosenbrock4"


def test_tables_and_arrays_are_toml_values():
    # a dict is an inline table and a list an array, as --set 'input.left={ ... }' writes them
    s = ddmr.load_scenario(set={"input.left": {"type": "constant", "value": 3.0}})
    assert s["input.left.type"] == "constant" and s["input.left.value"] == 3.0
    s["input.right"] = {"type": "table", "points": [[0.0, 0.0], [1.0, 6.0]]}
    assert s["input.right.points"] == [[0.0, 0.0], [1.0, 6.0]]
    t = ddmr.load_scenario(set=['input.right={ type = "table", points = [[0.0, 0.0], [1.0, 6.0]] }',
                                'input.left={ type = "constant", value = 3.0 }'])
    assert [l for l in s.to_toml().splitlines() if "esolved" not in l] == \
           [l for l in t.to_toml().splitlines() if "esolved" not in l]


def test_a_set_changes_the_run():
    s = ddmr.preset("p3dx")
    light = ddmr.simulate(s, timeseries=False).summary["energy"]["net_J"]
    s["payload.mass"] = 20.0
    heavy = ddmr.simulate(s, timeseries=False).summary["energy"]["net_J"]
    assert heavy > light  # more mass to accelerate under the same voltages


def test_copies_are_independent():
    s = ddmr.preset("p3dx")
    t = s.copy()
    t["payload.mass"] = 5.0
    assert s["payload.mass"] != 5.0
    import copy
    u = copy.deepcopy(s)
    assert u.to_toml() == s.to_toml()


def test_keys_and_presets():
    assert "motor.resistance" in ddmr.Scenario.keys()
    assert "p3dx" in ddmr.presets()
