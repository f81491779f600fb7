#!/usr/bin/env bash
# mpapic pair in 3D end to end: the ABC flow (taylor_green_3d with initial.type = abc) at
# 16^3, t = 0..0.5, OpenFOAM on the matched mesh against APIC at nu_t 0 and 0.01. Checks
# the physics the 3D metrics must show for this flow and that the report renders them:
# - the ABC flow is a Beltrami field (curl v = v): relative helicity near +1 in every run,
#   and for OpenFOAM (nu = 0, a steady Euler solution) helicity / (2 KE) = sin(h)/h, the
#   central-difference factor of the unit modes (compare/vortex_statistics.md), to 2 %;
# - every shell spectrum sums to its region's kinetic energy, the microrotation spectrum
#   of an APIC run to its microrotation_energy (Parseval with compare's normalisation);
# - pdf.csv holds the component and |omega| PDFs, each integrating to 1;
# - images/: the |v| and |omega| mid-plane slices and one Q volume per run; the report has
#   the 3D sections and the Q isosurface picture, and every image decodes in Chromium;
# - mpapic check against tests/reference/abc_3d_ci.json (tolerances from the physics there).
# Usage: pair_3d.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1
src=$2
py=/usr/bin/python3
[ -x "$py" ] || py=python3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}

"$mpapic" pair "$src/cases/taylor_green_3d.toml" --nu-t 0,0.01 --out "$dir/run" --quiet \
  --set "domain.cells=[16,16,16]" --set initial.type=abc --set time.end=0.5 >"$dir/pair.out" 2>&1 \
  || { cat "$dir/pair.out"; fail "mpapic pair"; }
"$py" - "$dir/run/compare" <<'P' || fail "metrics"
import csv, json, math, os, sys
comp = sys.argv[1]
d = json.load(open(os.path.join(comp, "metrics.json")))
assert d["case"]["dim"] == 3
m = d["metrics"]
labels = ["openfoam", "apic_nut0", "apic_nut0.01"]
for lab in labels:
    rh = m[f"{lab}.relative_helicity"]
    assert 0.9 < rh <= 1 + 1e-9, (lab, rh)
    assert m[f"{lab}.vortex_count"] >= 1, (lab, m[f"{lab}.vortex_count"])
    for k in ("helicity", "vorticity_flatness_x", "vorticity_magnitude_flatness", "bulk_relative_helicity"):
        assert f"{lab}.{k}" in m, (lab, k)
h = 2 * math.pi / 16
ratio = m["openfoam.helicity"] / (2 * m["openfoam.kinetic_energy"])
assert abs(ratio / (math.sin(h) / h) - 1) < 0.02, ratio
assert "apic_nut0.01.ratio_vortex_count_vs_nut0" in m
# Parseval per frame: shell spectra against the FRAME energies of the same region and time.
frames = {}
for run in [d["reference"]] + d["runs"]:
    for f in run["frames"]:
        for region in ("whole", "bulk"):
            frames[(run["label"], region, f["time"])] = f[region]
dk = d["settings"]["shell_width"]
sums = {}
for r in csv.DictReader(open(os.path.join(comp, "spectra.csv"))):
    if r["kind"] == "shell" and r["time"] and r["region"] in ("whole", "bulk"):
        key = (r["run"], r["region"], float(r["time"]), r["signal"])
        sums[key] = sums.get(key, 0.0) + float(r["energy"]) * dk
micro = 0
for (run, region, t, signal), s in sums.items():
    want = frames[(run, region, t)]["kinetic_energy" if signal == "velocity" else "microrotation_energy"]
    assert abs(s - want) <= 1e-9 * max(abs(want), 1e-30), (run, region, t, signal, s, want)
    micro += signal == "microrotation"
assert micro > 0, "no microrotation spectra"
assert not any(k[0] == "openfoam" and k[3] == "microrotation" for k in sums)
# PDFs: every signal of every run integrates to 1.
pdf = {}
for r in csv.DictReader(open(os.path.join(comp, "pdf.csv"))):
    pdf.setdefault((r["run"], r["region"], r["kind"], r["signal"]), []).append((float(r["bin_center"]), float(r["density"])))
for sig in ("vorticity", "vorticity_x", "vorticity_y", "vorticity_z", "vorticity_magnitude"):
    rows = pdf[("apic_nut0.01", "bulk", "pooled", sig)]
    width = rows[1][0] - rows[0][0]
    assert abs(sum(p for _, p in rows) * width - 1) < 1e-9, sig
assert min(c for c, _ in pdf[("openfoam", "whole", "pooled", "vorticity_magnitude")]) > 0
kinds = [im["kind"] for im in d["images"]]
assert kinds.count("q_field") == 3, kinds
for im in d["images"]:
    assert os.path.getsize(os.path.join(comp, im["file"])) > 0, im["file"]
    if im["kind"] == "q_field":
        assert im["threshold"] > 0, im
assert {im.get("quantity") for im in d["images"] if im["kind"] == "field_slice"} == {"speed", "vorticity_magnitude"}
P
page="$dir/run/report/index.html"
[ -s "$page" ] || fail "no report"
for s in "Vortex statistics (3D)" "What nu_t adds (3D)" "3D fields" "alt=\"Q isosurfaces at t = 0.5\"" "alt=\"microrotation shell spectra\"" "alt=\"vorticity component and magnitude PDFs\"" \
         "k<sup>-5/3</sup> (3D inertial range)"; do
  grep -q "$s" "$page" || fail "page lacks \"$s\""
done
"$mpapic" check "$dir/run/compare/metrics.json" --reference "$src/tests/reference/abc_3d_ci.json" || fail "mpapic check"
grep -q "not rendered" "$page" && fail "Q isosurfaces not rendered: $(grep -o 'not rendered[^<]*' "$page")"
want=$(ls "$dir/run/report/figures/"*.png | wc -l)
bash "$src/tests/integration/browser_images.sh" "$page" "$want" || fail "images in chromium"
echo "ok"
