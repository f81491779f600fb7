#pragma once
// Each subcommand lives in its own apps/NAME_command.cpp and registers itself here.
#include <CLI/CLI.hpp>

#include <functional>
#include <iostream>

#include "data_formats/case_file.hpp"

namespace mpapic::apps {
void add_case_command(CLI::App& app);  // mpapic case CASE.toml [--set k=v]: validate and print
void add_compare_command(CLI::App& app);  // mpapic compare --ref R --test T... --out O [--case C]
void add_foam_command(CLI::App& app);  // mpapic foam CASE.toml --out RUN: the OpenFOAM reference run
void add_run_command(CLI::App& app);   // mpapic run CASE.toml --out DIR [--set k=v] [--quiet]: the APIC solver
void add_check_command(CLI::App& app);   // mpapic check METRICS.json --reference REF.json [--update]
void add_report_command(CLI::App& app);  // mpapic report RUN: RUN/report/index.html
void add_pair_command(CLI::App& app);    // mpapic pair CASE.toml --nu-t ... --out RUN
void add_converge_command(CLI::App& app);  // mpapic converge CASE.toml --levels 3 --out DIR
void add_forces_command(CLI::App& app);    // mpapic forces FORCES.csv [--from T] [--json]: c_D, c_L, St, the lift floor

// The one exit-code policy: a command's body returns its exit code; exceptions it lets
// through are mapped in main.cpp (bad input 2, blow-up 3, anything else 1 with its message).
// No std::exit in callbacks: it would skip destructors (files half written, temporaries left).
inline void returns_code(CLI::App* cmd, std::function<int()> body) {
  cmd->callback([body = std::move(body)] {
    const int code = body();
    if (code != 0) throw CLI::RuntimeError(code);  // main returns it
  });
}

// The case reader's notes (an old key name it still read), one line each on stderr: the
// case runs as it meant, and the user learns what to write instead.
inline void print_case_notes(const Case& c) {
  for (const std::string& note : c.notes) std::cerr << "note: " << note << "\n";
}
}  // namespace mpapic::apps
