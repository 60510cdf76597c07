#!/usr/bin/env python3
"""A response surface from 10^5 runs: the net energy of the paper trapezoid over payload mass and
motor resistance (a 250 x 400 grid), run by ddmr.simulate_batch on every core.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/response_surface.py --out out/py
    (--fast: a 20 x 20 grid, for the test)
"""
import argparse
import os
import time

import matplotlib

matplotlib.use("Agg")  # headless: PNG files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ddmr  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="folder for response_surface.png")
    ap.add_argument("--fast", action="store_true", help="a 20 x 20 grid (a quick check)")
    ap.add_argument("--threads", type=int, default=0, help="workers (0: one per core)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    nm, nr = (20, 20) if args.fast else (250, 400)
    mass = np.linspace(0.0, 20.0, nm)        # kg of payload
    resistance = np.linspace(0.5, 0.9, nr)   # ohm
    t0 = time.perf_counter()
    b = ddmr.simulate_batch(ddmr.preset("p3dx"),
                            {"payload.mass": mass, "motor.resistance": resistance},
                            mode="grid", threads=args.threads)
    seconds = time.perf_counter() - t0
    runs = nm * nr
    print(f"{runs} runs in {seconds:.3f} s: {runs / seconds:,.0f} runs/s")
    failed = int(np.sum(b["status"] != "ok"))
    if failed:
        raise SystemExit(f"{failed} runs failed")

    # grid order: the first key varies slowest, so rows are masses and columns resistances
    net = b["net_J"].reshape(nm, nr)
    fig, ax = plt.subplots(figsize=(7, 5))
    c = ax.contourf(resistance, mass, net, levels=30, cmap="viridis")
    ax.contour(resistance, mass, net, levels=10, colors="k", linewidths=0.4)
    fig.colorbar(c, ax=ax, label="net energy (J)")
    ax.set_xlabel("motor.resistance (ohm)")
    ax.set_ylabel("payload.mass (kg)")
    ax.set_title(f"Net energy of the trapezoid run, {runs:,} runs")
    fig.tight_layout()
    path = os.path.join(args.out, "response_surface.png")
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
