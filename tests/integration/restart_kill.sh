#!/usr/bin/env bash
# Checkpoint and restart of `mpapic run`, with real signals:
# 1. a run killed with kill -9 after a checkpoint (and after frames and CSV rows written
#    past it) and restarted with --restart ends with every frame, fields.pvd, probes.csv
#    and forces.csv byte-identical to the uninterrupted run (same case, same seed, same
#    threads): the state the checkpoint restores is the whole state, and the cut-back
#    leaves no duplicated or missing row or frame;
# 2. SIGTERM: checkpoint written, run.json "interrupted", exit 4; the restart is identical too;
# 3. --restart without a checkpoint, or with other --set values than the checkpoint's: exit 2.
# The case: channel_2d (inflow reseeding draws from the RNG, an obstacle writes forces.csv)
# at 220 x 41 with the micropolar exchange on and advection-reflection splitting.
# Usage: restart_kill.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1
src=$2
dir=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
export OMP_NUM_THREADS=2
case_file="$src/cases/channel_2d.toml"
args=(--set "domain.cells=[220,41]" --set time.end=0.3 --set time.output_interval=0.02
      --set time.checkpoint_interval=0.1 --set micropolar.nu_t=0.01 --set apic.splitting=reflection --quiet)

wait_for() {  # wait_for FILE SECONDS: until FILE exists (or the run ended)
  local waited=0
  while [ ! -e "$1" ]; do
    kill -0 "$pid" 2>/dev/null || return 1
    sleep 0.02
    waited=$((waited + 1))
    [ $waited -lt $(( $2 * 50 )) ] || return 1
  done
}
same_run() {  # same_run A B: every file the run writes, byte for byte (run.json aside: times differ)
  local a=$1 b=$2 f
  [ "$(cd "$a" && ls fields_*.vti | tr '\n' ' ')" = "$(cd "$b" && ls fields_*.vti | tr '\n' ' ')" ] \
    || fail "$b holds other frames than $a: $(cd "$b" && ls fields_*.vti | tr '\n' ' ')"
  for f in $(cd "$a" && ls fields_*.vti) fields.pvd probes.csv forces.csv; do
    cmp -s "$a/$f" "$b/$f" || fail "$b/$f differs from the uninterrupted run's ($(cmp "$a/$f" "$b/$f" 2>&1 | head -1))"
  done
  grep -q '\.tmp$' <<<"$(ls -a "$b")" && fail "temporaries left in $b: $(ls -a "$b")"
  return 0
}

# The uninterrupted run.
"$mpapic" run "$case_file" --out "$dir/ref" "${args[@]}" || fail "reference run: exit $?"
/usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['status']=='completed', r['status']; assert len(r['frames'])==16, len(r['frames'])" "$dir/ref/run.json" \
  || fail "reference run.json"
[ -f "$dir/ref/checkpoint.h5" ] || fail "no checkpoint.h5 in the reference run (time.checkpoint_interval = 0.1)"

# 1. kill -9 after the first checkpoint (t >= 0.1, frame 5) once frame 7 is written after it.
"$mpapic" run "$case_file" --out "$dir/killed" "${args[@]}" &
pid=$!
wait_for "$dir/killed/checkpoint.h5" 300 || fail "no checkpoint before the run ended"
wait_for "$dir/killed/fields_00007.vti" 300 || fail "the run ended before frame 7"
kill -9 "$pid"
wait "$pid" 2>/dev/null
pid=
frames_at_kill=$(ls "$dir/killed"/fields_*.vti | wc -l)
grep -q '"status": "running"' "$dir/killed/run.json" || fail "killed run.json is not 'running' (the kill came too late?)"
"$mpapic" run "$case_file" --out "$dir/killed" "${args[@]}" --restart || fail "restart after kill -9: exit $?"
/usr/bin/python3 - "$dir/killed/run.json" "$frames_at_kill" <<'P' || fail "restarted run.json"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["status"] == "completed", r["status"]
assert len(r["frames"]) == 16, len(r["frames"])
assert [f["index"] for f in r["frames"]] == list(range(16)), [f["index"] for f in r["frames"]]
(restart,) = r["restarts"]
frames_at_checkpoint = round(restart["from_time"] // 0.02) + 1
# The kill came after frames were written past the checkpoint: the cut-back was exercised.
assert int(sys.argv[2]) > frames_at_checkpoint, (sys.argv[2], restart)
assert 0 < restart["from_step"] < r["steps"], (restart, r["steps"])
print("restarted from t = %.4f (step %d, %d frames; %s on disk at the kill)" % (restart["from_time"], restart["from_step"], frames_at_checkpoint, sys.argv[2]))
P
same_run "$dir/ref" "$dir/killed"

# 2. SIGTERM once frame 3 is written (before the first periodic checkpoint): exit 4.
"$mpapic" run "$case_file" --out "$dir/term" "${args[@]}" &
pid=$!
wait_for "$dir/term/fields_00003.vti" 300 || fail "the run ended before frame 3"
kill -TERM "$pid"
wait "$pid"
code=$?
pid=
[ $code -eq 4 ] || fail "SIGTERM: exit $code, expected 4"
grep -q '"status": "interrupted"' "$dir/term/run.json" || fail "SIGTERM: run.json not 'interrupted'"
[ -f "$dir/term/checkpoint.h5" ] || fail "SIGTERM: no checkpoint.h5"
"$mpapic" run "$case_file" --out "$dir/term" "${args[@]}" --restart || fail "restart after SIGTERM: exit $?"
same_run "$dir/ref" "$dir/term"

# 3. Refused restarts name the checkpoint and leave the run alone.
mkdir "$dir/empty"
"$mpapic" run "$case_file" --out "$dir/empty" "${args[@]}" --restart 2>"$dir/err1"; code=$?
[ $code -eq 2 ] && grep -q "checkpoint.h5: no checkpoint to restart from" "$dir/err1" || { cat "$dir/err1"; fail "no checkpoint: exit $code"; }
cp -r "$dir/term" "$dir/other"
"$mpapic" run "$case_file" --out "$dir/other" "${args[@]}" --set micropolar.nu_t=0.02 --restart 2>"$dir/err2"; code=$?
[ $code -eq 2 ] && grep -q "written by another case or other --set values" "$dir/err2" || { cat "$dir/err2"; fail "other --set: exit $code"; }
same_run "$dir/ref" "$dir/other"
echo "ok: kill -9 and SIGTERM restarts are byte-identical to the uninterrupted run"
