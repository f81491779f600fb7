#!/usr/bin/env bash
# The README's first command: set up a fresh Debian machine, build, run the default paired
# case (vortex_sheet_2d against OpenFOAM at nu_t = 0, 0.01, 0.02) and say where the report is.
# The case is the shipped showcase cases/vortex_sheet_2d.toml at its own resolution
# (256 x 128): measured 4 min 40 s for the pair on 2 cores (OpenFOAM 2 min 40 s, each APIC
# run ~40 s). A second run reuses the OpenFOAM reference if nothing changed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
cmake --preset release
cmake --build --preset release -j"$(nproc)" --target mpapic
out=runs/vortex_sheet_2d
status=0
./build/apps/mpapic pair cases/vortex_sheet_2d.toml --nu-t 0,0.01,0.02 --out "$out" || status=$?
report="$PWD/$out/report/index.html"
if [ -f "$report" ]; then
  echo
  echo "Report: $report"
  echo "  (open it in a browser: file://$report)"
fi
[ $status -eq 0 ] || echo "mpapic pair exited with $status: see $out/pair.json and $out/logs/"
exit $status
