// mpapic compare: the reference and test runs on one grid, measured (compare/compare_runs.hpp).
#include <cstdlib>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "compare/compare_runs.hpp"
#include "compare/paraview_script.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/file_write.hpp"
#include "data_formats/json_file.hpp"

namespace mpapic::apps {

namespace {

// OUT/side_by_side.py (compare/paraview_script.hpp) at compare's last comparison time.
void write_side_by_side(const compare::CompareOptions& o) {
  const nlohmann::json metrics = read_json_file(o.out / "metrics.json");
  const nlohmann::json& times = metrics.at("settings").at("times");
  if (times.empty()) return;
  const auto script = compare::write_paraview_script(o.out, o.reference, o.tests, times.back().get<double>(), o.foam_velocity);
  if (!script.empty()) std::cerr << "  ParaView, APIC and OpenFOAM side by side: pvpython " << script.string() << "\n";
}

}  // namespace

void add_compare_command(CLI::App& app) {
  struct Options {
    std::string ref, out, case_file, foam_velocity;
    std::vector<std::string> tests, overrides;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("compare", "Compare runs against a reference: spectra, vorticity statistics, benchmarks");
  cmd->add_option("--ref", opt->ref, "reference run directory: RUN/openfoam, or any OpenFOAM case folder (reconstructed or "
                                     "decomposed, ascii or binary; give --case)")->required();
  cmd->add_option("--test", opt->tests, "test run directory (repeatable, e.g. RUN/apic)")->required();
  cmd->add_option("--out", opt->out, "output directory (metrics.json, series.csv, spectra.csv, pdf.csv, images/)")->required();
  cmd->add_option("--case", opt->case_file, "case file (default: the case recorded in a run.json)");
  cmd->add_option("--set", opt->overrides, "override a key of --case: --set domain.cells=[64,32]");
  opt->foam_velocity = compare::CompareOptions{}.foam_velocity;
  cmd->add_option("--foam-velocity", opt->foam_velocity, "the velocity field's name in OpenFOAM cases (the only field compare reads)")->capture_default_str();
  returns_code(cmd, [opt] {
    compare::CompareOptions o;
    o.reference = opt->ref;
    for (auto& t : opt->tests) o.tests.push_back(t);
    o.out = opt->out;
    if (!opt->case_file.empty()) o.case_file = opt->case_file;
    o.overrides = opt->overrides;
    o.foam_velocity = opt->foam_velocity;
    o.progress = &std::cerr;
    // Anything compare cannot read is bad input (exit 2), whatever the exception says.
    try {
      compare::run_compare(o);
      write_side_by_side(o);
    } catch (const WriteError&) {
      throw;  // exit 1, the file named
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
    return 0;
  });
}

}  // namespace mpapic::apps
