#pragma once
// `mpapic pair --executor slurm`: the plan submitted to Slurm with sbatch. One job for the
// OpenFOAM reference (--ntasks = its ranks, started inside through srun), one job array
// for the APIC runs (--cpus-per-task threads each), and a finish job (compare with the
// runs that ended ok, then report) that waits for the reference (afterok) and the whole
// array (afterany). The jobs run RUN/bin/mpapic, a copy of this build, so a rebuild while
// they queue changes nothing. Each step leaves RUN/logs/NAME.log and RUN/logs/NAME.exit;
// pair.json, the report and the summary end in RUN as with the local executor.

#include <string>

#include "batch/plan.hpp"

namespace mpapic::batch {

struct SlurmOptions {
  std::string partition, account, time;  // --partition, --account, --time ("" : Slurm's default)
  int cpus_per_task = 0;                  // threads per APIC run (0: 1)
  bool detach = false;                    // submit and return (then `mpapic pair --status RUN`)
};

// Submits; without detach waits for the jobs and prints the summary. Exit 0 all ok, 1 a
// step failed, 2 bad input (sbatch missing, a refused submission).
int run_slurm(const PairPlan& plan, const SlurmOptions& options);

// The finish job: steps' exit codes into pair.json, compare, report (RUN/slurm/plan.json).
int finish_slurm(const std::filesystem::path& run);

// `mpapic pair --status RUN`: each step queued / running / ok / failed, and the report.
// Exit 0 when every step is ok, 1 a step failed (or the jobs ended without finishing), 5 still in Slurm.
int slurm_status(const std::filesystem::path& run);

}  // namespace mpapic::batch
