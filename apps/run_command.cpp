// mpapic run CASE.toml --out DIR [--set k=v ...] [--quiet] [--restart]: the micropolar APIC solver.
#include <cstdlib>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "data_formats/case_file.hpp"
#include "solver/run_loop.hpp"

namespace mpapic::apps {

void add_run_command(CLI::App& app) {
  struct Options {
    std::string file, out;
    std::vector<std::string> overrides;
    bool quiet = false, restart = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("run", "Run the micropolar APIC solver on a case");
  cmd->add_option("CASE", opt->file, "case file (TOML)")->required();
  cmd->add_option("--out", opt->out, "output directory (fields, probes.csv, forces.csv, run.json)")->required();
  cmd->add_option("--set", opt->overrides, "override a key: --set micropolar.nu_t=0.02");
  cmd->add_flag("--quiet", opt->quiet, "no progress output");
  cmd->add_flag("--restart", opt->restart,
                "continue the run in --out from its checkpoint.h5 (same CASE and --set); exit 4 means SIGTERM/SIGINT "
                "stopped a run after writing one");
  returns_code(cmd, [opt] {
    const Case c = load_case(opt->file, opt->overrides);
    print_case_notes(c);
    return run_case(c, RunOptions{opt->out, opt->quiet, opt->restart});
  });
}

}  // namespace mpapic::apps
