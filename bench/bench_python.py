#!/usr/bin/env python3
"""What the Python module costs over the C++ library, and what its batch delivers (docs/python.md).

1. Per call: ddmr.simulate(s, timeseries=False) on the paper trapezoid (P3-DX, 10 s, L = 0, the
   exact path), against the C++ run of the same scenario measured in the same process run by
   bench/bench_batch.cpp ("scenario/trapezoid/L=0/auto", CPU time), when its executable is given.
2. Batch: ddmr.simulate_batch of 10^5 runs (payload mass x motor resistance, straight runs) on 1
   and 2 threads: wall time, CPU time (time.process_time, all threads), runs/s and the 2/1 ratio.

Run by hand (not by ctest: timings are noise on a loaded machine):

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py --cpp build/bench/ddmr_bench_batch
"""
import argparse
import json
import subprocess
import time

import numpy as np

import ddmr


def cpp_bench(exe, pattern, repetitions):
    """Google Benchmark results of bench_batch matching `pattern`: {name: benchmark}, medians
    when repeated."""
    args = [exe, f"--benchmark_filter={pattern}", "--benchmark_format=json"]
    if repetitions > 1:
        args += [f"--benchmark_repetitions={repetitions}", "--benchmark_min_time=0.5"]
    out = subprocess.run(args, capture_output=True, text=True, check=True)
    found = {}
    for b in json.loads(out.stdout)["benchmarks"]:
        if repetitions == 1 or b.get("aggregate_name") == "median":
            found[b["run_name"]] = b
    return found


def cpp_run_us(exe):
    """CPU time of one C++ summary-only run (median of 5 repetitions), us."""
    b = cpp_bench(exe, "^scenario/trapezoid/L=0/auto$", 5)["scenario/trapezoid/L=0/auto"]
    return b["cpu_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]


def cpp_sweep_rates(exe):
    """runs/s of `ddmr sweep`'s 10^5 straight runs (CSV written) on 1 and 2 threads."""
    found = cpp_bench(exe, "^sweep/straight/threads", 1)
    return {int(name.split("/")[3]): b["items_per_second"] for name, b in found.items()}


def python_call_us(s, calls, repeats=5):
    """CPU and wall time of one ddmr.simulate(s, timeseries=False), us (median of `repeats`)."""
    cpu, wall = [], []
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        for _ in range(calls):
            ddmr.simulate(s, timeseries=False)
        cpu.append((time.process_time() - c0) / calls * 1e6)
        wall.append((time.perf_counter() - w0) / calls * 1e6)
    return float(np.median(cpu)), float(np.median(wall))


def batch(threads, n_mass=250, n_res=400):
    base = ddmr.preset("p3dx")
    o = {"payload.mass": np.linspace(0, 20, n_mass), "motor.resistance": np.linspace(0.6, 0.8, n_res)}
    c0, w0 = time.process_time(), time.perf_counter()
    b = ddmr.simulate_batch(base, o, mode="grid", threads=threads)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    assert all(b["status"] == "ok")
    return n_mass * n_res, wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cpp", help="build/bench/ddmr_bench_batch, for the C++ time of the same run")
    ap.add_argument("--calls", type=int, default=20000)
    args = ap.parse_args()

    s = ddmr.preset("p3dx")
    ddmr.simulate(s, timeseries=False)  # warm-up
    cpu, wall = python_call_us(s, args.calls)
    print(f"ddmr.simulate(timeseries=False): {cpu:.2f} us CPU, {wall:.2f} us wall per call")
    r = ddmr.simulate(s, timeseries=False)
    t0 = time.process_time()
    for _ in range(2000):
        r = ddmr.simulate(s, timeseries=False)
        _ = r.summary
    print(f"  with .summary read: {(time.process_time() - t0) / 2000 * 1e6:.1f} us CPU per call")
    if args.cpp:
        cpp = cpp_run_us(args.cpp)
        print(f"C++ ddmr::simulate (bench_batch scenario/trapezoid/L=0/auto): {cpp:.2f} us CPU")
        print(f"  Python overhead: {cpu - cpp:.2f} us CPU per call (limit 10 us)")

    batch(2, 20, 20)  # warm-up
    rates = {}
    for threads in (1, 2):
        n, wall, cpu = batch(threads)
        rates[threads] = n / wall
        print(f"simulate_batch {n} runs, threads={threads}: {wall:.3f} s wall, {cpu:.3f} s CPU, "
              f"{n / wall:,.0f} runs/s")
    print(f"  2 / 1 threads: {rates[2] / rates[1]:.2f}x (target >= 1.7x; >= 150,000 runs/s on 2)")
    if args.cpp:
        sweep = cpp_sweep_rates(args.cpp)
        print("C++ ddmr sweep of 10^5 straight runs, CSV written (bench_batch sweep/straight): "
              + ", ".join(f"threads={t}: {r:,.0f} runs/s" for t, r in sorted(sweep.items()))
              + f", 2 / 1: {sweep[2] / sweep[1]:.2f}x")


if __name__ == "__main__":
    main()
