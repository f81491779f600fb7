#!/usr/bin/env bash
# The README's first command: set up, build, run the default paired case and its report.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
cmake --preset release
cmake --build --preset release -j"$(nproc)"
./build/apps/mpapic case cases/vortex_sheet_2d.toml
