#!/usr/bin/env bash
# Integration test: `mpapic foam` on a shipped case (shrunk with --set) writes an OpenFOAM
# case that passes checkMesh, runs a few time steps, and leaves its time folders (a
# parallel run's processor*/ not reconstructed; VTK/ only with --vtk) and the csv files
# with the agreed columns. Fails (never skips) when OpenFOAM is missing.
# Usage: foam_case_runs.sh MPAPIC SOURCE_DIR OUT CASE MESH FORCES_HEADER PROBES_HEADER [--set k=v ...]
set -euo pipefail
mpapic=$1 src=$2 out=$3 case=$4 mesh=$5 forces_header=$6 probes_header=$7
shift 7
rm -rf "$out"
"$mpapic" foam "$src/cases/$case.toml" --out "$out" --mesh "$mesh" --quiet "$@"
d="$out/openfoam"
fail() { echo "FAIL: $*" >&2; exit 1; }
grep -q "Mesh OK." "$d/log.checkMesh" || fail "checkMesh did not pass"
[ -x "$d/Allrun" ] || fail "no executable Allrun"
# The results stay as OpenFOAM wrote them: time folders (processor*/ after a parallel run,
# not reconstructed), read by compare natively. VTK/ only with --vtk.
want_vtk=0 parallel=0
for a in "$@"; do [ "$a" = --vtk ] && want_vtk=1; done
if [ -d "$d/processor1" ]; then parallel=1; fi
results="$d"
if [ "$parallel" = 1 ]; then
  results="$d/processor0"
  [ ! -f "$d/log.reconstructPar" ] || fail "reconstructPar ran (compare reads processor*/ as it is)"
  for t in "$d"/[0-9]*; do
    [ "$(basename "$t")" = 0 ] || [ "$(basename "$t")" = 0.orig ] || fail "a reconstructed time folder $t (expected processor*/ only)"
  done
  grep -q "stays decomposed" "$d/Allrun" || fail "Allrun does not say the case stays decomposed"
  python3 -c "import json; assert json.load(open('$d/foam_run.json'))['decomposed'] is True" || fail "foam_run.json: decomposed is not true"
fi
last=$(cd "$results" && ls -d [0-9]* | grep -v orig | sort -g | tail -1)
[ "$last" != 0 ] || fail "no time folder after 0 in $results"
for f in U p vorticity; do
  [ -f "$results/$last/$f" ] || fail "field $f missing in $results/$last"
done
if [ "$want_vtk" = 0 ]; then
  [ ! -e "$d/VTK" ] && [ ! -f "$d/log.foamToVTK" ] || fail "foamToVTK ran without --vtk"
else
  [ -f "$d/VTK/openfoam.vtm.series" ] || fail "--vtk: no VTK/openfoam.vtm.series"
  last_vtu="$d/VTK/openfoam_$(cd "$d/VTK" && ls -d openfoam_*/ | sed 's/openfoam_//; s/\///' | sort -n | tail -1)"
  # The solution is cell data (foamToVTK adds interpolated point data too).
  cell_data=$(sed -n '/<CellData/,/<\/CellData>/p' "$last_vtu/internal.vtu" | grep -ao "Name=['\"][A-Za-z]*['\"]" || true)
  for f in U p vorticity; do
    echo "$cell_data" | grep -qE "Name=['\"]$f['\"]" || fail "--vtk: cell field $f missing in $last_vtu/internal.vtu (found: $cell_data)"
  done
fi
# A csv: the header as agreed, then rows of finite numbers with that many columns and
# increasing time.
check_csv() {
  local file=$1 header=$2
  [ -f "$file" ] || fail "no $file"
  # '#' lines first (forces.csv states its coefficients' scale), then the header.
  [ "$(grep -v '^#' "$file" | head -1)" = "$header" ] || fail "$file header is '$(grep -v '^#' "$file" | head -1)', expected '$header'"
  awk -F, -v n="$(echo "$header" | awk -F, '{print NF}')" '
    /^#/ { next }
    !seen { seen = 1; next }
    { if (NF != n) { print "row " NR " has " NF " columns"; bad = 1; exit 1 }
      for (i = 1; i <= NF; i++) if ($i !~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/) { print "row " NR ": not a number: " $i; bad = 1; exit 1 }
      if (rows > 0 && $1 <= prev) { print "time not increasing at row " NR; bad = 1; exit 1 }
      prev = $1; rows++ }
    END { if (!bad && rows < 2) { print "fewer than 2 rows"; exit 1 } }' "$file" || fail "$file does not parse"
}
if [ "$forces_header" != "-" ]; then check_csv "$d/forces.csv" "$forces_header"; fi
if [ "$probes_header" != "-" ]; then check_csv "$d/probes.csv" "$probes_header"; fi
# forces.csv and probes.csv again from postProcessing/, as mpapic foam wrote them, byte for
# byte: by `mpapic foam case.toml --csv-only DIR` (the case.toml written into the folder),
# and with ALLRUN_CHECK=1 by Allrun run from a copy of the folder (it reruns everything and
# ends with that call, through the mpapic that wrote the case).
csvs=""
if [ "$forces_header" != "-" ]; then csvs="$csvs forces.csv"; fi
if [ "$probes_header" != "-" ]; then csvs="$csvs probes.csv"; fi
if [ -n "$csvs" ]; then
  mkdir -p "$out/first"
  for f in $csvs; do mv "$d/$f" "$out/first/$f"; done
  "$mpapic" foam "$d/case.toml" --csv-only "$d" --mesh "$mesh" --quiet || fail "mpapic foam --csv-only: exit $?"
  for f in $csvs; do cmp "$out/first/$f" "$d/$f" || fail "--csv-only rebuilt a different $f"; done
  if [ "${ALLRUN_CHECK:-0}" = 1 ]; then
    cp -r "$d" "$out/copy"
    rm -f "$out/copy/forces.csv" "$out/copy/probes.csv"
    "$out/copy/Allrun" > "$out/allrun.log" 2>&1 || { tail -20 "$out/allrun.log"; fail "Allrun"; }
    grep -q "mpapic foam --csv-only" "$out/allrun.log" || fail "Allrun did not call mpapic foam --csv-only"
    for f in $csvs; do cmp "$out/first/$f" "$out/copy/$f" || fail "Allrun rebuilt a different $f"; done
  fi
fi
# Bad input: --csv-only on a folder that never ran.
rc=0
"$mpapic" foam "$d/case.toml" --csv-only "$out/nowhere" --mesh "$mesh" --quiet 2> "$out/nowhere.err" || rc=$?
[ "$rc" = 2 ] && grep -q "nowhere/postProcessing" "$out/nowhere.err" || fail "--csv-only on a missing folder: exit $rc, $(cat "$out/nowhere.err")"
python3 -c "import json,sys; r=json.load(open('$d/foam_run.json')); assert r['cells'] > 0 and r['openfoam_version'] and r['ran'], r" \
  || fail "foam_run.json incomplete"
echo "ok: $case $mesh ($(python3 -c "import json; print(json.load(open('$d/foam_run.json'))['cells'])") cells)"
