#!/usr/bin/env bash
# The CI gate on a shipped case file as users run it: cases/CASE.toml with one reduction,
# domain.cells halved along every axis, and nothing else changed (its splitting, OpenFOAM
# mesh, times and averaging window as shipped). mpapic pair at nu_t 0 and 0.01, the
# report's images in Chromium, mpapic check against tests/reference/CASE_shipped_ci.json.
# Each SPLITTING named after it reruns the APIC side with apic.splitting = SPLITTING in the
# same folder (the OpenFOAM reference reused: [apic] is not part of its key) and checks
# tests/reference/CASE_shipped_ci_SPLITTING.json. The references' tolerances come from
# seed ensembles (mpapic check --ensemble: data_formats/reference_metrics.md).
# Usage: pair_ci_shipped.sh MPAPIC SOURCE_DIR CASE RUN_ROOT [SPLITTING ...]
set -uo pipefail
mpapic=$1 src=$2 case=$3 root=$4
shift 4
case_file="$src/cases/$case.toml"
run="$root/${case}_shipped"
py=/usr/bin/python3
# The one reduction: half the cells along each axis of the case as shipped.
cells=$("$mpapic" case "$case_file" | "$py" -c "import sys, tomllib; print(','.join(str(n // 2) for n in tomllib.loads(sys.stdin.read())['domain']['cells']))") \
  || { echo "FAIL: cannot read domain.cells of $case_file"; exit 1; }
reduced=(--set "domain.cells=[$cells]")
status=0
gate() {  # gate LABEL REFERENCE [--set ...]: pair, then check
  local label=$1 reference=$2 start=$SECONDS
  shift 2
  "$mpapic" pair "$case_file" --nu-t 0,0.01 --out "$run" --quiet "${reduced[@]}" "$@"; local code=$?
  echo "pair $case ($label, cells [$cells]): exit $code after $((SECONDS - start)) s"
  [ $code -eq 0 ] || { echo "FAIL: mpapic pair exit $code (see $run/pair.json, $run/logs/)"; status=1; return; }
  "$mpapic" check "$run/compare/metrics.json" --reference "$reference" || status=1
}
gate "as shipped" "$src/tests/reference/${case}_shipped_ci.json"
bash "$src/tests/integration/browser_images.sh" "$run/report/index.html" || status=1
for splitting in "$@"; do
  gate "apic.splitting = $splitting" "$src/tests/reference/${case}_shipped_ci_$splitting.json" --set "apic.splitting=$splitting"
done
exit $status
