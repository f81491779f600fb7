#!/usr/bin/env bash
# mpapic report on a synthetic RUN (tests/integration/report/make_synthetic_run.py, shaped
# like data_formats/metrics.md), loaded in headless Chromium: every image must decode
# (naturalWidth > 0), the page must name the failed run and carry every section, and it
# must not reach for the network. Bad input must exit 2.
# Usage: report_browser.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1
src=$2
py=/usr/bin/python3
[ -x "$py" ] || py=python3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$py" "$src/tests/integration/report/make_synthetic_run.py" "$dir/run" || fail "synthetic run"
"$mpapic" report "$dir/run" || fail "mpapic report exit $?"
page="$dir/run/report/index.html"
[ -s "$page" ] || fail "no $page"
for s in "Added turbulence" "Energy spectra" "Energy and enstrophy over time" "Vorticity PDFs" "Field images" \
         "Energy budget" "Benchmark" "Run parameters" "Provenance" "apic_nut0.02: exit 3 (blow-up)"; do
  grep -q "$s" "$page" || fail "page lacks \"$s\""
done
if grep -Eo '(src|href)="(https?:)?//[^"]*' "$page"; then fail "page refers to the network"; fi
# Five matplotlib figures plus the images listed in metrics.json.
want=$(( 5 + $("$py" -c "import json,sys; print(len(json.load(open(sys.argv[1]))['images']))" "$dir/run/compare/metrics.json") ))

bash "$src/tests/integration/browser_images.sh" "$page" "$want" || fail "images in chromium"

# Bad input: no compare/ in RUN, a metrics.json of another schema, a missing directory.
mkdir -p "$dir/empty"
"$mpapic" report "$dir/empty" >"$dir/out" 2>&1; code=$?
[ $code -eq 2 ] && grep -q "compare/metrics.json" "$dir/out" || fail "RUN without compare/: exit $code"
mkdir -p "$dir/bad/compare" && echo '{"schema": "other"}' >"$dir/bad/compare/metrics.json"
"$mpapic" report "$dir/bad" >"$dir/out" 2>&1; code=$?
[ $code -eq 2 ] && grep -q "schema" "$dir/out" || fail "wrong schema: exit $code"
"$mpapic" report "$dir/nonexistent" >/dev/null 2>&1; code=$?
[ $code -eq 2 ] || fail "missing RUN: exit $code"
echo "ok"
