#include <cstdlib>
#include <iostream>
#include <new>

#include "apps/commands.hpp"
#include "compare/compare_runs.hpp"
#include "data_formats/case_file.hpp"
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
  // Exit status: 0 done, 1 failed (a write, a child, a check), 2 bad input, 3 blow-up,
  // 4 interrupted by SIGTERM/SIGINT after writing a checkpoint (mpapic run; --restart continues).
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // Usage errors are bad input: exit 2 like every other bad input (CLI11 would use 100+).
    return (code == 0 || e.get_name() == "RuntimeError") ? code : 2;
  } catch (const mpapic::CaseError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const mpapic::PathError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const mpapic::ReferenceError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const mpapic::compare::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const mpapic::BlowUp& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory (a smaller domain.cells or apic.particles_per_cell needs less)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return EXIT_SUCCESS;
}
