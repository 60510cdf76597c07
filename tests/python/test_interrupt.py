"""Ctrl-C: a SIGINT during a long call stops it and raises KeyboardInterrupt, as it would in Python
code; the next call runs normally (the signal record is cleared)."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import ddmr

# a long ODE run: dopri5 forced on a periodic trapezoid for a day of simulated time (minutes of
# CPU); the exact path would finish it at once
LONG = {"simulation.method": "dopri5", "simulation.duration": 86400.0,
        "input.right.period": 2.0, "input.left.period": 2.0,
        "input.right.rising": 0.5, "input.right.width": 0.5, "input.right.falling": 0.5,
        "input.left.rising": 0.5, "input.left.width": 0.5, "input.left.falling": 0.5,
        "input.right.nperiod": -1, "input.left.nperiod": -1}


def sigint_after(seconds):
    t = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    t.start()
    return t


def test_ctrl_c_stops_a_long_simulation():
    s = ddmr.load_scenario(set=LONG)
    t0 = time.monotonic()
    timer = sigint_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        ddmr.simulate(s, timeseries=False)
    timer.join()
    assert time.monotonic() - t0 < 30  # stopped, not run to its end
    # the record is cleared: a short run is ok afterwards
    assert ddmr.simulate(ddmr.preset("p3dx"), timeseries=False).ok


def test_ctrl_c_stops_a_batch():
    base = ddmr.preset("p3dx")
    base["simulation.method"] = "dopri5"
    t0 = time.monotonic()
    timer = sigint_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        ddmr.simulate_batch(base, {"payload.mass": np.linspace(0, 20, 200_000)}, threads=2)
    timer.join()
    assert time.monotonic() - t0 < 30
    assert ddmr.simulate_batch(base, {"payload.mass": [1.0, 2.0]})["status"].tolist() == ["ok", "ok"]


def test_the_gil_is_released_during_a_simulation():
    # a Python thread counts while one long run goes on (dopri5 forced, 2,000 s of a periodic
    # trapezoid, about 0.2 s); with the GIL held it could not run at all until the call returned
    sets = dict(LONG, **{"simulation.duration": 2000.0})
    s = ddmr.load_scenario(set=sets)
    count, done = [0], threading.Event()

    def counter():
        while not done.is_set():
            count[0] += 1
            time.sleep(0)

    t = threading.Thread(target=counter)
    t.start()
    c0 = count[0]
    r = ddmr.simulate(s, timeseries=False)
    c1 = count[0]
    done.set()
    t.join()
    assert r.ok
    assert c1 - c0 > 100, (c0, c1)


def test_python_handlers_are_restored():
    before = signal.getsignal(signal.SIGINT)
    ddmr.simulate(ddmr.preset("p3dx"), timeseries=False)
    assert signal.getsignal(signal.SIGINT) is before
