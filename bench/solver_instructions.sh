#!/usr/bin/env bash
# Instructions per solver step (issue 12), repeatable whatever the machine's load: callgrind
# counts the instructions of Simulation<Dim>::advance only (the benchmark's warm-up step and
# its timed steps), on 1 thread. Use it to compare two commits when wall times are noise.
# Output: the total, then the functions above 1 % (exclusive counts), for the whole run.
# Usage: bench/solver_instructions.sh [FILTER] [OUT]
#   FILTER: a --benchmark_filter regex (default 'solver_step<2>/n:256': 2 advance calls,
#           262,144 particles); 'solver_step<3>/n:64/' runs 6 advance calls.
#   OUT: the callgrind file (default build/callgrind.solver_step.out).
#   BENCH: the benchmark binary (default build/bench/bench_solver_step).
set -euo pipefail
cd "$(dirname "$0")/.."
filter=${1:-'solver_step<2>/n:256'}
out=${2:-build/callgrind.solver_step.out}
bench=${BENCH:-build/bench/bench_solver_step}
dim=2
[[ $filter == *"<3>"* ]] && dim=3
GOMP_SPINCOUNT=10000 OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$out" \
  --collect-atstart=no --toggle-collect="mpapic::Simulation<$dim>::advance(double)" \
  "$bench" --benchmark_filter="$filter" > "$out.log" 2>&1
grep -m1 "Collected" "$out.log"
callgrind_annotate --threshold=99 "$out" 2>/dev/null |
  awk 'match($0, /\( *[0-9.]+%\)/) { p = substr($0, RSTART + 1, RLENGTH - 3); if (p + 0 >= 1) print }' | cut -c1-160
