#pragma once
// Each subcommand lives in its own apps/NAME_command.cpp and registers itself here.
#include <CLI/CLI.hpp>

namespace mpapic::apps {
void add_case_command(CLI::App& app);  // mpapic case CASE.toml [--set k=v]: validate and print
void add_run_command(CLI::App& app);   // mpapic run CASE.toml --out DIR [--set k=v] [--quiet]: the APIC solver
void add_compare_command(CLI::App& app);  // mpapic compare --ref R --test T... --out O [--case C]
void add_foam_command(CLI::App& app);  // mpapic foam CASE.toml --out RUN: the OpenFOAM reference run
}  // namespace mpapic::apps
