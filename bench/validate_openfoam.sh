#!/usr/bin/env bash
# Validates the OpenFOAM reference that `mpapic foam` generates against published numbers
# (not in CI: it takes minutes on 2 cores):
#  1. channel_2d, bodyfitted O-grid, to t = 8: Schaefer & Turek 1996, benchmark 2D-2:
#     St in [0.295, 0.305], c_D max in [3.22, 3.24], c_L max in [0.99, 1.01], each allowed
#     1 % outside. St = f D / U_mean (U_mean = 1, D = 0.1), f the dominant frequency of
#     c_L over the last periodic part (t >= 5).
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
  python3 - "$run/openfoam" <<'PY' || status=1
import csv, json, math, sys
d = sys.argv[1]
rows = list(csv.DictReader(l for l in open(d + "/forces.csv") if not l.startswith("#")))
run = json.load(open(d + "/foam_run.json"))
t = [float(r["time"]) for r in rows]; cd = [float(r["cylinder_cd"]) for r in rows]; cl = [float(r["cylinder_cl"]) for r in rows]
last = [i for i in range(len(t)) if t[i] >= 5.0]   # the wake is periodic well before t = 5
tt = [t[i] for i in last]; ll = [cl[i] for i in last]
# Dominant frequency of c_L: uniform resampling, Hann window, the Fourier sum maximised
# over f (a coarse scan, then golden-section refinement; plain Python, no numpy).
n = 2048
tu = [tt[0] + (tt[-1] - tt[0]) * k / (n - 1) for k in range(n)]
lu, j = [], 0
for x in tu:
    while j < len(tt) - 2 and tt[j + 1] < x: j += 1
    w = (x - tt[j]) / (tt[j + 1] - tt[j]); lu.append(ll[j] + w * (ll[j + 1] - ll[j]))
mean = sum(lu) / n
lu = [(v - mean) * 0.5 * (1 - math.cos(2 * math.pi * k / (n - 1))) for k, v in enumerate(lu)]
def power(f):
    c = sum(v * math.cos(2 * math.pi * f * x) for v, x in zip(lu, tu)); s = sum(v * math.sin(2 * math.pi * f * x) for v, x in zip(lu, tu))
    return c * c + s * s
grid = [0.5 + 0.02 * k for k in range(400)]
f0 = max(grid, key=power)
a, b = f0 - 0.02, f0 + 0.02
g = (math.sqrt(5) - 1) / 2
for _ in range(40):
    x1, x2 = b - g * (b - a), a + g * (b - a)
    if power(x1) > power(x2): b = x2
    else: a = x1
f = 0.5 * (a + b)
St = f * 0.1 / 1.0
# Cross-check: mean period between upward crossings of the mean lift.
ml = sum(ll) / len(ll)
ups = [tt[i] + (tt[i + 1] - tt[i]) * (ml - ll[i]) / (ll[i + 1] - ll[i]) for i in range(len(ll) - 1) if ll[i] < ml <= ll[i + 1]]
period = (ups[-1] - ups[0]) / (len(ups) - 1) if len(ups) > 2 else float("nan")
cdl = [cd[i] for i in last]
checks = {"St": (St, 0.295, 0.305), "cd_max": (max(cdl), 3.22, 3.24), "cl_max": (max(ll), 0.99, 1.01)}
ok = True
for name, (v, lo, hi) in checks.items():
    inside = lo * 0.99 <= v <= hi * 1.01
    ok &= inside
    print(f"  {name:7s} = {v:.4f}   published [{lo}, {hi}] (+-1 %: {'pass' if inside else 'FAIL'})")
print(f"  St from the mean period between lift upcrossings ({len(ups) - 1} periods): {0.1 / period:.4f}")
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
