#!/usr/bin/env bash
# mpapic pair --executor slurm against a real single-node Slurm started here: slurmctld and
# slurmd from Debian's slurm-wlm with a slurm.conf written into the test's temp folder
# (state, spool, pids, logs there too; one node named by `hostname -s`), munged on the key
# in /etc/munge. A small pair: the OpenFOAM reference on 2 ranks (srun), two APIC runs as
# one job array, the finish job (compare + report); then pair.json, the report, the array
# tasks in the logs, and --detach + --status. Fails, never skips, when Slurm or munge is
# not installed: scripts/install_deps.sh installs both, so CI has them.
# Usage: slurm_pair.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1
src=$2
for exe in slurmctld slurmd sbatch squeue munged; do
  command -v $exe >/dev/null || PATH=$PATH:/usr/sbin command -v $exe >/dev/null \
    || { echo "FAIL: $exe not installed (Debian's slurm-wlm and munge: bash scripts/install_deps.sh)"; exit 1; }
done
export PATH=$PATH:/usr/sbin
[ -r /etc/munge/munge.key ] || { echo "FAIL: no readable /etc/munge/munge.key (munge not set up: bash scripts/install_deps.sh, as root)"; exit 1; }
dir=$(mktemp -d)
fail() { echo "FAIL: $*"; for f in "$dir"/log/*.log; do echo "--- $f"; tail -20 "$f"; done; exit 1; }
stop() {
  for p in "$dir"/run/slurmd.pid "$dir"/run/slurmctld.pid; do [ -f "$p" ] && kill "$(cat "$p")" 2>/dev/null; done
  # su's child is munged itself (exec): stop it, then su.
  [ -n "${munged_pid:-}" ] && { pkill -P "$munged_pid" 2>/dev/null; kill "$munged_pid" 2>/dev/null; }
  sleep 1
  rm -rf "$dir"
}
trap stop EXIT
mkdir -p "$dir"/{state,spool,log,run}
node=$(hostname -s)
port=$((20000 + RANDOM % 20000))  # not the default ports: a Slurm already here stays untouched
cat >"$dir/slurm.conf" <<C
ClusterName=mpapic_test
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=$port
SlurmdPort=$((port + 1))
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$node CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
C
export SLURM_CONF=$dir/slurm.conf
if ! munge -n >/dev/null 2>&1; then
  mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null
  # Its own log, not the test's stdout: a daemon holding CTest's output pipe keeps the test
  # "running" after it ended (found in CI: until munged was killed).
  su -s /bin/sh munge -c "exec munged --foreground" </dev/null >"$dir/munged.log" 2>&1 3>&- &
  munged_pid=$!
  for _ in $(seq 1 50); do munge -n >/dev/null 2>&1 && break; sleep 0.1; done
  munge -n >/dev/null 2>&1 || fail "munged does not start"
fi
slurmctld </dev/null >"$dir/slurmctld.out" 2>&1 || fail "slurmctld does not start"
slurmd </dev/null >"$dir/slurmd.out" 2>&1 || fail "slurmd does not start"
for _ in $(seq 1 100); do grep -q idle <<<"$(sinfo -h -o %t 2>/dev/null)" && break; sleep 0.2; done
grep -q idle <<<"$(sinfo -h -o %t)" || fail "no idle node: $(sinfo 2>&1)"

cd "$dir"
small=(--set "domain.cells=[32,16]" --set time.end=0.02 --set time.output_interval=0.01 --nu-t 0,0.01 --np 2)
"$mpapic" pair "$src/cases/vortex_sheet_2d.toml" "${small[@]}" --executor slurm --partition test --time 00:10:00 \
  --out "$dir/run" >"$dir/out" 2>&1; code=$?
cat "$dir/out"
[ $code -eq 0 ] || { for f in "$dir"/run/logs/*; do echo "--- $f"; tail -15 "$f"; done; fail "pair --executor slurm: exit $code"; }
/usr/bin/python3 - "$dir/run" <<'P' || fail "pair.json / report"
import json, os, sys
run = sys.argv[1]
p = json.load(open(os.path.join(run, "pair.json")))
st = {s["name"]: s["status"] for s in p["steps"]}
assert st == {"openfoam": "ok", "apic_nut0": "ok", "apic_nut0.01": "ok", "compare": "ok", "report": "ok"}, st
assert p["failed"] == [] and p["executor"] == "slurm", p
# The finish job writes pair.json, but its provenance is the user's submission (plan.json's).
cmd = p["provenance"]["command"]
assert " pair " in cmd and "--executor slurm" in cmd and "--finish" not in cmd, cmd
assert p["provenance"]["started"] <= p["provenance"]["finished"], p["provenance"]
html = open(os.path.join(run, "report", "index.html")).read()
assert "apic_nut0.01" in html and "openfoam" in html.lower(), "the report does not name the runs"
jobs = json.load(open(os.path.join(run, "slurm", "jobs.json")))
assert set(jobs) == {"openfoam", "apic", "finish"}, jobs
P
grep -q "array task 0" "$dir/run/logs/apic_nut0.log" && grep -q "array task 1" "$dir/run/logs/apic_nut0.01.log" \
  || fail "the APIC runs were not the two tasks of one array"
grep -q "^nProcs : 2" "$dir/run/openfoam/log.pimpleFoam" || fail "OpenFOAM did not run on 2 ranks"
grep -q "srun" "$dir/run/slurm/openfoam.sbatch" || grep -q "MPAPIC_FOAM_LAUNCHER=srun" "$dir/run/slurm/openfoam.sbatch" || fail "no srun"

# --detach, then --status until it is done (the OpenFOAM reference is reused).
"$mpapic" pair "$src/cases/vortex_sheet_2d.toml" "${small[@]}" --nu-t 0.02 --executor slurm --detach --out "$dir/run" >"$dir/out2" 2>&1 \
  || { cat "$dir/out2"; fail "--detach: exit $?"; }
for _ in $(seq 1 300); do
  "$mpapic" pair --status "$dir/run" >"$dir/status" 2>&1; code=$?
  [ $code -ne 5 ] && break
  sleep 1
done
cat "$dir/status"
[ $code -eq 0 ] || fail "--status after --detach: exit $code"
grep -q "openfoam *reused" "$dir/status" && grep -q "apic_nut0.02 *ok" "$dir/status" || fail "--status does not show the finished batch"
echo "ok: a pair through Slurm (reference on 2 ranks, runs as an array, compare, report), --detach and --status"
