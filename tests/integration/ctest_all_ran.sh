#!/usr/bin/env bash
# scripts/ctest_all_ran.py, the skip gate of scripts/test.sh: on a small CTest project it
# must fail (exit 1, naming each test) when a test is skipped by SKIP_RETURN_CODE, by
# GTEST_SKIP's output (the SKIP_REGULAR_EXPRESSION gtest_discover_tests sets) or is
# disabled, and pass when every test ran, a failing one included (ctest's exit code has
# that one). A missing JUnit file is bad input (exit 2).
# Usage: ctest_all_ran.sh SOURCE_DIR
set -uo pipefail
src=$1
py=/usr/bin/python3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; cat "$dir/out" 2>/dev/null; exit 1; }
project() {  # project NAME CMAKE-LINES: configure and run it, writing NAME.xml
  mkdir -p "$dir/$1"
  printf 'cmake_minimum_required(VERSION 3.21)\nproject(%s NONE)\nenable_testing()\n%s\n' "$1" "$2" >"$dir/$1/CMakeLists.txt"
  cmake -S "$dir/$1" -B "$dir/$1/build" >/dev/null || fail "cmake $1"
  (cd "$dir/$1/build" && ctest --output-junit "$dir/$1.xml" >/dev/null 2>&1)
  [ -s "$dir/$1.xml" ] || fail "ctest wrote no $dir/$1.xml"
}
project skips '
add_test(NAME ran COMMAND true)
add_test(NAME no_slurm COMMAND sh -c "exit 77")
set_tests_properties(no_slurm PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME gtest_skip COMMAND sh -c "echo \"[  SKIPPED ] FoamVtk.Reads\"")
set_tests_properties(gtest_skip PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
add_test(NAME switched_off COMMAND true)
set_tests_properties(switched_off PROPERTIES DISABLED TRUE)'
"$py" "$src/scripts/ctest_all_ran.py" "$dir/skips.xml" >"$dir/out" 2>&1; code=$?
[ $code -eq 1 ] || fail "skipped tests: exit $code, expected 1"
for t in no_slurm gtest_skip switched_off; do grep -q "^  $t: " "$dir/out" || fail "$t not named"; done
grep -q "^  ran: " "$dir/out" && fail "a test that ran was named"
grep -q "3 of 4 tests did not run" "$dir/out" || fail "the count"

project all_ran '
add_test(NAME ran COMMAND true)
add_test(NAME failed COMMAND false)'
"$py" "$src/scripts/ctest_all_ran.py" "$dir/all_ran.xml" >"$dir/out" 2>&1 || fail "every test ran: exit $?, expected 0"
"$py" "$src/scripts/ctest_all_ran.py" "$dir/none.xml" >"$dir/out" 2>&1; code=$?
[ $code -eq 2 ] || fail "a missing JUnit file: exit $code, expected 2"
echo "ok: skipped and disabled tests fail the gate, tests that ran (passed or failed) do not"
