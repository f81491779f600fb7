#include <cstdlib>
#include <iostream>

#include "apps/commands.hpp"
#include "mpapic_version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"mpapic: micropolar APIC against OpenFOAM, measured"};
  app.set_version_flag("--version", std::string(mpapic::version) + " (" + mpapic::git_revision + ")");
  app.require_subcommand(1);
  mpapic::apps::add_case_command(app);
  mpapic::apps::add_compare_command(app);
  mpapic::apps::add_foam_command(app);
  mpapic::apps::add_run_command(app);
  mpapic::apps::add_check_command(app);
  mpapic::apps::add_report_command(app);
  mpapic::apps::add_pair_command(app);
  mpapic::apps::add_converge_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // Usage errors are bad input: exit 2 like every other bad input (CLI11 would use 100+).
    return (code == 0 || e.get_name() == "RuntimeError") ? code : 2;
  }
  return EXIT_SUCCESS;
}
