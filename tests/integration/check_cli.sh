#!/usr/bin/env bash
# mpapic check from the command line: the exit codes CI gates on (0 pass, 1 fail, 2 bad
# input), the table, and --update writing a reference that then passes.
# Usage: check_cli.sh MPAPIC
set -uo pipefail
mpapic=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
status=0
expect() {  # expect CODE DESCRIPTION -- command...
  local want=$1 what=$2; shift 3
  "$@" >"$dir/out" 2>&1
  local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL: $what: exit $got, expected $want"; cat "$dir/out"; status=1
  else
    echo "ok: $what (exit $got)"
  fi
}
cat >"$dir/metrics.json" <<'J'
{"schema": "mpapic.metrics", "schema_version": 2, "metrics": {"openfoam.enstrophy": 100.0, "apic_nut0.01.ratio_enstrophy": 1.3}}
J
cat >"$dir/ref.json" <<'J'
{"metrics": {"openfoam.enstrophy": {"value": 101, "tolerance": "relative", "amount": 0.02},
             "apic_nut0.01.ratio_enstrophy": {"value": 1.2, "tolerance": "interval", "min": 1.1, "max": 1.5}}}
J
sed 's/"amount": 0.02/"amount": 0.005/' "$dir/ref.json" >"$dir/ref_tight.json"
sed 's/openfoam.enstrophy"/openfoam.vortex_count"/' "$dir/ref.json" >"$dir/ref_missing.json"
sed 's/"relative"/"percent"/' "$dir/ref.json" >"$dir/ref_badkind.json"

expect 0 "all inside tolerance" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref.json"
grep -q "openfoam.enstrophy.*100.*101.*rel 2%.*pass" "$dir/out" || { echo "FAIL: table row"; cat "$dir/out"; status=1; }
expect 1 "1% off with 0.5% tolerance" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_tight.json"
grep -q "FAIL" "$dir/out" || { echo "FAIL: no FAIL in table"; status=1; }
expect 2 "metric named in the reference missing" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_missing.json"
grep -q "metrics.openfoam.vortex_count" "$dir/out" || { echo "FAIL: missing key not named"; cat "$dir/out"; status=1; }
expect 2 "bad tolerance kind" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_badkind.json"
grep -q "ref_badkind.json: metrics.openfoam.enstrophy.tolerance" "$dir/out" || { echo "FAIL: file/key not named"; cat "$dir/out"; status=1; }
expect 2 "unreadable metrics file" -- "$mpapic" check "$dir/none.json" --reference "$dir/ref.json"
expect 2 "no --reference" -- "$mpapic" check "$dir/metrics.json"
cp "$dir/ref_tight.json" "$dir/ref_up.json"
expect 0 "--update" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_up.json" --update
expect 0 "updated reference passes" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_up.json"
grep -q '"amount": 0.005' "$dir/ref_up.json" || { echo "FAIL: tolerance not kept"; status=1; }
grep -q '"git_revision"' "$dir/ref_up.json" || { echo "FAIL: no provenance"; status=1; }
expect 2 "--update of a new file without --default-tolerance" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/new.json" --update
expect 0 "--update of a new file" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/new.json" --update --default-tolerance relative:0.1
expect 0 "new file passes" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/new.json"
exit $status
