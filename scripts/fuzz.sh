#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`, Debian's clang) and runs each for
# MPAPIC_FUZZ_SECONDS (default 20) from its seed corpus tests/fuzz/corpus/<name>/. New
# inputs go to a scratch directory, not into the repository; a crash leaves its input in
# build-fuzz/artifacts/ and fails the script. Prints the executions per target.
# MPAPIC_FUZZ_SEED (default 1) fixes libFuzzer's mutation sequence, so a gate run explores
# the same inputs each time; MPAPIC_FUZZ_SEED=0 draws a new seed (exploratory fuzzing).
# Inputs a run found are kept as regression seeds in the corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${MPAPIC_FUZZ_SECONDS:-20}
seed=${MPAPIC_FUZZ_SEED:-1}
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j"$(nproc)"
mkdir -p build-fuzz/artifacts
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0}
status=0
for name in case_file set pvd vti series reference; do
  work=$(mktemp -d)
  log=build-fuzz/fuzz_$name.log
  if build-fuzz/tests/fuzz/fuzz_$name -seed="$seed" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
       -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/$name- "$work" tests/fuzz/corpus/$name >"$log" 2>&1; then
    echo "fuzz_$name: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') executions in ${seconds} s, no crash"
  else
    echo "fuzz_$name: FAILED (input in build-fuzz/artifacts/, log $log)"; tail -40 "$log"; status=1
  fi
  rm -rf "$work"
done
exit $status
