#pragma once
// Runs a written OpenFOAM case: each utility with its log.<name>, the solver with
// progress parsed from its log (time, Courant number, wall-clock estimate), failures
// (missing OpenFOAM, FOAM FATAL ERROR, NaN or runaway Courant numbers) as FoamRunError
// with the log's last lines; then postProcessing turned into forces.csv and probes.csv.

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "data_formats/case_file.hpp"
#include "openfoam_cases/foam_case.hpp"

namespace mpapic::openfoam {

class FoamRunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What the solver log says so far.
struct SolverProgress {
  double time = 0;        // simulation time of the last "Time = " line
  double courant_max = 0;  // last "Courant Number mean: .. max: .."
  double courant_mean = 0;
  long steps = 0;
  bool nan = false;        // a residual or Courant number is nan/inf
};
// Parses a chunk of a solver log (whole lines), updating p.
void parse_solver_log(const std::string& lines, SolverProgress& p);

// OpenFOAM takes the case path through its scripts and dictionary reader: whitespace,
// quotes or shell characters in it make blockMesh fail after the case was written.
// "" when the (absolute) path is safe, else the reason, e.g. "it contains a space".
std::string foam_path_problem(const std::filesystem::path& dir);

// The launcher of a parallel step with np ranks: $MPAPIC_FOAM_LAUNCHER = mpirun (default;
// --allow-run-as-root only when running as root) or srun (inside a Slurm job).
std::vector<std::string> parallel_launcher(int np);

// Finds every utility on PATH; throws FoamRunError naming the missing one.
void require_openfoam(const std::vector<FoamStep>& steps, bool parallel);

struct StepTiming {
  std::string log;
  double wall_seconds = 0;
};

// Runs one step in fc.dir (log.<step.log>), WM_PROJECT_DIR set when the user has none.
// `on_progress` is called about once a second while the solver runs.
StepTiming run_step(const FoamCase& fc, const FoamStep& step, double end_time, double max_courant,
                    const std::function<void(const SolverProgress&, double elapsed)>& on_progress);

// Runs `postProcess -func writeCellCentres` on the final mesh and reads the centres back.
FoamFieldValues mesh_centres(const FoamCase& fc);

// The OpenFOAM version from a log banner ("Version:  v1912"), "" if none.
std::string foam_version(const std::filesystem::path& log);

// postProcessing/ -> forces.csv (time,<o>_fx,<o>_fy[,<o>_fz],<o>_cd,<o>_cl) and
// probes.csv (time,<p>_ux,<p>_uy[,<p>_uz],<p>_p). Returns the rows written.
std::size_t write_forces_csv(const Case& c, const FoamCase& fc);
std::size_t write_probes_csv(const Case& c, const FoamCase& fc);

// The last n lines of a file.
std::string tail_lines(const std::filesystem::path& file, int n);

}  // namespace mpapic::openfoam
