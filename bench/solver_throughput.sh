#!/usr/bin/env bash
# Solver throughput in one command (issue 12), for comparing two commits:
#  1. bench_solver_step: ms per step (wall and process CPU), ms per phase, particles per
#     second and peak RSS for taylor_green_2d at 128^2, 256^2, 512^2 and taylor_green_3d
#     at 64^3 and 128^3 (8 particles per cell, 10 steps); the rows *_plain run 256^2 and
#     64^3 at nu_t = 0 (plain APIC);
#  2. channel_2d from t = 0 to 1, APIC (`mpapic run`) and OpenFOAM (`mpapic foam`, the
#     case's body-fitted mesh), each timed by /usr/bin/time: user + system CPU seconds of
#     the command and its children, wall seconds, and the ratio OpenFOAM CPU / APIC CPU.
# Output: lines "key value ..." in a fixed order (see the header line of each block);
# machine-readable copies in OUT/bench.json and OUT/channel.txt.
# Usage: bench/solver_throughput.sh [OUT] (default build/throughput). Environment:
#   MPAPIC, BENCH (binaries; default build/...), OMP_NUM_THREADS, SKIP_CHANNEL=1,
#   SKIP_3D=1 (128^3 needs ~5 GiB), BENCH_FILTER (a --benchmark_filter regex).
# Run it on an idle machine: the load average is printed first and last. On a loaded one,
# compare instruction counts instead: bench/solver_instructions.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-build/throughput}
MPAPIC=${MPAPIC:-build/apps/mpapic}
BENCH=${BENCH:-build/bench/bench_solver_step}
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
mkdir -p "$OUT"
echo "load_average_start $(cut -d' ' -f1-3 /proc/loadavg)"
echo "threads ${OMP_NUM_THREADS:-$(nproc)} cpu $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"

filter=${BENCH_FILTER:-}
if [ -z "$filter" ] && [ "${SKIP_3D:-0}" = 1 ]; then filter='solver_step<2>|solver_step<3>/n:64/'; fi
"$BENCH" ${filter:+--benchmark_filter="$filter"} --benchmark_format=json --benchmark_out="$OUT/bench.json" \
  --benchmark_out_format=json > "$OUT/bench.log" 2>&1
python3 - "$OUT/bench.json" <<'PY'
import json, sys
phases = ["transfer", "body_force", "exchange", "viscosity", "projection", "advection", "boundary"]
print("# case cells particles wall_ms_per_step cpu_ms_per_step " + " ".join(p + "_ms" for p in phases) +
      " particles_per_s peak_rss_MiB")
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    if b.get("run_type") == "aggregate":
        continue
    name = b["name"]  # solver_step<2>/n:256/ppc:4/...
    dim = 2 if "<2>" in name else 3
    n = name.split("n:")[1].split("/")[0]
    case = "taylor_green_%dd" % dim + ("_plain" if "plain:1" in name else "")  # plain: nu_t = 0
    row = [case, "x".join([n] * dim), "%d" % b["particles"],
           "%.2f" % b["real_time"], "%.2f" % b["cpu_time"]]
    row += ["%.3f" % b[p + "_ms"] for p in phases]
    row += ["%.3e" % b["particle_rate"], "%.0f" % b["peak_rss_MiB"]]
    print("step " + " ".join(row))
PY

if [ "${SKIP_CHANNEL:-0}" != 1 ]; then
  # One simulated second each, the same case file; /usr/bin/time -f: user system wall.
  time_of() { /usr/bin/time -f "%U %S %e" -o "$1" "${@:2}" > "$1.log" 2>&1; }
  time_of "$OUT/apic.time" "$MPAPIC" run cases/channel_2d.toml --out "$OUT/channel_2d/apic" --set time.end=1 --quiet
  time_of "$OUT/foam.time" "$MPAPIC" foam cases/channel_2d.toml --out "$OUT/channel_2d" --set time.end=1 --quiet
  python3 - "$OUT" <<'PY' | tee "$OUT/channel.txt"
import json, sys
out = sys.argv[1]
def cpu(name):
    u, s, e = (float(v) for v in open("%s/%s.time" % (out, name)).read().split()[-3:])
    return u + s, e
apic, apic_wall = cpu("apic")
foam, foam_wall = cpu("foam")
steps = json.load(open(out + "/channel_2d/apic/run.json")).get("steps", 0)
print("# channel_2d t=0..1: apic_cpu_s apic_wall_s apic_steps foam_cpu_s foam_wall_s foam_over_apic_cpu")
print("channel %.2f %.2f %s %.2f %.2f %.2f" % (apic, apic_wall, steps, foam, foam_wall, foam / apic))
PY
fi
echo "load_average_end $(cut -d' ' -f1-3 /proc/loadavg)"
