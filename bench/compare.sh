#!/usr/bin/env bash
# ddmr against what a user would otherwise write (Python + scipy's solve_ivp), in one run on one
# machine: per-scenario time and accuracy on the paper trapezoid, and sweep throughput.
#
#   bash bench/compare.sh            # about a minute
#   bash bench/compare.sh --million  # also times a 10^6-run sweep on 2 threads
#
# Builds into build/ (Release) with `make build`, which installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
million=0
[ "${1:-}" = "--million" ] && million=1

make build >/dev/null
DDMR=build/apps/ddmr/ddmr
PY=/usr/bin/python3             # Debian's, with python3-scipy
[ -x "$PY" ] || PY=python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The reference: the same case at rtol 1e-12 with the explicit ODE method (the energy the
# others are measured against), and ddmr's own default run (rtol 1e-8, method auto).
for L in 0 0.00066; do
  $DDMR simulate --set motor.inductance=$L --set simulation.rtol=1e-12 --set simulation.atol=1e-13 \
    --set simulation.method=dopri5 --out "$work/ref_$L" --quiet
  $DDMR simulate --set motor.inductance=$L --out "$work/ddmr_$L" --quiet
done
$DDMR params > "$work/params.toml"

build/bench/ddmr_bench_batch --benchmark_filter='scenario/trapezoid/.*/auto|sweep/' \
  --benchmark_min_time=0.5 --benchmark_format=json > "$work/bench.json" 2>/dev/null
"$PY" bench/scipy_trapezoid.py "$work/params.toml" --repeat 5 > "$work/scipy.jsonl"

if [ $million -eq 1 ]; then
  for kind in straight turning; do
    if [ $kind = straight ]; then axis='"motor.resistance" = { from = 0.6, to = 0.8, count = 1000 }'
    else axis='"input.right.amplitude" = { from = 6.0, to = 12.0, count = 1000 }'; fi
    printf '[axes]\n"payload.mass" = { from = 0.0, to = 20.0, count = 1000 }\n%s\n' "$axis" \
      > "$work/million_$kind.toml"
    start=$(date +%s.%N)
    $DDMR sweep "$work/million_$kind.toml" --out "$work/million_$kind" --threads 2 --quiet
    end=$(date +%s.%N)
    echo "$start $end" > "$work/million_$kind.time"
  done
fi

"$PY" - "$work" <<'PY'
import json, os, sys
work = sys.argv[1]
bench = {b["name"]: b for b in json.load(open(f"{work}/bench.json"))["benchmarks"]}
scipy = [json.loads(l) for l in open(f"{work}/scipy.jsonl")]
def net(path):
    return json.load(open(f"{path}/summary.json"))["energy"]["net_J"]
def us(name):
    b = bench[name]
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
    return b["real_time"] * scale
print(f"# ddmr vs scipy.solve_ivp: paper trapezoid, P3-DX planar, 10 s, rtol 1e-8 (median wall times)")
print(f"# machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}\n")
print("| case | method | time per scenario | net energy J | error vs rtol 1e-12 | scipy / ddmr |")
print("|---|---|---|---|---|---|")
for L, tag in ((0.0, "0"), (0.00066, "0.00066")):
    ref = net(f"{work}/ref_{tag}")
    name = "scenario/trapezoid/L=0/auto" if L == 0 else "scenario/trapezoid/L=0.66mH/auto"
    t_ddmr = us(name)
    e = net(f"{work}/ddmr_{tag}")
    label = "L = 0" if L == 0 else "L = 0.66 mH"
    print(f"| {label} | ddmr (auto) | {t_ddmr:.3g} us | {e:.12f} | {abs(e - ref) / ref:.1e} | 1 |")
    for s in scipy:
        if s["inductance_H"] != L:
            continue
        t = s["seconds_median"] * 1e6
        print(f"| {label} | scipy {s['method']} ({s['rhs_evaluations']} evaluations) | {t:.3g} us | "
              f"{s['net_J']:.12f} | {abs(s['net_J'] - ref) / ref:.1e} | {t / t_ddmr:.0f}x |")
print()
print("| sweep of 100,000 runs (paper trapezoid, L = 0, CSV written) | 1 thread, runs/s | 2 threads, runs/s | 2 / 1 |")
print("|---|---|---|---|")
for kind, label in (("straight", "payload x motor resistance (straight)"),
                    ("turning", "payload x right amplitude (turning)")):
    t1 = bench[f"sweep/{kind}/threads/1/real_time"]["items_per_second"]
    t2 = bench[f"sweep/{kind}/threads/2/real_time"]["items_per_second"]
    print(f"| {label} | {t1:.4g} | {t2:.4g} | {t2 / t1:.2f} |")
for kind in ("straight", "turning"):
    path = f"{work}/million_{kind}.time"
    if os.path.exists(path):
        a, b = map(float, open(path).read().split())
        print(f"\n10^6-run sweep ({kind}), 2 threads: {b - a:.1f} s ({1e6 / (b - a):.4g} runs/s)")
PY
