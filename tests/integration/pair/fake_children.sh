#!/usr/bin/env bash
# Stands in for the sub-steps of mpapic pair (MPAPIC_CHILD_EXECUTABLE) in pair_batch.sh:
# foam/run/compare/report write minimal outputs, the run with nu_t = $FAKE_FAIL_NUT blows
# up (exit 3). The real report on a real pair is tested by report_browser.sh (the old
# synthetic compare fixture went with the metrics schema 2). Every call is appended to
# $FAKE_CALLS so the test can see what pair asked for.
set -uo pipefail
echo "$*" >>"$FAKE_CALLS"
cmd=$1; shift
out=""; args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  [ "${args[$i]}" = "--out" ] && out=${args[$((i + 1))]}
done
case "$cmd" in
  foam)
    mkdir -p "$out/openfoam/VTK"
    for t in 0.1 0.2 0.3; do echo "Time = $t"; done
    echo '{"status": "ok"}' >"$out/openfoam/foam_run.json"
    ;;
  run)
    if [[ " $* " == *" micropolar.nu_t=$FAKE_FAIL_NUT "* ]]; then
      printf 't = 0.10 step 10\rt = 0.20 step 20\r'
      echo "error: blow-up: CFL 7.3 > 5 at t = 0.21" >&2
      exit 3
    fi
    mkdir -p "$out"
    printf 't = 0.10 step 10\rt = 0.20 step 20\n'
    echo '{}' >"$out/run.json"
    ;;
  compare)
    mkdir -p "$out" && echo '{}' >"$out/metrics.json"
    echo "compared"
    ;;
  report)
    mkdir -p "$1/report" && echo "<html>fake report of $1</html>" >"$1/report/index.html"
    ;;
  *)
    exec "$FAKE_REAL_MPAPIC" "$cmd" "$@"
    ;;
esac
