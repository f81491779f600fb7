#!/usr/bin/env bash
# channel_2d's lift noise floor (issue "fidelity"): APIC at the shipped D/20 (440 x 82,
# Chorin, control-volume force) and OpenFOAM on the case's body-fitted O-grid, nu_t = 0,
# t = 0..END, one after the other (the machine is shared); then mpapic forces (through
# scripts/force_summary.py, which draws them) of both over t = FROM..END: St, c_D, c_L and
# the c_L power spectral density above the third shedding harmonic (Kaiser-windowed
# periodogram of the raw c_L) with its ratio to the shedding peak, and the CPU seconds
# of each run (/usr/bin/time). Writes OUT/psd.md and OUT/forces.png (c_D, c_L and the c_L
# PSDs of both runs).
# Cost: APIC ~470 s CPU to t = 6, OpenFOAM ~80 s CPU per simulated second.
# Usage: bench/channel_lift_psd.sh OUT [--set k=v ...]   (extra sets go to APIC only)
#   D/40 with incremental-reflection, inside OpenFOAM's CPU time (solver/validation.md,
#     2026-12-22): END=5 FROM=3 bench/channel_lift_psd.sh OUT --set domain.cells=[880,164]
#     --set apic.splitting=reflection --set apic.predictor=incremental --set time.cfl=2.8
#   MPAPIC=build/apps/mpapic END=6 FROM=3
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: bench/channel_lift_psd.sh OUT [--set k=v ...]}
shift
MPAPIC=$(realpath "${MPAPIC:-build/apps/mpapic}")
END=${END:-6}
FROM=${FROM:-3}
CASE=cases/channel_2d.toml
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
common=(--set micropolar.nu_t=0 --set "time.end=$END")

if [ ! -f "$OUT/apic/forces.csv" ] || ! grep -q '"completed"' "$OUT/apic/run.json"; then
  echo "== APIC $(date -u +%H:%M:%S) $(uptime)"
  /usr/bin/time -v "$MPAPIC" run "$CASE" --out "$OUT/apic" --quiet "${common[@]}" "$@" 2> "$OUT/apic.time"
fi
if [ ! -f "$OUT/openfoam/forces.csv" ]; then
  echo "== OpenFOAM (body-fitted) $(date -u +%H:%M:%S) $(uptime)"
  /usr/bin/time -v "$MPAPIC" foam "$CASE" --out "$OUT" --quiet "${common[@]}" 2> "$OUT/openfoam.time"
fi
{
  echo "## APIC and OpenFOAM (t = $FROM..$END)"
  echo
  echo '```'
  # Both summaries (mpapic forces) and the figure.
  /usr/bin/python3 scripts/force_summary.py "apic=$OUT/apic/forces.csv" "openfoam=$OUT/openfoam/forces.csv" \
    --from "$FROM" --to "$END" --plot "$OUT/forces.png" --mpapic "$MPAPIC"
  # CPU of the whole run (user + system of the command and its children), issue
  # "fidelity"'s condition "in at most the time OpenFOAM takes for the same case".
  for r in apic openfoam; do
    if [ -f "$OUT/$r.time" ]; then
      awk -F': ' -v r="$r" -v e="$END" '/User time/ {u = $2} /System time/ {s = $2} /Elapsed/ {w = $2}
                 END {printf "%s CPU s (t = 0..%s) %.1f   (user %.1f + system %.1f; wall %s)\n", r, e, u + s, u, s, w}' "$OUT/$r.time"
    fi
  done
  echo '```'
} > "$OUT/psd.md"
cat "$OUT/psd.md"
