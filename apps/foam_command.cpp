// mpapic foam: writes RUN/openfoam/ from a case file (mesh, dictionaries, initial fields,
// Allrun), runs it with progress, and leaves its time folders (processor*/ after a
// parallel run), forces.csv, probes.csv, foam_run.json.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/file_write.hpp"
#include "data_formats/provenance.hpp"
#include "openfoam_cases/foam_case.hpp"
#include "openfoam_cases/foam_run.hpp"
#include "mpapic_version.hpp"

namespace mpapic::apps {

namespace {

namespace fs = std::filesystem;
using namespace mpapic::openfoam;

std::string clock_text(double seconds) {
  long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

struct Options {
  std::string file, out, mesh, csv_only;
  std::vector<std::string> overrides;
  int np = 0;
  bool quiet = false, no_run = false, reconstruct = false, vtk = false;
};

// --csv-only DIR: forces.csv and probes.csv again from DIR/postProcessing, OpenFOAM not run.
// The case file and --mesh must be those the case was written with (Allrun passes its
// case.toml and mesh); the mesh plan gives the 2D slab thickness the forces are over.
int rebuild_csv(const Options& opt) {
  Case c;
  FoamCase fc;
  try {
    c = load_case(opt.file, opt.overrides);
    FoamOptions fo;
    fo.mesh = c.openfoam.mesh;
    if (opt.mesh == "matched") fo.mesh = FoamMesh::matched;
    if (opt.mesh == "bodyfitted") fo.mesh = FoamMesh::bodyfitted;
    fc = plan_foam_case(c, fo, opt.csv_only);
  } catch (const CaseError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  const fs::path post = fc.dir / "postProcessing";
  if (!fs::is_directory(post)) {
    std::cerr << "error: " << post.string() << ": no such folder (--csv-only reads an OpenFOAM case that ran: its Allrun "
              << "or mpapic foam)\n";
    return 2;
  }
  try {
    if (c.obstacles.empty() && c.probes.empty()) {
      if (!opt.quiet) std::cerr << "mpapic foam --csv-only: " << c.name << " has no obstacles and no probes: nothing to write\n";
      return 0;
    }
    if (!c.obstacles.empty()) {
      const std::size_t n = write_forces_csv(c, fc);
      if (!opt.quiet) std::cerr << "  " << (fc.dir / "forces.csv").string() << ": " << n << " rows\n";
    }
    if (!c.probes.empty()) {
      const std::size_t n = write_probes_csv(c, fc);
      if (!opt.quiet) std::cerr << "  " << (fc.dir / "probes.csv").string() << ": " << n << " rows\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int run_foam(const Options& opt) {
  nlohmann::json provenance = provenance_block();
  Case c;
  FoamOptions fo;
  try {
    c = load_case(opt.file, opt.overrides);
    fo.mesh = c.openfoam.mesh;
    if (opt.mesh == "matched") fo.mesh = FoamMesh::matched;
    if (opt.mesh == "bodyfitted") fo.mesh = FoamMesh::bodyfitted;
    fo.np = opt.np > 0 ? opt.np : c.openfoam.np;
    fo.reconstruct = opt.reconstruct;
    fo.vtk = opt.vtk;
    check_foam_case(c, fo);
    if (const std::string why = foam_path_problem(fs::path(opt.out) / "openfoam"); !why.empty())
      throw CaseError(opt.out + ": --out: OpenFOAM cannot run in this path (" + why +
                      "); choose a path of letters, digits and . _ - / only");
  } catch (const CaseError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  const fs::path dir = fs::path(opt.out) / "openfoam";
  auto say = [&](const std::string& s) {
    if (!opt.quiet) std::cerr << s << std::flush;
  };
  const bool tty = ::isatty(2);
  nlohmann::ordered_json report;
  try {
    fs::remove_all(dir);  // the folder is ours: a rerun starts clean
    FoamCase fc = write_foam_case(c, fo, dir);
    say("mpapic foam: " + c.name + ", " + (fo.mesh == FoamMesh::matched ? "matched" : "bodyfitted") + " mesh of " +
        (fc.mesh.uses_snappy ? std::string("snappyHexMesh's") : std::to_string(fc.mesh.cells)) + " cells, " + fc.solver + (fo.np > 1 ? " on " + std::to_string(fo.np) + " ranks" : "") +
        " -> " + dir.string() + "\n");
    std::vector<FoamStep> needed = fc.mesh_steps;
    needed.push_back({"postProcess", {}, ""});
    if (!opt.no_run) needed.insert(needed.end(), fc.solve_steps.begin(), fc.solve_steps.end());
    require_openfoam(needed, fo.np > 1 && !opt.no_run);

    nlohmann::ordered_json wall = nlohmann::ordered_json::object();
    auto step = [&](const FoamStep& st) {
      say("  " + st.utility + (st.log != st.utility ? " (" + st.log + ")" : "") + " ... ");
      bool solver = st.utility == fc.solver;
      if (solver) say("\n");
      auto last_line = std::chrono::steady_clock::now();
      auto progress = [&](const SolverProgress& p, double elapsed) {
        if (opt.quiet) return;
        double frac = c.time.end > 0 ? p.time / c.time.end : 0;
        std::string left = frac > 0.01 ? ", about " + clock_text(elapsed * (1 - frac) / frac) + " left" : "";
        char buf[160];
        std::snprintf(buf, sizeof buf, "    t = %.5g / %g (%4.1f%%), Co max %.3f, %s elapsed%s", p.time, c.time.end, 100 * frac,
                      p.courant_max, clock_text(elapsed).c_str(), left.c_str());
        auto now = std::chrono::steady_clock::now();
        if (tty) std::cerr << "\r" << buf << "\033[K" << std::flush;
        else if (now - last_line > std::chrono::seconds(10)) {
          std::cerr << buf << "\n";
          last_line = now;
        }
      };
      StepTiming t = run_step(fc, st, c.time.end, c.openfoam.max_courant,
                              solver ? std::function<void(const SolverProgress&, double)>(progress) : nullptr);
      if (solver && tty && !opt.quiet) std::cerr << "\n";
      say((solver ? "    done in " : "") + clock_text(t.wall_seconds) + "\n");
      wall[t.log] = t.wall_seconds;
    };
    for (auto& st : fc.mesh_steps) step(st);
    FoamFieldValues centres = mesh_centres(fc);
    write_initial_fields(c, fc, centres);

    report["case"] = c.name;
    report["case_file"] = fs::absolute(c.source).string();
    report["overrides"] = c.overrides;
    report["mesh"] = fo.mesh == FoamMesh::matched ? "matched" : "bodyfitted";
    report["cells"] = centres.internal.size();
    report["solver"] = fc.solver;
    report["openfoam_version"] = foam_version(dir / "log.blockMesh");
    report["np"] = fo.np;
    report["decomposed"] = fo.np > 1 && !fo.reconstruct;  // the results stay in processor*/
    report["vtk"] = fo.vtk;
    report["end_time"] = c.time.end;
    report["output_interval"] = c.time.output_interval;
    report["max_courant"] = c.openfoam.max_courant;
    report["ran"] = !opt.no_run;
    if (!opt.no_run) {
      for (auto& st : fc.solve_steps) step(st);
      std::size_t f = write_forces_csv(c, fc), p = write_probes_csv(c, fc);
      if (!c.obstacles.empty()) say("  forces.csv: " + std::to_string(f) + " rows\n");
      if (!c.probes.empty()) say("  probes.csv: " + std::to_string(p) + " rows\n");
    }
    report["wall_seconds"] = wall;
    finish_provenance(provenance);
    report["provenance"] = provenance;
    write_text_file(dir / "foam_run.json", report.dump(2) + "\n");  // through a temporary, checked
    say(opt.no_run ? "  written (mesh and fields; --no-run: solver not started). Run it with " + (dir / "Allrun").string() + "\n"
                   : "  results in " + dir.string() + " (" + (fo.np > 1 && !fo.reconstruct ? "processor*/" : "time folders") +
                         (fo.vtk ? ", VTK/" : "") + ", forces.csv, probes.csv, foam_run.json)\n");
  } catch (const FoamRunError& e) {
    if (tty && !opt.quiet) std::cerr << "\n";
    std::cerr << "error: " << e.what();
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void add_foam_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("foam", "Write the case as an OpenFOAM case in RUN/openfoam/ and run it");
  cmd->add_option("CASE", opt->file, "case file (TOML)")->required();
  auto* out = cmd->add_option("--out", opt->out, "run folder; the OpenFOAM case goes to RUN/openfoam/");
  cmd->add_option("--set", opt->overrides, "override a key: --set time.end=0.1");
  cmd->add_option("--mesh", opt->mesh, "matched (the case grid, obstacle cells removed) or bodyfitted (O-grid); default openfoam.mesh")
      ->check(CLI::IsMember({"matched", "bodyfitted"}));
  cmd->add_option("--np", opt->np, "MPI ranks (decomposePar + mpirun); default openfoam.np")->check(CLI::PositiveNumber);
  cmd->add_flag("--quiet", opt->quiet, "no progress output");
  cmd->add_flag("--reconstruct", opt->reconstruct, "run reconstructPar after a parallel run (compare reads processor*/ as it is)");
  cmd->add_flag("--vtk", opt->vtk, "run foamToVTK: VTK/ with U, p, vorticity (compare and ParaView read the case without it)");
  auto* no_run = cmd->add_flag("--no-run", opt->no_run, "write the case, its mesh and initial fields; do not start the solver");
  auto* csv = cmd->add_option("--csv-only", opt->csv_only,
                              "rebuild DIR/forces.csv and DIR/probes.csv from DIR/postProcessing of an OpenFOAM case "
                              "written by mpapic foam (run by its Allrun, which calls this); runs no OpenFOAM. CASE and "
                              "--mesh as the case was written (DIR/case.toml holds it)")
                  ->type_name("DIR");
  csv->excludes(out)->excludes(no_run);
  out->excludes(csv);
  returns_code(cmd, [opt, out, csv] {
    if (csv->count() > 0) return rebuild_csv(*opt);
    if (out->count() == 0) throw CLI::RequiredError("--out (or --csv-only DIR)");
    return run_foam(*opt);
  });
}

}  // namespace mpapic::apps
