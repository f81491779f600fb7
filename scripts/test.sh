#!/usr/bin/env bash
# The README's test command: set up a fresh Debian machine, build, run every test; then
# with MPAPIC_SANITIZE=1 the sanitizer pass (scripts/sanitize.sh: ASan + UBSan unit tests,
# the bad-input corpus, the fuzz targets for a bounded time). It is off by default until it
# has run clean on the merged solver code (the implicit exchange, advection-reflection and
# the fused transfers were never run under the sanitizers).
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
