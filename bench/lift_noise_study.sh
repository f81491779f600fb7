#!/usr/bin/env bash
# Where channel_2d's lift noise floor comes from (issue "fidelity"): APIC at the shipped D/20
# (440 x 82, Chorin, control-volume force, nu_t = 0) to t = END, one variant at a time
# (the machine is shared), each changing one thing: particles per cell (sampling noise:
# PSD ~ 1/ppc?), the CFL (per-step jitter: PSD ~ 1/dt?), the kernel, the splitting.
# Finished variants (run.json "completed") are skipped. Then one table over t = FROM..END:
# steps, CPU s (/usr/bin/time user + sys), the median c_L PSD above 3.5 f_L (~10) to 100,
# the raw c_D std and the lag-1 autocorrelation of the raw c_L high-passed above 3.5 f_L
# (mpapic forces: white noise gives the band's own value, printed beside it,
# -0.02..-0.08; a period-2 odd-even mode -1; a differenced measurement noise -0.5; a noise
# correlated over several steps > 0), and the other force's PSD median and lag-1.
# Writes OUT/table.md (and OUT/VARIANT.forces.json, .other.json: mpapic forces --json of each force).
# Cost (t = 0..4, 1 thread): ~110 s CPU x ppc / 4 x 1 / cfl; reflection twice Chorin's;
# fine (880 x 164) ~8 times the base.
# Usage: bench/lift_noise_study.sh OUT [VARIANT ...]   (default: all, in the order below)
#   MPAPIC=build/apps/mpapic END=4 FROM=3 FORCE=cv|surface  TABLE_ONLY=1 (no runs)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: bench/lift_noise_study.sh OUT [VARIANT ...]}
shift
MPAPIC=$(realpath -m "${MPAPIC:-build/apps/mpapic}")
END=${END:-4}
FROM=${FROM:-3}
FORCE=${FORCE:-cv}
OTHER=$([ "$FORCE" = cv ] && echo surface || echo cv)
CASE=cases/channel_2d.toml
export OMP_NUM_THREADS=1
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

# name | --set overrides beyond nu_t = 0, time.end = END (empty: the shipped case)
VARIANTS=(
  "ppc9|apic.particles_per_cell=9"
  "cfl0.5|time.cfl=0.5"
  "ppc16|apic.particles_per_cell=16"
  "linear|apic.kernel=linear"
  "cfl0.25|time.cfl=0.25"
  "incremental|apic.predictor=incremental"
  "reflection|apic.splitting=reflection"
  "base|"
  "seed2|apic.seed=2"
  "out1|time.output_interval=1"
  "ppc16out1|apic.particles_per_cell=16 time.output_interval=1"
  "voxels|pressure.solids=voxels"
  "tol1e-12|pressure.tolerance=1e-12"
  "fine|domain.cells=[880,164]"
  "rk3|apic.advection=rk3"
  "cfl2|time.cfl=2"
  "maxdt|time.max_dt=0.002"
)
want=("$@")
selected() {
  [ ${#want[@]} -eq 0 ] && return 0
  local w
  for w in "${want[@]}"; do [ "$w" = "$1" ] && return 0; done
  return 1
}

if [ -z "${TABLE_ONLY:-}" ]; then
  for v in "${VARIANTS[@]}"; do
    name=${v%%|*}
    sets=${v#*|}
    selected "$name" || continue
    dir=$OUT/$name
    if [ -f "$dir/run.json" ] && grep -q '"completed"' "$dir/run.json"; then continue; fi
    args=(--set micropolar.nu_t=0 --set "time.end=$END")
    for s in $sets; do args+=(--set "$s"); done
    echo "== $name ($sets) $(date -u +%H:%M:%S) $(uptime)"
    /usr/bin/time -v "$MPAPIC" run "$CASE" --out "$dir" --quiet "${args[@]}" 2> "$OUT/$name.time"
    uptime > "$OUT/$name.load"
    echo "   done $(date -u +%H:%M:%S) $(cat "$OUT/$name.load")"
  done
fi

{
  echo "channel_2d, nu_t = 0, t = 0..$END, $FORCE force, c_L over t = $FROM..$END"
  echo
  echo "| variant | overrides | steps | CPU s | load at end | c_L PSD median 3.5 f_L..100 | raw c_D std | lag-1 autocorr (c_L > 3.5 f_L) | $OTHER force: PSD median, lag-1 |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for v in "${VARIANTS[@]}"; do
    name=${v%%|*}
    sets=${v#*|}
    dir=$OUT/$name
    { [ -f "$dir/run.json" ] && grep -q '"completed"' "$dir/run.json"; } || continue
    steps=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['steps'])" "$dir/run.json" 2>/dev/null || echo "?")
    cpu=$(awk -F': ' '/User time/{u=$2} /System time/{s=$2} END{if (u != "") printf "%.0f", u + s; else print "?"}' "$OUT/$name.time" 2>/dev/null || echo "?")
    load=$(sed -n 's/.*load average: \([0-9.]*\),.*/\1/p' "$OUT/$name.load" 2>/dev/null || true)
    # The numbers are mpapic forces' (compare/benchmarks.md "Forces"), of this force and the other.
    "$MPAPIC" forces "$dir/forces.csv" --from "$FROM" --to "$END" --force "$FORCE" --json > "$OUT/$name.forces.json"
    "$MPAPIC" forces "$dir/forces.csv" --from "$FROM" --to "$END" --force "$OTHER" --json > "$OUT/$name.other.json"
    cells=$(/usr/bin/python3 - "$OUT/$name.forces.json" "$OUT/$name.other.json" <<'PY'
import json, sys
s, o = (json.load(open(f)) for f in sys.argv[1:3])
floor = lambda j: "-" if j["lift_psd"]["floor"] is None else "%.3e" % j["lift_psd"]["floor"]["median"]
lag = lambda j: "-" if j["lag1_autocorrelation"] is None else "%.3f" % j["lag1_autocorrelation"]["value"]
white = "" if s["lag1_autocorrelation"] is None else " (white %.3f)" % s["lag1_autocorrelation"]["white"]
print("%s | %.4f | %s%s | %s, %s" % (floor(s), s["cd_std"], lag(s), white, floor(o), lag(o)))
PY
)
    echo "| $name | ${sets:-shipped} | $steps | $cpu | ${load:-} | $cells |"
  done
} > "$OUT/table.md"
cat "$OUT/table.md"
