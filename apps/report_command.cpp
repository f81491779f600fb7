// mpapic report RUN [RUN_B | --against RUN_B]: RUN/report/index.html from RUN/compare (and
// RUN/pair.json), with RUN_B's metrics beside RUN's; a converge study directory (with
// convergence.json) gets the convergence page.
// The page and its plots are written by compare/report/report.py: matplotlib is the
// plotting library, and keeping the page's tables next to the figures that illustrate
// them, in one script, is simpler than splitting one page across C++ and Python.
// This command finds the script and Python, checks RUN, and passes the exit code on.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "process/child_process.hpp"

namespace mpapic::apps {

namespace fs = std::filesystem;

namespace {
// Installed: <prefix>/bin/mpapic next to <prefix>/share/mpapic/report.py. Build tree: the
// source path configured by CMake (the script is not copied, so edits take effect).
fs::path report_script() {
  std::error_code ec;
  const fs::path installed = self_executable().parent_path() / "../share/mpapic/report.py";
  if (fs::exists(installed, ec)) return installed.lexically_normal();
  return MPAPIC_REPORT_SCRIPT;
}

// Debian's python3-matplotlib lives in /usr/bin/python3's path; a python3 earlier on PATH
// (pyenv, venv) usually lacks it. MPAPIC_PYTHON overrides both.
std::string python() {
  if (const char* p = std::getenv("MPAPIC_PYTHON"); p && *p) return p;
  std::error_code ec;
  return fs::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "python3";
}
}  // namespace

void add_report_command(CLI::App& app) {
  struct Options {
    std::string run, other, against;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "report", "Write RUN/report/index.html: spectra, energy, vorticity, budget and benchmark tables");
  cmd->add_option("RUN", opt->run, "run directory holding compare/ (mpapic compare or pair), or a converge study")->required();
  cmd->add_option("RUN_B", opt->other, "a second batch to set beside RUN, metric by metric (e.g. another resolution or commit)");
  cmd->add_option("--against", opt->against, "the same as RUN_B");
  returns_code(cmd, [opt] {
    const fs::path run = opt->run;
    std::error_code ec;
    if (!fs::is_directory(run, ec)) {
      std::cerr << "error: " << run.string() << ": not a directory (expected a run directory)\n";
      return 2;
    }
    const fs::path script = report_script();
    if (!fs::exists(script, ec)) {
      std::cerr << "error: report script not found at " << script.string() << "\n";
      return 2;
    }
    std::vector<std::string> argv{python(), script.string(), run.string()};
    const std::string other = opt->against.empty() ? opt->other : opt->against;
    if (!other.empty()) {
      if (!fs::is_directory(other, ec)) {
        std::cerr << "error: " << other << ": not a directory (expected a second run directory)\n";
        return 2;
      }
      argv.insert(argv.end(), {"--against", other});
    }
    const ChildResult r = run_child(argv, {}, [](const std::string& line) { std::cout << line << "\n" << std::flush; });
    if (r.exit_code == 127) std::cerr << "error: cannot run python3 (install python3-matplotlib)\n";
    if (r.ok()) return 0;
    return r.exit_code == 2 || r.exit_code == 127 ? 2 : 1;
  });
}

}  // namespace mpapic::apps
