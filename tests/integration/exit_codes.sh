#!/usr/bin/env bash
# Exit statuses of data_formats/exit_code.hpp where a command meets them:
# - a Slurm client that fails after an earlier job was queued is a failed external tool
#   (exit 1, naming sbatch), not bad input (it was exit 2);
# - an old apic.splitting name still runs the case (exit 0) with a note naming the line,
#   and beside apic.predictor it is bad input (exit 2) naming the key.
# Usage: exit_codes.sh MPAPIC SOURCE_DIR
set -u
mpapic=$1
src=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# A fake Slurm: the first sbatch queues job 101, the second is refused.
mkdir -p "$dir/bin"
cat > "$dir/bin/sbatch" <<'SH'
#!/bin/sh
n=$(cat "$FAKE_SLURM/count" 2>/dev/null || echo 0); n=$((n + 1)); echo $n > "$FAKE_SLURM/count"
[ "$n" -eq 1 ] && { echo 101; exit 0; }
echo "sbatch: error: Batch job submission failed: Invalid partition name specified" >&2; exit 1
SH
printf '#!/bin/sh\nexit 0\n' > "$dir/bin/squeue"
chmod +x "$dir/bin/sbatch" "$dir/bin/squeue"
FAKE_SLURM=$dir PATH=$dir/bin:$PATH "$mpapic" pair "$src/cases/vortex_sheet_2d.toml" --nu-t 0 \
  --set domain.cells=[32,16] --set time.end=0.1 --executor slurm --partition nosuch --out "$dir/run" >"$dir/out" 2>&1
code=$?
[ $code -eq 1 ] || { cat "$dir/out"; fail "pair --executor slurm with a refused sbatch: exit $code, expected 1"; }
grep -q "sbatch" "$dir/out" || { cat "$dir/out"; fail "the message does not name sbatch"; }

# The old splitting names: a note, and the case as it meant.
printf '[domain]\ndim = 2\nsize = [2.0, 1.0]\ncells = [32, 16]\nboundary = { x_min = "periodic", x_max = "periodic", y_min = "free-slip", y_max = "free-slip" }\n[time]\nend = 1.0\noutput_interval = 0.1\n[apic]\nsplitting = "incremental-reflection"\n' > "$dir/old.toml"
"$mpapic" case "$dir/old.toml" >"$dir/case_out" 2>"$dir/case_err"; code=$?
[ $code -eq 0 ] || { cat "$dir/case_err"; fail "mpapic case with an old splitting name: exit $code"; }
grep -q "note: $dir/old.toml:10: apic.splitting = \"incremental-reflection\" is the old name of apic.splitting = \"reflection\" with apic.predictor = \"incremental\"" "$dir/case_err" \
  || { cat "$dir/case_err"; fail "no note naming the line and the new keys"; }
printf 'predictor = "rotational"\n' >> "$dir/old.toml"
"$mpapic" case "$dir/old.toml" >"$dir/case_out" 2>"$dir/case_err"; code=$?
[ $code -eq 2 ] || fail "an old splitting name beside apic.predictor: exit $code, expected 2"
grep -q "old.toml:11: apic.predictor: expected no apic.predictor beside" "$dir/case_err" || { cat "$dir/case_err"; fail "the error does not name the key"; }
echo "exit_codes: ok"
