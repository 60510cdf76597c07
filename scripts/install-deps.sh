#!/usr/bin/env bash
# Installs the Debian packages ddmr needs to build and test, and only those that are missing.
# Idempotent: a second run installs nothing and does not touch the network.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libboost-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # `ddmr fit`: Ceres Solver 2.1 (nonlinear least squares and its covariance)
  libceres-dev
  # Sweeps under MPI; bench/compare.sh's Python reference (scipy's solve_ivp)
  libopenmpi-dev openmpi-bin python3-scipy python3-numpy
  # Figures and the report: gnuplot (svg, pngcairo), its font; libpng and libxml2 for the tests
  # that decode the figures; Chromium for the test that opens report.html.
  gnuplot-nox fonts-dejavu-core libpng-dev libxml2-dev chromium
  # ddmr optimize: Ipopt 3.11 (with MUMPS), found by pkg-config `ipopt`
  coinor-libipopt-dev
  # the sanitizer and fuzz builds: clang with libFuzzer and the sanitizer runtimes (only recommended
  # by clang-14, so named here)
  clang libclang-rt-14-dev lld
  # the Python module (python/, docs/python.md): pybind11, the headers of Debian's python3, and
  # numpy, pytest and matplotlib for its tests and examples
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node and npm drive the browser test; any installed node will do (it may not be Debian's).
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)

if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then sudo_cmd=(sudo); else
      echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# playwright-core (the npm package, no browser of its own) for tests/browser, at the version of
# its package-lock.json, into tests/browser/node_modules.
browser_dir="$(cd "$(dirname "$0")/.." && pwd)/tests/browser"
wanted="$(sed -n 's/.*"playwright-core": *"\([^"]*\)".*/\1/p' "$browser_dir/package.json")"
have="$(sed -n 's/^ *"version": *"\([^"]*\)".*/\1/p' \
          "$browser_dir/node_modules/playwright-core/package.json" 2>/dev/null | head -n 1 || true)"
if [ "$have" != "$wanted" ]; then
  echo "install-deps: installing playwright-core $wanted into tests/browser/node_modules"
  (cd "$browser_dir" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
fi
