#!/usr/bin/env bash
# mpapic report on a small real batch (vortex_sheet_2d_ci at 32 x 16, t = 0..1: OpenFOAM,
# APIC at nu_t 0 and 0.01), with a failed third run added to pair.json the way mpapic pair
# records one, loaded in headless Chromium: every image must decode (naturalWidth > 0), the
# page must name the failed run, carry every section and the +- of every ratio, and must
# not reach for the network. `report RUN RUN_B` adds the side-by-side section. Bad input
# must exit 2.
# Usage: report_browser.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1
src=$2
py=/usr/bin/python3
[ -x "$py" ] || py=python3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$mpapic" pair "$src/tests/integration/pair_ci/vortex_sheet_2d_ci.toml" --nu-t 0,0.01 --out "$dir/run" --quiet \
  --set "domain.cells=[32,16]" --set time.end=1 --set compare.average_from=0.5 >"$dir/pair.out" 2>&1 \
  || { cat "$dir/pair.out"; fail "mpapic pair"; }
# The OpenFOAM folder opens in ParaView (case.foam) and Allclean removes what Allrun makes,
# keeping the case: system/, 0.orig, mpapic's forces.csv.
foam="$dir/run/openfoam"
[ -f "$foam/case.foam" ] && [ -x "$foam/Allclean" ] && [ -x "$foam/Allrun" ] || fail "no case.foam / Allclean / Allrun"
cp -r "$foam" "$dir/foam_copy" && "$dir/foam_copy/Allclean" || fail "Allclean"
[ ! -e "$dir/foam_copy/VTK" ] && [ ! -e "$dir/foam_copy/log.blockMesh" ] && [ ! -e "$dir/foam_copy/1" ] \
  && [ ! -e "$dir/foam_copy/constant/polyMesh" ] || fail "Allclean left outputs: $(ls "$dir/foam_copy")"
[ -d "$dir/foam_copy/0.orig" ] && [ -f "$dir/foam_copy/system/controlDict" ] && [ -f "$dir/foam_copy/forces.csv" ] \
  || fail "Allclean removed the case: $(ls "$dir/foam_copy")"
"$py" - "$dir/run" <<'P'
import json, os, sys
run = sys.argv[1]
p = json.load(open(os.path.join(run, "pair.json")))
p["steps"].append({"name": "apic_nut0.02", "kind": "apic", "status": "failed", "exit_code": 3,
                   "failure": "exit 3 (blow-up)", "log": "logs/apic_nut0.02.log"})
open(os.path.join(run, "logs", "apic_nut0.02.log"), "w").write("error: blow-up at step 301, t = 1.21, phase advection\n")
json.dump(p, open(os.path.join(run, "pair.json"), "w"))
P
"$mpapic" report "$dir/run" || fail "mpapic report exit $?"
page="$dir/run/report/index.html"
[ -s "$page" ] || fail "no $page"
for s in "Added turbulence" "Energy spectra" "Energy and enstrophy over time" "Vorticity PDFs" "Field images" \
         "Energy budget" "Benchmark" "Time-averaged statistics" "Runs: time, steps, pressure iterations" "Run parameters" \
         "Provenance" "apic_nut0.02: exit 3 (blow-up)" "matched mesh" "no published benchmark" "series.csv"; do
  grep -q "$s" "$page" || fail "page lacks \"$s\""
done
# Every ratio of the added-turbulence table (3 vs the reference per run, 3 vs nu_t = 0 for
# apic_nut0.01) carries its standard error.
n=$("$py" -c "import re,sys; t=open(sys.argv[1]).read(); a=t.index('<table', t.index('id=\"added\"')); b=t.index('</table>', a); print(len(re.findall(r'± [0-9.e+-]+&times;', t[a:b])))" "$page")
[ "$n" -eq 9 ] || fail "$n ratios with ± in the added-turbulence table, expected 9"
if grep -Eo '(src|href)="(https?:)?//[^"]*' "$page"; then fail "page refers to the network"; fi
want=$(ls "$dir/run/report/figures/"*.png | wc -l)
bash "$src/tests/integration/browser_images.sh" "$page" "$want" || fail "images in chromium"

# Side by side with a second batch (here the same one: every difference 0).
"$mpapic" report "$dir/run" --against "$dir/run" >/dev/null || fail "report --against"
grep -q "Against another batch" "$page" || fail "no side-by-side section"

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
