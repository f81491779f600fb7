#!/usr/bin/env bash
# Resolution study of the default pair (issue "fidelity", item "the energy and enstrophy
# differences shrink when both solvers go to twice the resolution"): vortex_sheet_2d at
# nu_t = 0 (and NUT's other values), the case's physics unchanged (nu, layer thickness,
# disc, t = 0..4, reflection, CFL 1, OpenFOAM's max Courant 0.5), only domain.cells, one
# `mpapic pair` per grid into OUT/vs_<NY>. A grid whose pair already lives elsewhere (the
# shipped 256 x 128, e.g. runs/vortex_sheet_2d of scripts/run_default.sh) is given as
# NY=DIR and not rerun.
# Then two compares per grid:
#   compare       the pair's own (compare's defaults: wall band 3 cells, taper 8 cells,
#                 k_cut = Nyquist / 4, all in grid units, so they move with the grid);
#   compare_phys  the same lengths at every grid: wall band and taper of the 256 x 128
#                 default in case units (3 / 128 is not a whole number of cells at 64
#                 rows, so the band is 4 cells at 256 rows, 2 at 128, 8 at 512: 1/32),
#                 taper 1/16, k_cut 100.5 (the 256 x 128 default).
# Tables: bench/resolution_summary.py (OUT/resolution.md).
# One heavy job at a time (the pairs run one after the other; OpenFOAM with one rank).
# Usage: bench/vs_resolution.sh OUT [64 128=DIR 256 ...]   (rows; default 64 256)
#   MPAPIC=build/apps/mpapic NUT=0
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: bench/vs_resolution.sh OUT [NY[=DIR] ...]}
shift
LEVELS=${*:-64 256}
MPAPIC=$(realpath "${MPAPIC:-build/apps/mpapic}")
NUT=${NUT:-0}
CASE=cases/vortex_sheet_2d.toml
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

compares=() phys_all=()
for level in $LEVELS; do
  ny=${level%%=*}
  nx=$((2 * ny))
  if [ "$level" != "$ny" ]; then
    dir=${level#*=}
  else
    dir=$OUT/vs_$ny
    if [ ! -f "$dir/compare/metrics.json" ]; then
      echo "== $nx x $ny: pair (nu_t $NUT)  $(date -u +%H:%M:%S)  $(uptime)"
      "$MPAPIC" pair "$CASE" --set "domain.cells=[$nx,$ny]" --nu-t "$NUT" --quiet --out "$dir"
    fi
  fi
  # compare_phys: band 1/32 and taper 1/16 of the domain height's unit, k_cut 100.53.
  band=$((ny / 32)) taper=$((ny / 16))
  hkf=$(/usr/bin/python3 -c "print(32 / $ny)")
  phys=$OUT/vs_$ny/compare_phys
  if [ ! -f "$phys/metrics.json" ]; then
    tests=()
    for r in "$dir"/apic_nut*; do  # the runs that completed (a partial one would cut the times)
      grep -q '"status": *"completed"' "$r/run.json" 2>/dev/null && tests+=(--test "$r")
    done
    echo "== $nx x $ny: compare_phys (band $band, taper $taper, high_k_fraction $hkf)"
    mkdir -p "$OUT/vs_$ny"
    "$MPAPIC" compare --ref "$dir/openfoam" "${tests[@]}" --out "$phys" --case "$CASE" \
      --set "domain.cells=[$nx,$ny]" --set "compare.wall_band=$band" --set "compare.mask_taper=$taper" \
      --set "compare.high_k_fraction=$hkf" > "$OUT/vs_$ny/compare_phys.log" 2>&1
  fi
  compares+=("$dir/compare")
  phys_all+=("$phys")
done

{
  echo "# vortex_sheet_2d resolution study (nu_t = $NUT)"
  echo
  echo "## compare's defaults (grid units)"
  echo
  /usr/bin/python3 bench/resolution_summary.py "${compares[@]}"
  echo
  echo "## the same lengths at every grid (band 1/32, taper 1/16, k_cut 100.5)"
  echo
  /usr/bin/python3 bench/resolution_summary.py "${phys_all[@]}"
} > "$OUT/resolution.md"
cat "$OUT/resolution.md"
