#pragma once
// Writes an OpenFOAM case from a case file: system/ (blockMeshDict, topoSetDicts,
// controlDict with forces/probes/vorticity, fvSchemes, fvSolution, decomposeParDict),
// constant/ (transportProperties, turbulenceProperties), 0.orig/ from the mesh's cell
// and face centres, and an Allrun script that repeats every step by hand (ending with
// `mpapic foam case.toml --csv-only .` for forces.csv and probes.csv).

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "data_formats/case_file.hpp"
#include "data_formats/foam_dictionary.hpp"
#include "openfoam_cases/foam_mesh.hpp"

namespace mpapic::openfoam {

// The hierarchical decomposition's n_x n_y n_z = np with the fewest cut cell faces for a
// grid of `cells` (1 on unused axes); no axis gets more subdomains than cells.
std::array<int, 3> subdomain_split(int np, const std::array<int, 3>& cells);
// Whether OpenFOAM's scotch decomposition library is real (not the dummy Debian ships).
bool scotch_works();
// openfoam.decomposition resolved: "auto" -> scotch where it works, else hierarchical.
std::string decomposition_method(const std::string& configured);

struct FoamOptions {
  FoamMesh mesh = FoamMesh::matched;
  int np = 1;
  // compare reads the case as it is (data_formats/foam_native.hpp): a parallel run stays
  // decomposed and no VTK/ is written unless asked (ParaView users who want VTK/ files).
  bool reconstruct = false;  // reconstructPar after a parallel run
  bool vtk = false;          // foamToVTK: VTK/ with U, p, vorticity
};

// One OpenFOAM utility run: log.<log> in the case folder.
struct FoamStep {
  std::string utility;
  std::vector<std::string> args;
  std::string log;        // log file suffix: log.<log>
  bool parallel = false;  // run under mpirun -np N ... -parallel
};

struct FoamCase {
  std::filesystem::path dir;
  FoamOptions options;
  MeshPlan mesh;
  std::vector<FoamStep> mesh_steps;   // blockMesh, topoSet/subsetMesh per obstacle, checkMesh
  std::vector<FoamStep> solve_steps;  // decomposePar, solver; reconstructPar, foamToVTK when asked
  std::string solver;
};

// Everything OpenFOAM needs on top of load_case; throws CaseError naming the key.
void check_foam_case(const Case& c, const FoamOptions& options);

// The case's mesh plan and steps for dir, writing nothing (what write_foam_case writes and
// runs; also how `mpapic foam --csv-only` reads a case written before).
FoamCase plan_foam_case(const Case& c, const FoamOptions& options, const std::filesystem::path& dir);

// Writes system/, constant/, case.toml (the case after --set), Allrun, Allclean and
// case.foam into dir (created); the fields come after meshing.
FoamCase write_foam_case(const Case& c, const FoamOptions& options, const std::filesystem::path& dir);

// Writes 0.orig/{U,p} (and copies to 0/) from the mesh's cell and face centres, as read
// back from postProcess -func writeCellCentres (0/C): initial_velocity at every cell
// centre, inflow_velocity at every inflow face centre.
void write_initial_fields(const Case& c, const FoamCase& fc, const FoamFieldValues& centres);

// Velocity scale of the case: the largest of inflow, lid, initial and obstacle surface speeds.
double velocity_scale(const Case& c);

// The z coordinate of probes and centres of rotation in the 2D slab.
double mid_plane_z(const Case& c, const MeshPlan& m);

}  // namespace mpapic::openfoam
