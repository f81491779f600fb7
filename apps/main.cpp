#include <cstdlib>
#include <iostream>
#include <new>

#include "apps/commands.hpp"
#include "compare/compare_runs.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/exit_code.hpp"
#include "data_formats/file_write.hpp"
#include "data_formats/reference.hpp"
#include "mpapic_version.hpp"
#include "solver/simulation.hpp"
#include "solver/thread_policy.hpp"

int main(int argc, char** argv) {
  mpapic::prefer_passive_wait(argv);  // before the first parallel region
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
  mpapic::apps::add_forces_command(app);
  // Exit status: the one table of data_formats/exit_code.hpp (the README's is checked against it).
  using mpapic::ExitCode, mpapic::exit_status;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // Usage errors are bad input like every other bad input (CLI11 would use 100+).
    return (code == 0 || e.get_name() == "RuntimeError") ? code : exit_status(ExitCode::bad_input);
  } catch (const mpapic::CaseError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_status(ExitCode::bad_input);
  } catch (const mpapic::PathError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_status(ExitCode::bad_input);
  } catch (const mpapic::ReferenceError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_status(ExitCode::bad_input);
  } catch (const mpapic::compare::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_status(ExitCode::bad_input);
  } catch (const mpapic::BlowUp& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_status(ExitCode::blow_up);
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory (a smaller domain.cells or apic.particles_per_cell needs less)\n";
    return exit_status(ExitCode::failed);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_status(ExitCode::failed);
  }
  return EXIT_SUCCESS;
}
