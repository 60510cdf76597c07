#!/usr/bin/env python3
"""The paper trapezoid on the P3-DX, written the way a user would write it in Python with scipy.

The same physics as ddmr (docs/models.md): planar coupled dynamics, DC motors with or without
armature inductance, the pose, and the net energy as one more state. One solve_ivp call over the
whole run, the input a Python function of t. Parameters are read from `ddmr params` output, so
both sides simulate the same robot.

Usage: scipy_trapezoid.py PARAMS.toml [--repeat N]
Prints one JSON object per (inductance, method): median wall time, evaluations, net energy.
"""
import json
import math
import statistics
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp


def load(path):
    with open(path, "rb") as f:
        p = tomllib.load(f)
    m, w, c, pl = p["motor"], p["wheel"], p["chassis"], p["payload"]
    n = p["gear"]["ratio"]
    r, b = w["radius"], p["geometry"]["wheel_separation"] / 2.0
    mass = c["mass"] + 2.0 * w["mass"] + pl["mass"]
    d_c, d_p = c["com_offset"], pl["offset"]
    yaw = (c["inertia"] + c["mass"] * d_c**2 + 2.0 * w["mass"] * b**2
           + 2.0 * w["inertia_diameter"] + pl["mass"] * d_p**2)
    jd = w["inertia"] + n * n * m["rotor_inertia"]
    m11 = r * r * (mass * b * b + yaw) / (4.0 * b * b)
    m12 = r * r * (mass * b * b - yaw) / (4.0 * b * b)
    return dict(R=m["resistance"], Kt=n * m["torque_constant"], Ke=n * m["back_emf_constant"],
                Bm=n * n * m["viscous_friction"], r=r, b=b,
                k=r * r * (c["mass"] * d_c + pl["mass"] * d_p) / (2.0 * b),
                Minv=np.linalg.inv(np.array([[m11 + jd, m12], [m12, m11 + jd]])))


def trapezoid(t, amplitude=12.0, rising=3.0, width=4.0, falling=3.0):
    if t < 0.0:
        return 0.0
    if t < rising:
        return amplitude * t / rising
    if t < rising + width:
        return amplitude
    if t < rising + width + falling:
        return amplitude * (rising + width + falling - t) / falling
    return 0.0


def make_rhs(q, L):
    R, Kt, Ke, Bm, r, b, k, Minv = (q[s] for s in ("R", "Kt", "Ke", "Bm", "r", "b", "k", "Minv"))

    def rhs(t, x):
        wr, wl, px, py, phi = x[0], x[1], x[2], x[3], x[4]
        v = trapezoid(t)
        if L > 0.0:
            ir, il = x[5], x[6]
        else:
            ir, il = (v - Ke * wr) / R, (v - Ke * wl) / R
        phidot = r * (wr - wl) / (2.0 * b)
        tau = np.array([Kt * ir - Bm * wr - k * phidot * wl, Kt * il - Bm * wl + k * phidot * wr])
        wdot = Minv @ tau
        speed = r * (wr + wl) / 2.0
        dx = [wdot[0], wdot[1], speed * math.cos(phi), speed * math.sin(phi), phidot]
        if L > 0.0:
            dx += [(v - R * ir - Ke * wr) / L, (v - R * il - Ke * wl) / L]
        dx.append(v * ir + v * il)  # net energy
        return dx

    return rhs


def run(q, L, method, rtol=1e-8, atol=1e-9):
    n = 7 if L > 0.0 else 5
    x0 = [0.0] * (n + 1)
    sol = solve_ivp(make_rhs(q, L), (0.0, 10.0), x0, method=method, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol


def main():
    path = sys.argv[1]
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
    q = load(path)
    for L in (0.0, 0.66e-3):
        for method in ("RK45", "LSODA"):
            times, sol = [], None
            for _ in range(repeat):
                t0 = time.perf_counter()
                sol = run(q, L, method)
                times.append(time.perf_counter() - t0)
            print(json.dumps({"inductance_H": L, "method": method,
                              "seconds_median": statistics.median(times), "runs": repeat,
                              "rhs_evaluations": int(sol.nfev), "net_J": float(sol.y[-1, -1])}),
                  flush=True)


if __name__ == "__main__":
    main()
