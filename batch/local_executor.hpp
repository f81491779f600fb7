#pragma once
// `mpapic pair --executor local` (the default): the plan's steps as children of this
// process on this machine, in plan order; with jobs > 1 up to `jobs` APIC runs side by
// side, the OpenMP threads split between them (OMP_NUM_THREADS = threads / jobs each).
// OpenFOAM (its MPI ranks use the cores), compare and report run alone.

#include "process/child_process.hpp"
#include "batch/plan.hpp"

namespace mpapic::batch {

struct LocalOptions {
  int jobs = 1;
  int threads = 0;  // to share between side-by-side runs; 0: $OMP_NUM_THREADS, else the cores
};

// Exit status: 0 every step ok, 1 a step failed (named in the summary, pair.json, the report).
int run_local(const PairPlan& plan, const LocalOptions& options);

// The child for `mpapic ARGS...`: this binary (exec'd through /proc/self/exe, so a relink
// during the batch does not mix builds), or $MPAPIC_CHILD_EXECUTABLE when set (tests stand
// in for the sub-steps with a script).
ChildSpec batch_child(const std::vector<std::string>& args);

}  // namespace mpapic::batch
