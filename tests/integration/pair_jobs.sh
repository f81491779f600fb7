#!/usr/bin/env bash
# mpapic pair's local executor:
# 1. --jobs 2: four APIC runs (stand-ins that each take 1 s) run two at a time, never
#    more, with OMP_NUM_THREADS halved; --jobs 1 runs them one after another and leaves
#    OMP_NUM_THREADS as it was;
# 2. a real (tiny) pair whose mpapic binary is deleted after it started (a relink during a
#    pair): the children still start, from the same build (/proc/self/exe), and every
#    step ends ok.
# Usage: pair_jobs.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1
src=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
case_file="$src/cases/vortex_sheet_2d.toml"

cat >"$dir/timed_children.sh" <<'F'
#!/usr/bin/env bash
# Each `run` records when it starts and ends and the threads it was given.
if [ "$1" = run ]; then
  echo "$(date +%s.%N) +1 ${OMP_NUM_THREADS:-unset}" >>"$FAKE_TIMES"
  sleep 1
  echo "$(date +%s.%N) -1" >>"$FAKE_TIMES"
fi
exec "$FAKE_SRC/tests/integration/pair/fake_children.sh" "$@"
F
chmod +x "$dir/timed_children.sh"
export FAKE_REAL_MPAPIC=$mpapic FAKE_SRC=$src FAKE_CALLS="$dir/calls" FAKE_FAIL_NUT=none

concurrency() {  # the most runs that were running at once
  sort -n "$1" | awk '{ n += $2; if (n > m) m = n } END { print m }'
}
for jobs in 2 1; do
  export FAKE_TIMES="$dir/times$jobs"
  : >"$FAKE_TIMES"
  OMP_NUM_THREADS=2 MPAPIC_CHILD_EXECUTABLE="$dir/timed_children.sh" \
    "$mpapic" pair "$case_file" --nu-t 0,0.01,0.02,0.03 --jobs $jobs --out "$dir/run$jobs" >"$dir/out$jobs" 2>&1 \
    || { cat "$dir/out$jobs"; fail "--jobs $jobs: exit $?"; }
  [ "$(grep -c '+1' "$FAKE_TIMES")" -eq 4 ] || fail "--jobs $jobs: $(grep -c '+1' "$FAKE_TIMES") runs, expected 4"
  c=$(concurrency "$FAKE_TIMES")
  [ "$c" -eq "$jobs" ] || { cat "$FAKE_TIMES"; fail "--jobs $jobs: $c runs at once"; }
  threads=$(awk '$2 == "+1" { print $3 }' "$FAKE_TIMES" | sort -u | tr '\n' ' ')
  expected=$([ "$jobs" -eq 2 ] && echo "1 " || echo "2 ")
  [ "$threads" = "$expected" ] || fail "--jobs $jobs: OMP_NUM_THREADS $threads, expected $expected"
  /usr/bin/python3 -c "
import json, sys
p = json.load(open(sys.argv[1]))
st = {s['name']: s['status'] for s in p['steps']}
assert all(v == 'ok' for v in st.values()) and len(st) == 7, st
assert p['failed'] == [], p['failed']" "$dir/run$jobs/pair.json" || fail "--jobs $jobs: pair.json"
  echo "ok: --jobs $jobs: $c at once, OMP_NUM_THREADS $threads"
done

# 2. The binary goes away while the pair runs.
mkdir -p "$dir/bin"
cp "$mpapic" "$dir/bin/mpapic"
small=(--set "domain.cells=[32,16]" --set time.end=0.02 --set time.output_interval=0.01 --nu-t 0,0.01 --no-report)
"$dir/bin/mpapic" pair "$case_file" "${small[@]}" --out "$dir/relinked" >"$dir/out_relinked" 2>&1 &
pid=$!
for _ in $(seq 1 500); do grep -q "openfoam\] .* start" "$dir/out_relinked" 2>/dev/null && break; sleep 0.02; done
rm "$dir/bin/mpapic"
wait $pid
code=$?
cat "$dir/out_relinked" | grep -v "^\[pair [0-9]/[0-9] [a-z_0-9.]*\] [0-9:]* [^s]" | head -20
[ $code -eq 0 ] || { tail -30 "$dir/out_relinked"; fail "pair with its binary deleted: exit $code"; }
grep -q "apic_nut0.01\] .* done" "$dir/out_relinked" || fail "the APIC run after the deletion did not run"
echo "ok: a pair whose binary was deleted mid-batch ran every step with the build it started with"
