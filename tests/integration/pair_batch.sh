#!/usr/bin/env bash
# mpapic pair as a batch, with its sub-steps replaced by tests/integration/pair/fake_children.sh:
# a run that blows up does not stop the others; compare gets only the runs that finished;
# the report, pair.json, the summary and the exit code (1) name the failed run; the
# OpenFOAM reference is reused for an unchanged case and re-run when a key it reads changes.
# Usage: pair_batch.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1
src=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
export MPAPIC_CHILD_EXECUTABLE="$src/tests/integration/pair/fake_children.sh"
export FAKE_REAL_MPAPIC=$mpapic FAKE_SRC=$src FAKE_CALLS="$dir/calls" FAKE_FAIL_NUT=0.02
case_file="$src/cases/vortex_sheet_2d.toml"

"$mpapic" pair "$case_file" --nu-t 0,0.01,0.02 --out "$dir/run" >"$dir/out1" 2>&1; code=$?
cat "$dir/out1"
[ $code -eq 1 ] || fail "one failed run: exit $code, expected 1"
grep -q "FAILED: apic_nut0.02" "$dir/out1" || fail "summary does not name apic_nut0.02"
grep -q "exit 3 (blow-up)" "$dir/out1" || fail "summary does not say blow-up"
grep -q "\[pair 3/6 apic_nut0.01\] .* t = 0.20 step 20" "$dir/out1" || fail "child progress not passed through"
grep -q "^compare --ref $dir/run/openfoam --test $dir/run/apic_nut0 --test $dir/run/apic_nut0.01 --out $dir/run/compare" "$dir/calls" \
  || { cat "$dir/calls"; fail "compare not given exactly the finished runs"; }
grep -q "^run $case_file --out $dir/run/apic_nut0.02 --set micropolar.nu_t=0.02" "$dir/calls" || fail "run args"
grep -q "^report $dir/run" "$dir/calls" || fail "report not called on the run folder"
grep -q "blow-up: CFL 7.3" "$dir/run/logs/apic_nut0.02.log" || fail "child stderr not logged"
/usr/bin/python3 - "$dir/run/pair.json" <<'P' || fail "pair.json"
import json, sys
p = json.load(open(sys.argv[1]))
assert p["failed"] == ["apic_nut0.02"], p["failed"]
st = {s["name"]: s["status"] for s in p["steps"]}
assert st == {"openfoam": "ok", "apic_nut0": "ok", "apic_nut0.01": "ok", "apic_nut0.02": "failed",
              "compare": "ok", "report": "ok"}, st
P
[ "$(grep -c '^foam ' "$dir/calls")" -eq 1 ] || fail "foam calls"

# Same case, other nu_t: the reference is reused (no foam call).
"$mpapic" pair "$case_file" --nu-t 0.01 --out "$dir/run" >"$dir/out2" 2>&1 || fail "second pair: exit $?"
grep -q "openfoam\] reused" "$dir/out2" || fail "reference not reused"
[ "$(grep -c '^foam ' "$dir/calls")" -eq 1 ] || fail "foam re-run for an unchanged case"
# A key OpenFOAM reads changed: re-run.
"$mpapic" pair "$case_file" --nu-t 0.01 --set fluid.nu=5e-4 --out "$dir/run" >"$dir/out3" 2>&1 || fail "third pair: exit $?"
[ "$(grep -c '^foam ' "$dir/calls")" -eq 2 ] || fail "foam not re-run after fluid.nu changed"
grep -q "^foam $case_file --out $dir/run --mesh bodyfitted --set fluid.nu=5e-4" "$dir/calls" || fail "foam args"

# Bad input: nothing runs, exit 2.
n=$(wc -l <"$dir/calls")
"$mpapic" pair "$case_file" --nu-t 0,abc --out "$dir/bad" >/dev/null 2>&1; code=$?
[ $code -eq 2 ] || fail "--nu-t abc: exit $code"
"$mpapic" pair "$case_file" --set fluid.nu=-1 --out "$dir/bad" >/dev/null 2>&1; code=$?
[ $code -eq 2 ] || fail "fluid.nu=-1: exit $code"
"$mpapic" pair "$case_file" --mesh snappy --out "$dir/bad" >/dev/null 2>&1; code=$?
[ $code -eq 2 ] || fail "--mesh snappy: exit $code"
[ "$(wc -l <"$dir/calls")" -eq "$n" ] || fail "bad input started a sub-step"
echo ok
