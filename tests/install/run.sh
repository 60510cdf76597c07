#!/usr/bin/env bash
# Installs the built tree into a fresh prefix, builds tests/install/consumer against it with
# find_package(ddmr), and checks that the consumer and the installed executable run.
# usage: run.sh BUILD_DIR WORK_DIR CXX_COMPILER
set -euo pipefail
build=$1 work=$2 cxx=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
test -x "$work/prefix/bin/ddmr" || { echo "no installed ddmr binary"; exit 1; }
test -f "$work/prefix/include/ddmr/sim/simulate.hpp" || { echo "headers not installed"; exit 1; }
test -f "$work/prefix/include/ddmr/base/version.hpp" || { echo "version.hpp not installed"; exit 1; }
"$work/prefix/bin/ddmr" --version >/dev/null
# the Python package, when the build has it (DDMR_BUILD_PYTHON): installed whole, and it imports
if [ -d "$build/python/ddmr" ]; then
  pkg="$work/prefix/lib/python3/dist-packages"
  for f in __init__.py __init__.pyi py.typed; do
    test -f "$pkg/ddmr/$f" || { echo "Python package: no $f installed"; exit 1; }
  done
  PYTHONPATH="$pkg" /usr/bin/python3 -c \
    'import ddmr, sys; sys.exit(0 if ddmr.simulate(ddmr.preset("p3dx"), timeseries=False).ok else 1)' ||
    { echo "the installed Python package does not import or run"; exit 1; }
fi
cmake -S "$here/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
got=$("$work/build/consumer" "$work")
# the paper trapezoid's net energy, Simpson on the exact solution (README): 78.47538 J
if [ "$got" != "78.47538" ]; then
  echo "consumer printed $got, expected 78.47538"
  exit 1
fi
echo "installed ddmr works from a consumer project: net $got J"
