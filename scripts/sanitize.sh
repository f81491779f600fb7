#!/usr/bin/env bash
# CI's sanitizer pass (called by scripts/test.sh): an ASan + UBSan build (preset `sanitize`)
# of mpapic and the unit tests only, then the unit suite, the bad-input corpus
# (tests/integration/bad_input.sh), a sample of the bad-case generator over the shipped
# cases, and the libFuzzer targets for a bounded time (scripts/fuzz.sh).
# Any sanitizer report fails the pass. MPAPIC_FUZZ_SECONDS sets the time per fuzz target.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0}
cmake --preset sanitize
cmake --build --preset sanitize -j"$jobs" --target mpapic test_data_formats test_solver test_openfoam_cases test_compare
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
for t in test_data_formats test_solver test_openfoam_cases test_compare; do
  echo "sanitize: $t"
  build-sanitize/tests/$t --gtest_brief=1
done
# Every shipped case at its own grid, a few steps (two frames) each.
for case in cases/*.toml; do
  out=build-sanitize/shipped/$(basename "$case" .toml)
  rm -rf "$out"
  echo "sanitize: mpapic run $case"
  build-sanitize/apps/mpapic run "$case" --out "$out" --set time.end=0.02 --set time.output_interval=0.01 --quiet
done
bash tests/integration/bad_input.sh build-sanitize/apps/mpapic "$PWD"
python3 tests/integration/bad_case_generator.py build-sanitize/apps/mpapic "$PWD" --sample 40 --runs 3
bash scripts/fuzz.sh
