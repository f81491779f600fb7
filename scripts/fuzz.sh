#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`, Debian's clang) and runs each from its seed
# corpus tests/fuzz/corpus/<name>/. New inputs go to a scratch directory, not into the
# repository; a crash or leak leaves its input in build-fuzz/artifacts/ and fails the script.
# Prints the executions per target.
#
# The gate (the default) is repeatable: MPAPIC_FUZZ_RUNS inputs per target (default 40000),
# libFuzzer seeded with MPAPIC_FUZZ_SEED (default 1) and address randomization off, so every
# machine tries the same inputs. A time limit instead explored further on a faster machine:
# CI found a leak this machine's runs had not reached. (libFuzzer keeps comparison operands,
# pointers among them, as dictionary words; with randomized addresses they differ per run.)
# Exploratory fuzzing: MPAPIC_FUZZ_SECONDS=600 MPAPIC_FUZZ_SEED=0 (a fresh seed, by time).
# Inputs a run found are kept as regression seeds in the corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
seed=${MPAPIC_FUZZ_SEED:-1}
if [[ -n ${MPAPIC_FUZZ_SECONDS:-} ]]; then
  budget=(-max_total_time="$MPAPIC_FUZZ_SECONDS"); unit="in ${MPAPIC_FUZZ_SECONDS} s"
else
  budget=(-runs="${MPAPIC_FUZZ_RUNS:-40000}" -reload=0); unit="(seed $seed)"
fi
fixed_addresses=()
if setarch "$(uname -m)" -R true 2>/dev/null; then
  fixed_addresses=(setarch "$(uname -m)" -R)
else
  echo "fuzz: cannot turn address randomization off here (setarch -R); the inputs tried may differ from run to run"
fi
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j"$(nproc)"
mkdir -p build-fuzz/artifacts
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0}
status=0
for name in case_file set pvd vti series reference; do
  work=$(mktemp -d)
  log=build-fuzz/fuzz_$name.log
  start=$(date +%s%N)
  if "${fixed_addresses[@]}" build-fuzz/tests/fuzz/fuzz_$name -seed="$seed" "${budget[@]}" -timeout=10 -rss_limit_mb=2048 \
       -max_len=65536 -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/$name- "$work" tests/fuzz/corpus/$name \
       >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
    tenths=$(( ($(date +%s%N) - start) / 100000000 ))
    echo "fuzz_$name: $runs executions $unit, $((tenths / 10)).$((tenths % 10)) s, no crash"
  else
    echo "fuzz_$name: FAILED (input in build-fuzz/artifacts/, log $log)"; tail -40 "$log"; status=1
  fi
  rm -rf "$work"
done
exit $status
