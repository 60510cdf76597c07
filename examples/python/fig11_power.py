#!/usr/bin/env python3
"""The paper's Fig. 11: the power of the full, mixed and motor energy models on the trapezoid.

The full model is simulated from the paper's trapezoid voltages (12 V, 3 s rising, 4 s width, 3 s
falling); the mixed and motor models are fed its wheel motion (`ddmr compare`, voltage-driven
protocol). During the acceleration the motor model's power lags: it leaves out the robot's inertia.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/fig11_power.py --out out/py
    (--fast: output rows every 10 ms instead of 1 ms, for the test)
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")  # headless: PNG files only
import matplotlib.pyplot as plt  # noqa: E402

import ddmr  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="folder for fig11_power.png")
    ap.add_argument("--fast", action="store_true", help="coarser output rows (a quick check)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    sets = {"simulation.output_interval": 0.01} if args.fast else {}
    s = ddmr.load_scenario(os.path.join(HERE, "..", "paper_trapezoid.toml"), set=sets)
    r = ddmr.compare(s)
    if not r.ok:
        raise SystemExit(f"compare failed: {r.status}")
    ts, models = r.timeseries, r.summary["models"]

    fig, ax = plt.subplots(figsize=(7, 4))
    for m, style in (("full", "-"), ("mixed", "--"), ("motor", ":")):
        ax.plot(ts["time_s"], ts[f"power_{m}_W"], style,
                label=f"{m} model ({models[m]['net_J']:.1f} J)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("power (W)")
    ax.set_title("Fig. 11: power of the energy models (trapezoid, P3-DX)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path = os.path.join(args.out, "fig11_power.png")
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
