#!/usr/bin/env bash
# Where APIC's extra dissipation and its high-k floor come from (issue "fidelity"): short
# runs (t = 0..1 unless END is set) of the vortex sheet (with and without its disc) and of
# the wall-free double shear layer, varying one thing at a time: particles per cell, kernel,
# CFL, splitting, resolution. Every run's energy change per phase (run.json's budget,
# divided by the initial energy) and its high-k energy (compare's shell spectrum, and a
# Hann window in the bulk away from walls and disc) against an OpenFOAM reference on the
# same grid. Writes OUT/study.md (one table per group) and OUT/study.csv.
# One simulation at a time (the machine is shared). Minutes to an hour, by GROUPS.
# Usage: bench/fidelity_study.sh [OUT] [GROUPS...]
#   GROUPS: vs256 nodisc vs128 vs512 dsl128 dsl256 (default: all; vs512 and dsl256 take
#   the longest, OpenFOAM most of it)
#   MPAPIC=build/apps/mpapic END=1
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-build/fidelity_study}
shift || true
GROUPS_WANTED=${*:-vs256 nodisc vs128 dsl128 dsl256 vs512}
MPAPIC=${MPAPIC:-build/apps/mpapic}
END=${END:-1}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}  # one thread a run: the machine is shared
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

# The vortex sheet without its disc: the same file with the [[obstacle]] table left out.
python3 - cases/vortex_sheet_2d.toml "$OUT/vortex_sheet_2d_nodisc.toml" <<'PY'
import sys
out, skip = [], False
for line in open(sys.argv[1]):
    s = line.strip()
    if s.startswith("["):
        skip = s == "[[obstacle]]"
    if s.startswith("name = \"vortex_sheet_2d\""):
        line = "name = \"vortex_sheet_2d_nodisc\"\n"
    if not skip:
        out.append(line)
open(sys.argv[2], "w").write("".join(out))
PY

# group NAME CASE "COMMON SETS" LABEL:"SETS" ...: one OpenFOAM reference (reused when its
# folder exists), one APIC run per label, one compare of them all.
group() {
  local name=$1 case=$2 common=$3
  shift 3
  # Plain APIC (the solver alone) with Chorin's splitting unless a run sets it.
  local dir="$OUT/$name" sets=(--set micropolar.nu_t=0 --set apic.splitting=chorin) s
  for s in $common; do sets+=(--set "$s"); done
  mkdir -p "$dir"
  if [ ! -f "$dir/openfoam/foam_run.json" ]; then
    echo "== $name: OpenFOAM"
    "$MPAPIC" foam "$case" --out "$dir" --quiet "${sets[@]}" --set "time.end=$END" > "$dir/foam.log" 2>&1
  fi
  local tests=() spec label extra
  for spec in "$@"; do
    label=${spec%%:*}
    extra=()
    for s in ${spec#*:}; do extra+=(--set "$s"); done
    tests+=(--test "$dir/$label")
    if [ ! -f "$dir/$label/run.json" ]; then
      echo "== $name: $label (${spec#*:})"
      rm -rf "$dir/$label"
      "$MPAPIC" run "$case" --out "$dir/$label" --quiet "${sets[@]}" --set "time.end=$END" "${extra[@]}" \
        > "$dir/$label.log" 2>&1 || echo "   $label failed (see $dir/$label.log)"
    fi
  done
  "$MPAPIC" compare --ref "$dir/openfoam" "${tests[@]}" --out "$dir/compare" \
    --case "$case" "${sets[@]}" --set "time.end=$END" --set "compare.average_from=0" \
    --set "compare.window=$WINDOW" > "$dir/compare.log" 2>&1
}

VS=cases/vortex_sheet_2d.toml
NODISC=$OUT/vortex_sheet_2d_nodisc.toml
DSL=cases/double_shear_layer_2d.toml
# Bulk window of the vortex sheet: left of the disc, clear of the walls by 0.35.
WINDOW="[0.15,0.85,0.35,0.65]"
# Groups share one OpenFOAM reference each (the runs differ only in [apic] and time.cfl,
# which OpenFOAM does not read: its CFL is [openfoam] max_courant).
for g in $GROUPS_WANTED; do
  case $g in
    vs256) group vs256 $VS "" \
             ppc4:"apic.particles_per_cell=4" ppc9:"apic.particles_per_cell=9" ppc16:"apic.particles_per_cell=16" \
             linear:"apic.kernel=linear" cfl0.5:"time.cfl=0.5" cfl0.25:"time.cfl=0.25" \
             reflection:"apic.splitting=reflection" reflection_cfl0.5:"apic.splitting=reflection time.cfl=0.5" ;;
    nodisc) group nodisc256 $NODISC "" ppc4:"apic.particles_per_cell=4" ppc16:"apic.particles_per_cell=16" \
              cfl0.5:"time.cfl=0.5" reflection:"apic.splitting=reflection" ;;
    vs128) group vs128 $VS "domain.cells=[128,64]" chorin:"apic.splitting=chorin" reflection:"apic.splitting=reflection" ;;
    vs512) group vs512 $VS "domain.cells=[512,256]" chorin:"apic.splitting=chorin" reflection:"apic.splitting=reflection" ;;
    dsl128) WINDOW="[0.1,0.9,0.1,0.9]" group dsl128 $DSL "" chorin:"apic.splitting=chorin" cfl0.5:"time.cfl=0.5" \
              ppc16:"apic.particles_per_cell=16" linear:"apic.kernel=linear" reflection:"apic.splitting=reflection" ;;
    dsl256) WINDOW="[0.1,0.9,0.1,0.9]" group dsl256 $DSL "domain.cells=[256,256]" chorin:"apic.splitting=chorin" \
              reflection:"apic.splitting=reflection" ;;
    *) echo "unknown group $g" >&2; exit 2 ;;
  esac
done

python3 bench/fidelity_summary.py "$OUT" > "$OUT/study.md"
cat "$OUT/study.md"
