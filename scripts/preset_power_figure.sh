#!/usr/bin/env bash
# Draws docs/figures/presets_power.png: the steady bus power of a straight drive against speed for
# the presets p3dx (the paper's model) and p3dx_measured (friction fitted to Mei et al. 2006),
# beside the measured relation P = 0.29 + 7.4 v W. Run from the repository root after building:
#   scripts/preset_power_figure.sh build/apps/ddmr/ddmr
set -euo pipefail
ddmr=${1:-build/apps/ddmr/ddmr}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
speeds=$(seq -s, 0 0.05 1.2)
for p in p3dx p3dx_measured; do
  "$ddmr" synth --preset "$p" --speeds "$speeds" --out "$tmp/$p.csv"
done
gnuplot <<GP
set terminal pngcairo size 1000,600 enhanced font "DejaVu Sans,13"
set output "docs/figures/presets_power.png"
set datafile separator ","
set title "Steady straight drive: bus power against speed"
set xlabel "speed v (m/s)"
set ylabel "power P (W)"
set key top left
set grid
set xrange [0:1.2]
plot "$tmp/p3dx.csv" skip 2 using 1:2 with lines lw 2 lc rgb "#0072B2" title "p3dx (paper's model: B_m = 0.035 N·m·s/rad, no Coulomb friction)", \
     "$tmp/p3dx_measured.csv" skip 2 using 1:2 with lines lw 2 lc rgb "#D55E00" title "p3dx\\\\_measured (fitted: τ_c = 0.3515 N·m, B_m = 0, P_e = 0.067 W)", \
     [0.1:1.0] 0.29 + 7.4*x with points pt 7 ps 0.8 lc rgb "#000000" title "Mei et al. 2006: P = 0.29 + 7.4 v (0.1 to 1.0 m/s)"
GP
echo "wrote docs/figures/presets_power.png"
