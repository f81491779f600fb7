#!/usr/bin/env bash
# Validates the OpenFOAM reference that `mpapic foam` generates against published numbers
# (not in CI: it takes minutes on 2 cores):
#  1. channel_2d, bodyfitted O-grid, to t = 8: Schaefer & Turek 1996, benchmark 2D-2:
#     St in [0.295, 0.305], c_D max in [3.22, 3.24], c_L max in [0.99, 1.01], each allowed
#     1 % outside. St = f D / U_mean (U_mean = 1, D = 0.1 from forces.csv's head), f the
#     peak of c_L's PSD over the last periodic part (t >= 5): `mpapic forces`.
#  2. cavity_2d (Re 100, matched 128 x 128 mesh) to steady state: u on the vertical
#     centreline against Ghia, Ghia & Shin 1982 (tests/reference/ghia1982_re100_u.csv).
# Usage: bench/validate_openfoam.sh [OUT] [NP...]   (default OUT=build/validate, NP="1 2";
#        SKIP_CAVITY=1 runs the channel only)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-build/validate}
shift || true
NPS=${*:-1 2}
MPAPIC=${MPAPIC:-build/apps/mpapic}
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
mkdir -p "$OUT"
status=0

for np in $NPS; do
  run="$OUT/channel_2d_np$np"
  echo "== channel_2d bodyfitted, np = $np -> $run"
  "$MPAPIC" foam cases/channel_2d.toml --out "$run" --mesh bodyfitted --np "$np" --quiet
  # The statistics are mpapic forces' (compare/benchmarks.md "Forces"); the wake is periodic
  # well before t = 5.
  "$MPAPIC" forces "$run/openfoam/forces.csv" --from 5 --json > "$run/forces_summary.json"
  /usr/bin/python3 - "$run/openfoam" "$run/forces_summary.json" <<'PY' || status=1
import json, sys
run, s = json.load(open(sys.argv[1] + "/foam_run.json")), json.load(open(sys.argv[2]))
num = lambda v: "-" if v is None else f"{v:.4f}"
# St: the Hann PSD's peak (what compare gates); c_D, c_L max raw (OpenFOAM's forces carry no noise).
checks = {"St": (s["strouhal"], 0.295, 0.305), "cd_max": (s["cd_max"], 3.22, 3.24), "cl_max": (s["cl_max"], 0.99, 1.01)}
ok = True
for name, (v, lo, hi) in checks.items():
    inside = v is not None and lo * 0.99 <= v <= hi * 1.01
    ok &= inside
    print(f"  {name:7s} = {num(v)}   published [{lo}, {hi}] (+-1 %: {'pass' if inside else 'FAIL'})")
print(f"  St from the mean period between lift upcrossings ({s['crossing_periods']} periods): {num(s['crossing_strouhal'])}")
floor = s["lift_psd"]["floor"]
if floor:
    print(f"  c_L PSD floor above 3.5 f_L: {floor['median']:.3e}, {floor['ratio']:.2e} of the shedding peak")
print(f"  scale: U = {s['reference_velocity']} ({s['reference_source']}), L = {s['reference_length']}")
print(f"  mesh: {run['cells']} cells, np = {run['np']}, wall time: " +
      ", ".join(f"{k} {v:.1f} s" for k, v in run["wall_seconds"].items()))
sys.exit(0 if ok else 1)
PY
done

if [ "${SKIP_CAVITY:-0}" = 1 ]; then exit $status; fi
run="$OUT/cavity_2d"
echo "== cavity_2d matched 128 x 128 (Re 100) -> $run"
# Probes at Ghia's interior centreline points (x = 0.5): probes.csv holds u there.
probes=$(python3 - <<'PY'
import csv
pts = [r for r in csv.reader(l for l in open("tests/reference/ghia1982_re100_u.csv") if not l.startswith("#"))][1:]
ys = [float(y) for y, u in pts if 0.0 < float(y) < 1.0]
print("probe=[" + ",".join('{name="g%d",position=[0.5,%s]}' % (i, y) for i, y in enumerate(ys)) + "]")
PY
)
"$MPAPIC" foam cases/cavity_2d.toml --out "$run" --set "$probes" --quiet
python3 - "$run/openfoam" <<'PY' || status=1
import csv, json, sys
d = sys.argv[1]
ref = [r for r in csv.reader(l for l in open("tests/reference/ghia1982_re100_u.csv") if not l.startswith("#"))][1:]
ref = [(float(y), float(u)) for y, u in ref if 0.0 < float(y) < 1.0]
rows = list(csv.DictReader(open(d + "/probes.csv")))
last, prev = rows[-1], rows[len(rows) * 3 // 4]
worst = 0.0
print("       y    Ghia u   OpenFOAM u   diff")
for i, (y, u) in enumerate(ref):
    v = float(last[f"g{i}_ux"])
    worst = max(worst, abs(v - u))
    print(f"  {y:6.4f}  {u:8.5f}  {v:10.5f}  {v - u:+.5f}")
drift = max(abs(float(last[f"g{i}_ux"]) - float(prev[f"g{i}_ux"])) for i in range(len(ref)))
run = json.load(open(d + "/foam_run.json"))
print(f"  max |u - u_Ghia| = {worst:.4f} (pass below 0.01); change over the last quarter of the run {drift:.2e}")
print(f"  mesh: {run['cells']} cells, wall time: " + ", ".join(f"{k} {v:.1f} s" for k, v in run["wall_seconds"].items()))
sys.exit(0 if worst < 0.01 else 1)
PY
exit $status
