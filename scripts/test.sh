#!/usr/bin/env bash
# The README's test command: set up a fresh Debian machine, build, run every test (a test
# that did not run fails the command: scripts/ctest_all_ran.py); then
# with MPAPIC_SANITIZE=1 (CI sets it: .ci/run) the sanitizer pass, scripts/sanitize.sh:
# an ASan + UBSan build running the seven unit-test executables, every shipped case for two
# frames, the bad-input corpus, a sample of the bad-case generator and the fuzz targets for
# a bounded time. Not the whole CTest suite under the sanitizers: its OpenFOAM pairs and
# integration runs would take the CI budget several times over (README, below the commands).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
cmake --preset release
cmake --build --preset release -j"$(nproc)"
# CTest counts a skipped test as passed; here it fails the run (scripts/ctest_all_ran.py):
# every dependency a test needs (OpenFOAM, Slurm, Chromium) is installed above.
junit="$PWD/build/ctest_junit.xml"
rm -f "$junit"
code=0
ctest --preset release -j"$(nproc)" --output-junit "$junit" || code=$?
/usr/bin/python3 scripts/ctest_all_ran.py "$junit" || code=1
[ "$code" -eq 0 ] || exit "$code"
if [ "${MPAPIC_SANITIZE:-0}" != 0 ]; then
  bash scripts/sanitize.sh
fi
