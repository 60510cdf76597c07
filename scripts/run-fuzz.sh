#!/usr/bin/env bash
# Runs each libFuzzer target for a bounded time on its seed corpus and its regression inputs.
#   scripts/run-fuzz.sh BUILD_DIR SECONDS_PER_TARGET TARGET...
# New inputs go to BUILD_DIR/corpus/TARGET (the seeds in tests/fuzz are only read). A crash, a
# hang (longer than FUZZ_TIMEOUT seconds, default 1, on one input), a sanitizer report or an
# uncaught exception stops the target, leaves the input in BUILD_DIR/artifacts/TARGET/ and makes
# the script fail. Prints, per target, the executions run and the coverage reached.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=$(cd "$1" && pwd)
seconds=$2
shift 2
timeout_s=${FUZZ_TIMEOUT:-1}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

failed=()
summary=()
for t in "$@"; do
  exe="$build_dir/fuzz/fuzz_$t"
  work="$build_dir/corpus/$t"
  artifacts="$build_dir/artifacts/$t/"
  log="$build_dir/fuzz_$t.log"
  mkdir -p "$work" "$artifacts"
  dict=()
  [ -f "$root/tests/fuzz/$t.dict" ] && dict=("-dict=$root/tests/fuzz/$t.dict")
  seeds=()
  for d in "$root/tests/fuzz/corpus/$t" "$root/tests/fuzz/regressions/$t"; do
    [ -d "$d" ] && seeds+=("$d")
  done
  echo "fuzz: $t for ${seconds} s"
  # run in the build folder: a --set input may name table files relative to the working folder
  status=0
  (cd "$build_dir" && "$exe" -max_total_time="$seconds" -timeout="$timeout_s" \
      -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 "${dict[@]}" \
      -artifact_prefix="$artifacts" "$work" "${seeds[@]}") >"$log" 2>&1 || status=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  cov=$(grep -E '^#[0-9]+' "$log" | tail -1 | grep -o 'cov: [0-9]*' || true)
  ft=$(grep -E '^#[0-9]+' "$log" | tail -1 | grep -o 'ft: [0-9]*' || true)
  summary+=("  $t: ${execs:-?} executions in ${seconds} s, ${cov:-cov: ?}, ${ft:-ft: ?} (log: $log)")
  if [ "$status" -ne 0 ]; then
    failed+=("$t")
    tail -n 40 "$log"
    echo "fuzz: $t FAILED; the input is in $artifacts: fix the cause, then keep the input in" \
         "tests/fuzz/regressions/$t/ (tests/apps/test_fuzz_regressions.cpp replays it)"
  fi
done
echo "fuzz summary:"
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: failed: ${failed[*]}" >&2
  exit 1
fi
