#!/usr/bin/env bash
# Integration test: `mpapic foam` refuses a bad case before OpenFOAM starts: exit status
# EXPECTED_RC, a message containing TEXT (the key), and no OpenFOAM case written.
# Usage: foam_refused.sh EXPECTED_RC TEXT MPAPIC CASEFILE OUT [args ...]
# FOAM_TEST_STARTED=1: a failure of the OpenFOAM run itself (it may have started).
set -uo pipefail
rc_expected=$1 text=$2 mpapic=$3 casefile=$4 out=$5
shift 5
rm -rf "$out"
# FOAM_TEST_PATH replaces PATH for mpapic alone (to test a machine without OpenFOAM).
if [ -n "${FOAM_TEST_PATH:-}" ]; then
  msg=$(/usr/bin/env PATH="$FOAM_TEST_PATH" "$mpapic" foam "$casefile" --out "$out" "$@" 2>&1)
else
  msg=$("$mpapic" foam "$casefile" --out "$out" "$@" 2>&1)
fi
rc=$?
echo "$msg"
[ "$rc" -eq "$rc_expected" ] || { echo "FAIL: exit status $rc, expected $rc_expected"; exit 1; }
grep -qF -- "$text" <<<"$msg" || { echo "FAIL: the message does not name '$text'"; exit 1; }
if [ "$rc_expected" -eq 2 ] && [ -e "$out/openfoam" ]; then echo "FAIL: $out/openfoam was written"; exit 1; fi
if [ -z "${FOAM_TEST_STARTED:-}" ] && [ -e "$out/openfoam/log.blockMesh" ]; then echo "FAIL: OpenFOAM was started"; exit 1; fi
echo "ok: refused"
