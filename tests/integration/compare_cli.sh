#!/usr/bin/env bash
# Integration test: `mpapic compare` on real OpenFOAM output (the vortex sheet on the
# matched mesh as reference, the body-fitted mesh as test, a few output times), then bad
# input: a missing run, a missing case and a corrupt frame must exit 2 naming the file.
# Usage: compare_cli.sh MPAPIC SOURCE_DIR OUT
set -uo pipefail
mpapic=$1 src=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
source "$(dirname "$0")/expect2.sh"  # fail, expect2
S=(--set domain.cells=[64,32] --set time.end=0.3 --set time.output_interval=0.1)
"$mpapic" foam "$src/cases/vortex_sheet_2d.toml" --out "$out/a" "${S[@]}" --mesh matched --quiet || fail "mpapic foam (matched)"
"$mpapic" foam "$src/cases/vortex_sheet_2d.toml" --out "$out/b" "${S[@]}" --mesh bodyfitted --quiet ||
  fail "mpapic foam (bodyfitted)"
mkdir -p "$out/runs" && mv "$out/a/openfoam" "$out/runs/openfoam" && mv "$out/b/openfoam" "$out/runs/bodyfitted"
"$mpapic" compare --ref "$out/runs/openfoam" --test "$out/runs/bodyfitted" --out "$out/compare" \
  --case "$src/cases/vortex_sheet_2d.toml" "${S[@]}" 2> "$out/compare.log" || { cat "$out/compare.log"; fail "compare failed"; }
grep -q "frame 4/4" "$out/compare.log" || fail "no progress per frame"
for f in metrics.json series.csv spectra.csv pdf.csv images/vorticity_t0.3000.png images/difference_bodyfitted_t0.3000.png; do
  [ -s "$out/compare/$f" ] || fail "$f not written"
done
python3 - "$out/compare/metrics.json" <<'PY' || fail "metrics.json content"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["schema"] == "mpapic.metrics" and d["schema_version"] == 2
assert d["reference"]["label"] == "openfoam" and d["runs"][0]["label"] == "bodyfitted"
m = d["metrics"]
# The same flow on two meshes of one resolution: close, ratios near 1.
assert 0.8 < m["bodyfitted.ratio_enstrophy"] < 1.25, m["bodyfitted.ratio_enstrophy"]
assert m["bodyfitted.error_velocity_l2_rel"] < 0.2, m["bodyfitted.error_velocity_l2_rel"]
assert d["grid"]["fluid_points"] < 64 * 32  # the disc is masked
assert d["reference"]["benchmark"]["obstacle"] == "disc"
# The matched mesh's staircase and the O-grid differ most at the disc: the band around it
# carries more of the difference than the bulk (wall_band = 3 by default).
assert d["grid"]["band_points"] > 0 and d["grid"]["bulk_points"] + d["grid"]["band_points"] == d["grid"]["fluid_points"]
assert m["bodyfitted.band_error_velocity_l2_rel"] > m["bodyfitted.bulk_error_velocity_l2_rel"], m
assert "bodyfitted.ratio_enstrophy_stderr" in m
print("metrics ok:", {k: round(v, 4) for k, v in m.items() if k.startswith("bodyfitted.")})
PY
expect2 "$out/runs/nothing" "$mpapic" compare --ref "$out/runs/openfoam" --test "$out/runs/nothing" --out "$out/c2" --case "$src/cases/vortex_sheet_2d.toml"
expect2 "$out/nothing.toml" "$mpapic" compare --ref "$out/runs/openfoam" --test "$out/runs/bodyfitted" --out "$out/c2" --case "$out/nothing.toml"
# A corrupt field file of the last time (compare reads the case's time folders as they are).
echo "garbage" > "$out/runs/bodyfitted/0.3/U"
expect2 "$out/runs/bodyfitted/0.3" "$mpapic" compare --ref "$out/runs/openfoam" --test "$out/runs/bodyfitted" --out "$out/c2" \
  --case "$src/cases/vortex_sheet_2d.toml" "${S[@]}"
echo "ok: compare_cli"
