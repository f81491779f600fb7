// mpapic pair CASE.toml --nu-t 0,0.01,0.02 --out RUN: the OpenFOAM reference (reused when
// unchanged), one APIC run per parameter set, compare, report, planned by batch/plan.hpp
// and run by an executor: local (default; --jobs N runs APIC runs side by side) or slurm.
// Every sub-step is a child `mpapic STEP ...`, so a blow-up or crash of one run ends only
// that run; the summary, RUN/pair.json, the report and the exit code (1) say which one
// failed. Exit 2: bad input (nothing was run).
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "batch/local_executor.hpp"
#include "batch/plan.hpp"
#include "batch/slurm_executor.hpp"

namespace mpapic::apps {

void add_pair_command(CLI::App& app) {
  struct Options {
    batch::PairRequest request;
    std::string executor = "local";
    batch::LocalOptions local;
    batch::SlurmOptions slurm;
    std::string status, finish;
  };
  auto opt = std::make_shared<Options>();
  auto& rq = opt->request;
  CLI::App* cmd = app.add_subcommand(
      "pair", "OpenFOAM reference + one APIC run per nu_t (and theta) + compare + report");
  cmd->add_option("CASE", rq.case_file, "case file (TOML)");
  cmd->add_option("--out", rq.out, "run directory: RUN/openfoam, RUN/apic_nut<V>, RUN/compare, RUN/report");
  cmd->add_option("--nu-t", rq.nu_t, "micropolar nu_t values, one APIC run each (default 0,0.01,0.02)")
      ->delimiter(',');
  cmd->add_option("--theta", rq.theta, "microinertia values (default: the case's); several sweep too")
      ->delimiter(',');
  cmd->add_option("--model", rq.model, "micropolar model: graphics | eringen (default: the case's)");
  cmd->add_option("--mesh", rq.mesh, "OpenFOAM mesh: matched | bodyfitted (default: the case's)");
  cmd->add_option("--np", rq.np, "MPI ranks for OpenFOAM (default: the case's)");
  cmd->add_option("--set", rq.overrides, "override a case key for every run: --set time.end=1");
  cmd->add_flag("--rerun-foam", rq.rerun_foam, "run OpenFOAM even when the reference could be reused");
  cmd->add_flag("--no-report", rq.no_report, "stop after compare");
  cmd->add_flag("--quiet", rq.quiet, "only step lines, no per-run progress (full output stays in RUN/logs)");
  cmd->add_option("--executor", opt->executor, "where the steps run: local (default) | slurm (sbatch)")
      ->check(CLI::IsMember({"local", "slurm"}));
  cmd->add_option("--jobs", opt->local.jobs,
                  "local: APIC runs side by side, the OpenMP threads split between them (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--partition", opt->slurm.partition, "slurm: sbatch --partition");
  cmd->add_option("--account", opt->slurm.account, "slurm: sbatch --account");
  cmd->add_option("--time", opt->slurm.time, "slurm: sbatch --time for each job, e.g. 02:00:00");
  cmd->add_option("--cpus-per-task", opt->slurm.cpus_per_task, "slurm: threads per APIC run (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--detach", opt->slurm.detach, "slurm: submit and return; then mpapic pair --status RUN");
  cmd->add_option("--status", opt->status, "where the Slurm batch in RUN is: mpapic pair --status RUN");
  cmd->add_option("--finish", opt->finish, "")->group("");  // the Slurm finish job: compare + report in RUN
  returns_code(cmd, [opt] {
    if (!opt->status.empty()) return batch::slurm_status(opt->status);
    if (!opt->finish.empty()) return batch::finish_slurm(opt->finish);
    auto& rq = opt->request;
    if (rq.case_file.empty() || rq.out.empty())
      throw CaseError("pair: expected CASE and --out RUN (or --status RUN)");
    const batch::PairPlan plan = batch::plan_pair(rq);
    print_case_notes(plan.base);
    if (opt->executor == "slurm") return batch::run_slurm(plan, opt->slurm);
    return batch::run_local(plan, opt->local);
  });
}

}  // namespace mpapic::apps
