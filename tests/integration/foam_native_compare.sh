#!/usr/bin/env bash
# Integration test: compare reads an OpenFOAM case as it is (data_formats/foam_native.hpp).
# The vortex sheet (body-fitted O-grid, the disc a hole in the mesh) runs on 2 ranks and
# stays decomposed: no reconstructPar, no foamToVTK. compare's metrics against it must
# equal those against the same run reconstructed (read natively) and those of the old
# path (reconstructPar + foamToVTK) to 1e-10 relative, with the same masks; with
# writeFormat ascii and binary. Both readers hold float32 (foamToVTK writes it, VTK 9.1's
# OpenFOAM reader reads into it), the same rounding of the same numbers: measured 3.8e-12
# and 1.4e-15, from means near zero (compare/resample.md). Then bad input: a folder that
# is not an OpenFOAM case, a case without a mesh and a case grid the mesh does not cover
# exit 2 naming the folder and what is missing. Fails (never skips) without OpenFOAM.
# Usage: foam_native_compare.sh MPAPIC SOURCE_DIR OUT
set -uo pipefail
mpapic=$1 src=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
source "$(dirname "$0")/expect2.sh"  # fail, expect2
case_file="$src/cases/vortex_sheet_2d.toml"
S=(--set domain.cells=[64,32] --set time.end=0.3 --set time.output_interval=0.1)

"$mpapic" run "$case_file" --out "$out/apic" "${S[@]}" --quiet || fail "mpapic run"

metrics_diff() {  # metrics_diff A.json B.json RTOL LABEL: every metric of A equals B's to RTOL
  python3 - "$@" <<'PY'
import json, math, sys
a, b, rtol, label = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), float(sys.argv[3]), sys.argv[4]
# The reference's metrics carry its label (the folder's name): compared as "reference."
def metrics(doc):
    ref = doc["reference"]["label"] + "."
    return {("reference." + k[len(ref):] if k.startswith(ref) else k): v for k, v in doc["metrics"].items()}
ma, mb = metrics(a), metrics(b)
assert ma.keys() == mb.keys(), (label, set(ma) ^ set(mb))
assert a["grid"] == b["grid"], (label, a["grid"], b["grid"])  # fluid, band and bulk points: the same mask
worst, name, n = 0.0, "", 0
for k in ma:
    x, y = ma[k], mb[k]
    if not isinstance(x, (int, float)) or not isinstance(y, (int, float)) or isinstance(x, bool):
        assert x == y, (label, k, x, y)
        continue
    n += 1
    scale = max(abs(x), abs(y))
    d = 0.0 if scale == 0 else abs(x - y) / scale
    if d > worst:
        worst, name = d, k
print(f"{label}: {n} metrics, largest relative difference {worst:.3g} ({name or '-'})")
if worst > rtol:
    sys.exit(f"FAIL: {label}: {name} differs by {worst:.3g} relative (tolerance {rtol:g})")
PY
}

for fmt in ascii binary; do
  run="$out/$fmt"
  "$mpapic" foam "$case_file" --out "$run" "${S[@]}" --mesh bodyfitted --np 2 --set openfoam.write_format=\"$fmt\" --quiet ||
    fail "mpapic foam --np 2 ($fmt)"
  d="$run/openfoam"
  [ -d "$d/processor1/0.3" ] || fail "$fmt: no processor1/0.3"
  [ ! -e "$d/0.3" ] && [ ! -e "$d/VTK" ] && [ ! -f "$d/log.reconstructPar" ] && [ ! -f "$d/log.foamToVTK" ] ||
    fail "$fmt: the case was reconstructed or converted"
  [ "$fmt" = ascii ] || grep -Eq "^ *format +binary;" "$d/processor0/0.3/U" || fail "$fmt: processor0/0.3/U is not binary"
  # The same run reconstructed (a copy, processor*/ removed), and the old path: reconstructPar
  # + foamToVTK, its VTK/ alone in a folder (compare reads foamToVTK output only there).
  cp -r "$d" "$run/whole" && (cd "$run/whole" && reconstructPar > log.reconstructPar 2>&1 &&
    foamToVTK -fields '(U)' > log.foamToVTK 2>&1) || fail "$fmt: reconstructPar / foamToVTK"
  mkdir -p "$run/vtk_only" && mv "$run/whole/VTK" "$run/vtk_only/VTK" && rm -rf "$run/whole"/processor*
  cp "$d"/forces.csv "$d"/probes.csv "$d"/foam_run.json "$d"/log.pimpleFoam "$run/vtk_only/"  # what compare reads beside the fields
  for ref in openfoam whole vtk_only; do
    dir="$d"
    [ "$ref" = openfoam ] || dir="$run/$ref"
    "$mpapic" compare --ref "$dir" --test "$out/apic" --out "$run/compare_$ref" --case "$case_file" "${S[@]}" \
      2> "$run/compare_$ref.log" || { tail -5 "$run/compare_$ref.log"; fail "$fmt: compare --ref $ref"; }
  done
  # The ParaView script beside the outputs: this comparison's runs, layout and last time,
  # and valid Python (it needs pvpython to run; CI has no ParaView).
  py="$run/compare_openfoam/side_by_side.py"
  python3 -m py_compile "$py" || fail "$fmt: side_by_side.py does not parse"
  for line in "APIC = \"$(realpath "$out/apic")\"" "OPENFOAM = \"$(realpath "$d")\"" "DECOMPOSED = True" "TIME = 0.29999999999999999" \
      'OPENFOAM_VELOCITY = "U"'; do
    grep -qxF "$line" "$py" || fail "$fmt: side_by_side.py lacks the line: $line"
  done
  grep -q 'CaseType = "Decomposed Case" if DECOMPOSED' "$py" && grep -q '"mag(velocity)", f"mag({OPENFOAM_VELOCITY})"' "$py" ||
    fail "$fmt: side_by_side.py does not read the decomposed case or colour by |v|"
  [ ! -e "$run/compare_vtk_only/side_by_side.py" ] || fail "$fmt: side_by_side.py for a foamToVTK-only reference"
  metrics_diff "$run/compare_openfoam/metrics.json" "$run/compare_whole/metrics.json" 1e-10 "$fmt decomposed vs reconstructed" ||
    fail "$fmt: decomposed vs reconstructed"
  metrics_diff "$run/compare_openfoam/metrics.json" "$run/compare_vtk_only/metrics.json" 1e-10 "$fmt native vs foamToVTK" ||
    fail "$fmt: native vs foamToVTK"
done

mkdir -p "$out/not_a_case" && echo "results" > "$out/not_a_case/notes.txt"
expect2 "$out/not_a_case: not a run compare reads" "$mpapic" compare --ref "$out/not_a_case" --test "$out/apic" \
  --out "$out/c2" --case "$case_file" "${S[@]}"
mkdir -p "$out/no_mesh/system" && cp "$out/ascii/openfoam/system/controlDict" "$out/no_mesh/system/"
expect2 "$out/no_mesh: no mesh" "$mpapic" compare --ref "$out/no_mesh" --test "$out/apic" --out "$out/c2" --case "$case_file" "${S[@]}"
# A case grid reaching y = 1.5 over a mesh of y 0 .. 1 (the spacing kept): the gap is named.
expect2 "does not cover the case grid: it misses y from 1 to 1.5" "$mpapic" compare --ref "$out/ascii/openfoam" --test "$out/apic" \
  --out "$out/c2" --case "$case_file" "${S[@]}" --set domain.size=[2.0,1.5] --set domain.cells=[64,48]
echo "ok: foam_native_compare"
