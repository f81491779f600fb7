#!/usr/bin/env bash
# The README's test command: set up a fresh Debian machine, build, run every test; then
# with MPAPIC_SANITIZE=1 (CI sets it: .ci/run) the sanitizer pass, scripts/sanitize.sh:
# an ASan + UBSan build running the six unit-test executables, every shipped case for two
# frames, the bad-input corpus, a sample of the bad-case generator and the fuzz targets for
# a bounded time. Not the whole CTest suite under the sanitizers: its OpenFOAM pairs and
# integration runs would take the CI budget several times over (README, below the commands).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
cmake --preset release
cmake --build --preset release -j"$(nproc)"
ctest --preset release -j"$(nproc)"
if [ "${MPAPIC_SANITIZE:-0}" != 0 ]; then
  bash scripts/sanitize.sh
fi
