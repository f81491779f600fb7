#!/usr/bin/env bash
# The CI gate on a small real case: mpapic pair (OpenFOAM + APIC at nu_t 0 and 0.01,
# compare, report), the report's images in Chromium, then mpapic check of the metrics
# against tests/reference/NAME.json. RUN_ROOT/NAME is kept, so a repeated ctest reuses the
# OpenFOAM reference when the case is unchanged.
# With MPAPIC_UPDATE_REFERENCES=1 the rows that pass are re-centred (check --update) as
# well; a row that fails still fails the test and nothing is written: moving it takes
# `mpapic check ... --update --accept "why"` by hand, which the row then records.
# Usage: pair_ci.sh MPAPIC SOURCE_DIR NAME RUN_ROOT
set -uo pipefail
mpapic=$1 src=$2 name=$3 root=$4
case_file="$src/tests/integration/pair_ci/$name.toml"
reference="$src/tests/reference/$name.json"
run="$root/$name"
start=$SECONDS
"$mpapic" pair "$case_file" --nu-t 0,0.01 --out "$run" --quiet; code=$?
echo "pair $name: exit $code after $((SECONDS - start)) s"
[ $code -eq 0 ] || { echo "FAIL: mpapic pair exit $code (see $run/pair.json, $run/logs/)"; exit 1; }
bash "$src/tests/integration/browser_images.sh" "$run/report/index.html" || exit 1
if [ "${MPAPIC_UPDATE_REFERENCES:-0}" = 1 ]; then
  exec "$mpapic" check "$run/compare/metrics.json" --reference "$reference" --update
fi
exec "$mpapic" check "$run/compare/metrics.json" --reference "$reference"
