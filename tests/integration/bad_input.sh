#!/usr/bin/env bash
# Bad input, full disks and odd folders as a new user meets them: each case states the
# exit status it must give (0 done, 1 a failed write naming the file, 2 bad input naming
# the key or file, 3 a blow-up naming the cause) and the text the message must hold.
# Nothing may crash (a signal, an uncaught exception, a sanitizer report).
# Usage: bad_input.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1
src=$2
dir=$(mktemp -d)
trap 'chmod -R u+w "$dir" 2>/dev/null; rm -rf "$dir"' EXIT
status=0
tg="$src/cases/taylor_green_2d.toml"
short=(--set "domain.cells=[8,8]" --set time.end=0.05 --set time.output_interval=0.025 --quiet)

crashed() { grep -Eq "AddressSanitizer|LeakSanitizer|runtime error:|terminate called|Segmentation|Aborted" "$1"; }
# expect CODE TEXT DESCRIPTION -- command...: exit CODE and TEXT (a grep -E pattern) in the output.
expect() {
  local want=$1 text=$2 what=$3; shift 4
  "$@" >"$dir/out" 2>&1
  local got=$?
  if [ "$got" -ne "$want" ] || { [ -n "$text" ] && ! grep -Eq -- "$text" "$dir/out"; } || crashed "$dir/out"; then
    echo "FAIL: $what: exit $got (expected $want), message must match: $text"; head -c 2000 "$dir/out"; echo; status=1
  else
    echo "ok: $what (exit $got)"
  fi
}

# --- the use-after-free in field_frame: 4 x 4 grids segfaulted -------------------------------
expect 0 "done" "taylor_green_2d at 4 x 4" -- "$mpapic" run "$tg" --out "$dir/tg4" --set "domain.cells=[4,4]" --set time.end=0.1
expect 0 "done" "cavity_2d at 4 x 4" -- "$mpapic" run "$src/cases/cavity_2d.toml" --out "$dir/cav4" --set "domain.cells=[4,4]" --set time.end=0.1 --set time.output_interval=0.05

# --- limits before allocation, integers before narrowing ------------------------------------
expect 2 "domain.cells.*need about .*(TB|GB)" "100000^2 cells refused by the memory estimate" -- \
  "$mpapic" case "$tg" --set "domain.cells=[100000,100000]"
expect 2 "domain.cells.*need about.*limits.memory_gb" "[limits] memory_gb" -- \
  "$mpapic" run "$tg" --out "$dir/lim" --set limits.memory_gb=0.01 --set "domain.cells=[512,512]"
expect 2 "pressure.max_iterations: expected an integer from 1 to 2147483647" "2^31 iterations not wrapped" -- \
  "$mpapic" case "$tg" --set pressure.max_iterations=2147483648
expect 2 "domain.cells" "1e20 cells" -- "$mpapic" case "$tg" --set "domain.cells=[1e20,1e20]"
expect 2 "apic.particles_per_cell" "9223372036854775807 particles" -- "$mpapic" case "$tg" --set apic.particles_per_cell=9223372036854775807

# --- dt floor: a wall velocity of 1e300 looped at t = 0 -----------------------------------
expect 3 "time step dt = .* below the floor" "lid of 1e300" -- "$mpapic" run "$src/cases/cavity_2d.toml" --out "$dir/lid" \
  --set "domain.cells=[8,8]" --set "domain.wall_velocity.y_max=[1e300,0]" --quiet
grep -q '"status": "blowup"' "$dir/lid/run.json" || { echo "FAIL: run.json of the dt blow-up"; status=1; }

expect 3 "time step dt = .* (below the floor|not finite)" "obstacle spinning at 1e300 rad/s" -- "$mpapic" run "$src/cases/vortex_sheet_2d.toml" \
  --out "$dir/spin" --set "domain.cells=[32,16]" --set obstacle.0.angular_velocity=1e300 --quiet

# --- --set and names ---------------------------------------------------------------------------
expect 2 "--set .nu_t=1: the key \".nu_t\" has an empty part" "--set .nu_t=1 names the key" -- "$mpapic" case "$tg" --set .nu_t=1
expect 2 "expected valid UTF-8" "invalid UTF-8 in case.name" -- "$mpapic" case "$tg" --set "$(printf 'case.name=\xff\xfe')"
expect 2 "probe\[0\].name: expected a non-empty name without commas" "probe name with a comma" -- \
  "$mpapic" case "$tg" --set 'probe.0.name="a,b"'
expect 2 "probe\[0\].name" "probe name with a newline" -- "$mpapic" case "$tg" --set 'probe.0.name="a\nb"'

# --- --out -----------------------------------------------------------------------------------------
touch "$dir/a_file"
expect 2 "a_file: the output directory \(--out\) is a file" "--out is a file" -- "$mpapic" run "$tg" --out "$dir/a_file" "${short[@]}"
expect 2 "cannot create the output directory" "--out under a file" -- "$mpapic" run "$tg" --out "$dir/a_file/sub" "${short[@]}"
mkdir -p "$dir/foreign" && echo keep >"$dir/foreign/notes.txt"
expect 2 "not from mpapic run" "--out holding other files is refused" -- "$mpapic" run "$tg" --out "$dir/foreign" "${short[@]}"
[ -f "$dir/foreign/notes.txt" ] || { echo "FAIL: a refused --out lost its files"; status=1; }
# A rerun clears the earlier run's files: a shorter rerun leaves no extra frames.
"$mpapic" run "$tg" --out "$dir/rerun" --set "domain.cells=[8,8]" --set time.end=0.1 --set time.output_interval=0.025 --quiet
expect 0 "" "rerun into an earlier run's --out" -- "$mpapic" run "$tg" --out "$dir/rerun" "${short[@]}"
n=$(ls "$dir/rerun" | grep -c '^fields_.*\.vti$')
[ "$n" -eq 3 ] || { echo "FAIL: rerun left $n frames (expected 3)"; ls "$dir/rerun"; status=1; }
grep -q '"status": "completed"' "$dir/rerun/run.json" || { echo "FAIL: rerun run.json"; status=1; }

# --- kill -9 mid-run: run.json says "running" and lists only frames that are complete --------
"$mpapic" run "$tg" --out "$dir/killed" --set "domain.cells=[32,32]" --set time.end=1000 --set time.output_interval=0.01 --quiet &
pid=$!
for _ in $(seq 1200); do
  python3 -c "import json,sys; sys.exit(0 if len(json.load(open(sys.argv[1]))['frames']) >= 3 else 1)" "$dir/killed/run.json" 2>/dev/null && break
  sleep 0.05
done
kill -9 $pid; wait $pid 2>/dev/null
python3 - "$dir/killed" <<'P' || status=1
import json, os, sys
d = sys.argv[1]
j = json.load(open(os.path.join(d, "run.json")))
assert j["status"] == "running", j["status"]
listed = [f["file"] for f in j["frames"]]
assert len(listed) >= 3, listed
for f in listed:  # complete: renamed into place whole (VTK XML ends with </VTKFile>)
    assert open(os.path.join(d, f), "rb").read().rstrip().endswith(b"</VTKFile>"), f
print(f"ok: kill -9 mid-run: run.json 'running', {len(listed)} complete frames listed")
P

# --- a full disk (a file-size limit): exit 1 naming the file, never 0; nothing truncated listed --
(
  trap '' XFSZ
  ulimit -f 40  # 40 kB: the first frames fit, later ones do not
  "$mpapic" run "$tg" --out "$dir/full" --set "domain.cells=[32,32]" --set time.end=0.5 --set time.output_interval=0.05 --quiet
) 2>&1 | cat >"$dir/out"
got=${PIPESTATUS[0]}
if [ "$got" -ne 1 ] || ! grep -Eq "full/(fields_[0-9]+\.vti|fields\.pvd|run\.json|probes\.csv|forces\.csv): " "$dir/out" || crashed "$dir/out"; then
  echo "FAIL: full disk: exit $got (expected 1 naming the file)"; cat "$dir/out"; status=1
else
  echo "ok: full disk (exit 1): $(grep error "$dir/out" | head -1)"
fi
# Every frame fields.pvd lists is complete (reads back), and no temporary is left.
if [ -f "$dir/full/fields.pvd" ]; then
  for f in $(grep -o 'file="[^"]*"' "$dir/full/fields.pvd" | sed 's/file="//;s/"//'); do
    [ -s "$dir/full/$f" ] || { echo "FAIL: fields.pvd lists $f, which is missing or empty"; status=1; }
  done
fi
grep -q '\.tmp$' <<<"$(ls -a "$dir/full")" && { echo "FAIL: temporaries left in --out"; status=1; }
python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$dir/full/run.json" || { echo "FAIL: run.json not JSON after a full disk"; status=1; }

# --- check's reference reader --------------------------------------------------------------------
cat >"$dir/metrics.json" <<'J'
{"schema": "mpapic.metrics", "schema_version": 2, "metrics": {"a": 1.0}}
J
echo '{"metrics": {"a": {"value": 1e400, "tolerance": "relative", "amount": 0.1}}}' >"$dir/ref_big.json"
expect 2 "ref_big.json: not valid JSON" "1e400 in the reference" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_big.json"
mkdir -p "$dir/ref_dir"
expect 2 "ref_dir: is a directory" "a directory as --reference" -- "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_dir"
echo '{"schema": 5, "schema_version": 2, "metrics": {"a": 1.0}}' >"$dir/metrics_schema5.json"
echo '{"metrics": {"a": {"value": 1.0, "tolerance": "relative", "amount": 0.1}}}' >"$dir/ref.json"
expect 2 "metrics_schema5.json" "\"schema\": 5 in metrics.json" -- "$mpapic" check "$dir/metrics_schema5.json" --reference "$dir/ref.json"
echo '{"schema": "mpapic.metrics", "schema_version": "1", "metrics": {"a": 1.0}}' >"$dir/metrics_v1s.json"
expect 2 "metrics_v1s.json" "\"schema_version\": \"1\" in metrics.json" -- "$mpapic" check "$dir/metrics_v1s.json" --reference "$dir/ref.json"
expect 2 "amount: expected a finite number" "--default-tolerance relative:inf" -- \
  "$mpapic" check "$dir/metrics.json" --reference "$dir/new_ref.json" --update --default-tolerance relative:inf
[ -e "$dir/new_ref.json" ] && { echo "FAIL: relative:inf wrote a reference"; status=1; }
# check --update into a full disk: exit 1 naming the file, the old reference kept.
cp "$dir/ref.json" "$dir/ref_keep.json"
# (Output through a pipe: the limit would stop the messages to a file too.)
( trap '' XFSZ; ulimit -f 0; "$mpapic" check "$dir/metrics.json" --reference "$dir/ref_keep.json" --update ) 2>&1 | cat >"$dir/out"
got=${PIPESTATUS[0]}
if [ "$got" -ne 1 ] || ! grep -q "ref_keep.json" "$dir/out" || grep -q "^wrote" "$dir/out" || ! cmp -s "$dir/ref.json" "$dir/ref_keep.json"; then
  echo "FAIL: check --update on a full disk: exit $got"; cat "$dir/out"; status=1
else
  echo "ok: check --update on a full disk (exit 1, old reference kept)"
fi

# --- .pvd / .vti --------------------------------------------------------------------------------------
run="$dir/rerun"
python3 - "$dir/deep.pvd" <<'P'
import sys
n = 200000
open(sys.argv[1], "w").write('<?xml version="1.0"?>\n' + "<a>" * n + "</a>" * n + "\n")
P
mkdir -p "$dir/deep" && cp "$dir/deep.pvd" "$dir/deep/fields.pvd" && cp "$run/run.json" "$dir/deep/"
expect 2 "fields.pvd: XML nested more than 32" "a .pvd nested 200,000 deep" -- "$mpapic" compare --ref "$run" --test "$dir/deep" --out "$dir/cmp_deep"
mkdir -p "$dir/inf" && cp "$run"/*.vti "$run/run.json" "$dir/inf/" && sed 's/timestep="[^"]*"/timestep="inf"/' "$run/fields.pvd" >"$dir/inf/fields.pvd"
expect 2 "fields.pvd: DataSet 0: timestep: expected a finite number" "timestep=\"inf\" refused, not dropped" -- \
  "$mpapic" compare --ref "$run" --test "$dir/inf" --out "$dir/cmp_inf"

# --- OpenFOAM paths ------------------------------------------------------------------------------------
expect 2 "OpenFOAM cannot run in this path \(it contains a space\)" "foam --out with a space" -- \
  "$mpapic" foam "$tg" --out "$dir/with space" --no-run --quiet
[ -e "$dir/with space" ] && { echo "FAIL: foam wrote into a path it refused"; status=1; }
expect 2 "OpenFOAM cannot run in this path \(it contains the character '\)" "pair --out with a quote" -- \
  "$mpapic" pair "$tg" --out "$dir/it's" --nu-t 0 --quiet
[ -e "$dir/it's" ] && { echo "FAIL: pair wrote into a path it refused"; status=1; }

# Two pair batches into one --out overwrote each other's logs and pair.json: the second is refused.
mkdir -p "$dir/pair_busy"
flock "$dir/pair_busy/.mpapic_pair.lock" sleep 30 &
holder=$!
sleep 0.5
expect 2 "another mpapic pair is running" "a second pair into a busy --out" -- "$mpapic" pair "$tg" --out "$dir/pair_busy" --nu-t 0 --quiet
kill $holder 2>/dev/null; wait $holder 2>/dev/null

exit $status
