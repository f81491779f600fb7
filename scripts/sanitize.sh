#!/usr/bin/env bash
# CI's sanitizer pass (called by scripts/test.sh): an ASan + UBSan build (preset `sanitize`)
# of mpapic and the unit tests only, then the unit suite, the bad-input corpus
# (tests/integration/bad_input.sh), a sample of the bad-case generator over the shipped
# cases, and the libFuzzer targets for a fixed number of inputs (scripts/fuzz.sh).
# Any sanitizer report fails the pass. MPAPIC_FUZZ_RUNS sets the inputs per fuzz target,
# MPAPIC_GENERATOR_SAMPLE the generator's sample per case (40).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0}
# Each phase prints its wall and CPU time (CI's budget is 30 min in all).
TIMEFORMAT="sanitize: %R s wall, %U + %S s CPU"
phase() { echo "sanitize: $1"; shift; time "$@"; }
phase "build (preset sanitize)" bash -c "cmake --preset sanitize >/dev/null && cmake --build --preset sanitize -j$jobs \
  --target mpapic test_data_formats test_solver test_openfoam_cases test_compare test_process test_batch"
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
for t in test_data_formats test_solver test_openfoam_cases test_compare test_process test_batch; do
  phase "$t" build-sanitize/tests/$t --gtest_brief=1
done
# Every shipped case at its own grid, a few steps (two frames) each.
shipped() {
  for case in cases/*.toml; do
    out=build-sanitize/shipped/$(basename "$case" .toml)
    rm -rf "$out"
    echo "sanitize: mpapic run $case"
    build-sanitize/apps/mpapic run "$case" --out "$out" --set time.end=0.02 --set time.output_interval=0.01 --quiet
  done
}
phase "every shipped case, two frames" shipped
phase "bad-input corpus" bash tests/integration/bad_input.sh build-sanitize/apps/mpapic "$PWD"
phase "bad-case generator sample" python3 tests/integration/bad_case_generator.py build-sanitize/apps/mpapic "$PWD" \
  --sample "${MPAPIC_GENERATOR_SAMPLE:-40}" --runs 3
phase "fuzz targets" bash scripts/fuzz.sh
