#!/usr/bin/env bash
# mpapic check from the command line: the exit codes CI gates on (0 pass, 1 fail, 2 bad
# input), the table, and --update: it re-centres rows that pass, refuses (exit 1, the file
# byte for byte as it was) a row that fails unless --accept gives a reason, which is then
# stored in that row with the time and git revision, and never moves an interval's band;
# --ensemble setting a row's tolerance from the spread of three seeds.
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
# --update of rows that all pass: values re-centred, tolerances kept, provenance written.
cp "$dir/ref.json" "$dir/ref_up.json"
expect 0 "--update of passing rows" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_up.json" --update
expect 0 "updated reference passes" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_up.json"
grep -q '"amount": 0.02' "$dir/ref_up.json" || { echo "FAIL: tolerance not kept"; status=1; }
grep -q '"git_revision"' "$dir/ref_up.json" || { echo "FAIL: no provenance"; status=1; }
grep -q '"value": 100.0' "$dir/ref_up.json" || { echo "FAIL: value not re-centred"; cat "$dir/ref_up.json"; status=1; }
# A failing row (100 against 101 +- 0.5 %) is not rewritten without --accept: exit 1, file unchanged.
cp "$dir/ref_tight.json" "$dir/ref_fail.json"
expect 1 "--update of a failing row without --accept" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_fail.json" --update
grep -q "not updated.*openfoam.enstrophy\|openfoam.enstrophy.*--accept" "$dir/out" || { echo "FAIL: the refused row is not named"; cat "$dir/out"; status=1; }
cmp -s "$dir/ref_tight.json" "$dir/ref_fail.json" || { echo "FAIL: a refused --update changed the file"; status=1; }
expect 2 "--accept without a reason" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_fail.json" --update --accept " "
expect 2 "--accept without --update" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_fail.json" --accept "x"
cmp -s "$dir/ref_tight.json" "$dir/ref_fail.json" || { echo "FAIL: a refused --accept changed the file"; status=1; }
# With --accept the row moves and carries the reason, the time, the revision and both values.
expect 0 "--update --accept" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_fail.json" --update --accept "viscosity fixed: the new enstrophy is right"
expect 0 "accepted reference passes" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_fail.json"
python3 - "$dir/ref_fail.json" <<'P' || { echo "FAIL: the accepted row's record"; cat "$dir/ref_fail.json"; status=1; }
import json, re, sys
m = json.load(open(sys.argv[1]))["metrics"]
a = m["openfoam.enstrophy"]["accepted"]
assert len(a) == 1 and a[0]["reason"] == "viscosity fixed: the new enstrophy is right", a
assert a[0]["previous_value"] == 101 and a[0]["value"] == 100.0, a
assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", a[0]["time"]) and a[0]["git_revision"], a
assert "accepted" not in m["apic_nut0.01.ratio_enstrophy"], "a passing row got an acceptance"
P
# An interval's band is never moved by --update, even with --accept.
sed 's/"min": 1.1, "max": 1.5/"min": 1.4, "max": 1.5/' "$dir/ref.json" >"$dir/ref_band.json"
cp "$dir/ref_band.json" "$dir/ref_band_keep.json"
expect 1 "--update --accept of a value outside its interval" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_band.json" --update --accept "x"
grep -q "apic_nut0.01.ratio_enstrophy.*band" "$dir/out" || { echo "FAIL: the band row is not named"; cat "$dir/out"; status=1; }
cmp -s "$dir/ref_band.json" "$dir/ref_band_keep.json" || { echo "FAIL: a refused band update changed the file"; status=1; }
# --ensemble: three runs that differ in the seed set the tolerance of the row they move;
# the exit codes of its misuses.
for i in 1 2 3; do
  sed "s/\"apic_nut0.01.ratio_enstrophy\": 1.3/\"apic_nut0.01.ratio_enstrophy\": 1.2$i/" "$dir/metrics.json" >"$dir/seed$i.json"
done
cp "$dir/ref.json" "$dir/ref_ens.json"
sed -i 's/"interval", "min": 1.1, "max": 1.5/"absolute", "amount": 0.2/' "$dir/ref_ens.json"
expect 0 "--ensemble of three seeds" -- "$mpapic" check "$dir"/seed1.json "$dir"/seed2.json "$dir"/seed3.json --reference "$dir/ref_ens.json" --ensemble
python3 - "$dir/ref_ens.json" <<'P' || { echo "FAIL: the ensemble row"; cat "$dir/ref_ens.json"; status=1; }
import json, sys
m = json.load(open(sys.argv[1]))["metrics"]
r = m["apic_nut0.01.ratio_enstrophy"]
assert r["ensemble"]["members"] == 3 and abs(r["value"] - 1.22) < 1e-12 and r["tolerance"] == "absolute", r
assert abs(r["ensemble"]["stdev"] - 0.01) < 1e-12 and r["ensemble"]["replaced"].startswith("abs 0.2"), r
assert "ensemble" not in m["openfoam.enstrophy"], "a row the seed does not move got an ensemble tolerance"
P
expect 2 "--ensemble of two files" -- "$mpapic" check "$dir"/seed1.json "$dir"/seed2.json --reference "$dir/ref_ens.json" --ensemble
expect 2 "--ensemble with --update" -- "$mpapic" check "$dir"/seed1.json "$dir"/seed2.json "$dir"/seed3.json --reference "$dir/ref_ens.json" --ensemble --update
expect 2 "--false-failure without --ensemble" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref.json" --false-failure 0.1
expect 2 "two metrics files without --ensemble" -- "$mpapic" check "$dir"/seed1.json "$dir"/seed2.json --reference "$dir/ref.json"
expect 2 "--update of a new file without --default-tolerance" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/new.json" --update
expect 0 "--update of a new file" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/new.json" --update --default-tolerance relative:0.1
expect 0 "new file passes" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/new.json"
exit $status
