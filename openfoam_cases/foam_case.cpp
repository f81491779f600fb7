#include "openfoam_cases/foam_case.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <numbers>

#include "data_formats/case_geometry.hpp"
#include "data_formats/file_write.hpp"
#include "data_formats/force_coefficients.hpp"

namespace mpapic::openfoam {

namespace fs = std::filesystem;

namespace {

constexpr std::array<int, 7> dim_velocity{0, 1, -1, 0, 0, 0, 0};
constexpr std::array<int, 7> dim_kinematic_pressure{0, 2, -2, 0, 0, 0, 0};
constexpr std::array<int, 7> dim_viscosity{0, 2, -1, 0, 0, 0, 0};

bool has_outflow(const Case& c) {
  for (int s = 0; s < 2 * c.domain.dim; ++s)
    if (c.domain.boundary[s] == SideType::outflow) return true;
  return false;
}

Vec3d in_mesh(const Case& c, const MeshPlan& m, Vec3d x) {
  if (c.domain.dim == 2) x[2] = mid_plane_z(c, m);
  return x;
}

// Aref for OpenFOAM's own forceCoeffs (postProcessing/coefficients_*): the area of
// data_formats/force_coefficients.hpp, times the slab thickness in 2D (OpenFOAM's force is
// over the slab), so its coefficients are the ones in forces.csv.
double foam_reference_area(const Case& c, const ObstacleSpec& o, const MeshPlan& m) {
  return reference_area(c, o) * (c.domain.dim == 2 ? m.thickness : 1.0);
}

FoamDictionary control_dict(const Case& c, const FoamCase& fc) {
  const double h = c.domain.h();
  const double u = velocity_scale(c);
  const bool piso_fixed = fc.solver == "icoFoam";  // icoFoam has no adaptive time step
  double dt = c.openfoam.max_courant * h / u;
  if (c.time.max_dt > 0) dt = std::min(dt, c.time.max_dt);
  if (fc.options.mesh == FoamMesh::bodyfitted) {
    // The O-grid's smallest cells sit on the obstacle; start an order of magnitude below.
    const double wall = ogrid_sizes(c).wall;
    dt = std::min(dt, c.openfoam.max_courant * wall / u);
  }
  // A fixed step must land on every output time.
  if (piso_fixed) dt = c.time.output_interval / std::ceil(c.time.output_interval / dt - 1e-9);
  else dt *= 0.1;  // adjustTimeStep grows it to maxCo within a few steps

  FoamDictionary d;
  d.set("application", fc.solver);
  d.set("startFrom", "startTime").set("startTime", 0).set("stopAt", "endTime").set("endTime", c.time.end);
  d.set("deltaT", dt);
  d.set("writeControl", "adjustableRunTime").set("writeInterval", c.time.output_interval);
  d.set("purgeWrite", 0).set("writeFormat", c.openfoam.write_format).set("writePrecision", 10).set("writeCompression", "off");
  d.set("timeFormat", "general").set("timePrecision", 10).set("runTimeModifiable", "false");
  if (!piso_fixed) {
    d.set("adjustTimeStep", "yes").set("maxCo", c.openfoam.max_courant);
    if (c.time.max_dt > 0) d.set("maxDeltaT", c.time.max_dt);
  }
  FoamDictionary& functions = d.sub("functions");
  for (auto& o : c.obstacles) {
    Vec3d cofr = in_mesh(c, fc.mesh, o.center);
    FoamDictionary& f = functions.sub("forces_" + o.name);
    f.set("type", "forces").set("libs", foam::list({"\"libforces.so\""})).set("writeControl", "timeStep").set("writeInterval", 1);
    f.set("log", "false").set("patches", foam::list({o.name})).set("rho", "rhoInf").set("rhoInf", c.fluid.density);
    f.set("CofR", foam::vector(cofr));
    FoamDictionary& k = functions.sub("coefficients_" + o.name);
    k.set("type", "forceCoeffs").set("libs", foam::list({"\"libforces.so\""})).set("writeControl", "timeStep").set("writeInterval", 1);
    k.set("log", "false").set("patches", foam::list({o.name})).set("rho", "rhoInf").set("rhoInf", c.fluid.density);
    k.set("CofR", foam::vector(cofr)).set("liftDir", foam::vector({0, 1, 0})).set("dragDir", foam::vector({1, 0, 0}));
    k.set("pitchAxis", foam::vector({0, 0, 1})).set("magUInf", o.reference_velocity).set("lRef", o.reference_length);
    k.set("Aref", foam_reference_area(c, o, fc.mesh));
  }
  if (!c.probes.empty()) {
    FoamDictionary& p = functions.sub("probes");
    std::vector<FoamValue> points;
    for (auto& pr : c.probes) points.push_back(foam::vector(in_mesh(c, fc.mesh, pr.position)));
    p.set("type", "probes").set("libs", foam::list({"\"libsampling.so\""})).set("writeControl", "timeStep").set("writeInterval", 1);
    // cellPoint: the value at the probe point itself, not its cell's centre value.
    p.set("fields", foam::list({"U", "p"})).set("interpolationScheme", "cellPoint").set("probeLocations", foam::list(points, true));
  }
  FoamDictionary& w = functions.sub("vorticity");
  w.set("type", "vorticity").set("libs", foam::list({"\"libfieldFunctionObjects.so\""})).set("writeControl", "writeTime");
  return d;
}

FoamDictionary fv_schemes(const Case& c, const FoamCase& fc) {
  FoamDictionary d;
  d.sub("ddtSchemes").set("default", c.openfoam.time_scheme);
  d.sub("gradSchemes").set("default", "Gauss linear");
  auto& div = d.sub("divSchemes");
  div.set("default", "none");
  div.set("div(phi,U)", c.openfoam.convection == "linear" ? "Gauss linear" : "Gauss linearUpwind grad(U)");
  div.set("div((nuEff*dev2(T(grad(U)))))", "Gauss linear");
  d.sub("laplacianSchemes").set("default", "Gauss linear corrected");
  d.sub("interpolationSchemes").set("default", "linear");
  d.sub("snGradSchemes").set("default", "corrected");
  (void)fc;
  return d;
}

FoamDictionary fv_solution(const Case& c, const FoamCase& fc) {
  FoamDictionary d;
  auto& s = d.sub("solvers");
  s.sub("p").set("solver", "GAMG").set("smoother", "GaussSeidel").set("tolerance", 1e-7).set("relTol", 0.01);
  s.sub("pFinal").directive("$p;").set("relTol", 0);
  s.sub("\"(U|UFinal)\"").set("solver", "smoothSolver").set("smoother", "symGaussSeidel").set("tolerance", 1e-9).set("relTol", 0);
  // PISO: one outer corrector, two pressure correctors per step (pimpleFoam in PISO mode).
  auto& algo = d.sub(fc.solver == "icoFoam" ? "PISO" : "PIMPLE");
  algo.set("momentumPredictor", "yes").set("nOuterCorrectors", 1).set("nCorrectors", 2);
  // The O-grid's ring corners reach ~43 degrees non-orthogonality, right where the flow
  // separates: one extra loop makes the corrected laplacian implicit there.
  algo.set("nNonOrthogonalCorrectors", fc.options.mesh == FoamMesh::bodyfitted ? 1 : 0);
  // Without an outflow p is fixed only up to a constant: pin it in one cell.
  if (!has_outflow(c)) algo.set("pRefCell", 0).set("pRefValue", 0);
  return d;
}

// Through a temporary and checked (data_formats/file_write.hpp): a full disk is an error
// naming the file, never a truncated Allrun.
void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  write_text_file(file, text);
}

// This executable's path, for scripts that call mpapic back ("" if unknown). A binary
// relinked while it runs reads "... (deleted)": the path is what a later call will find.
std::string mpapic_executable() {
  std::error_code ec;
  std::string p = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) return "";
  const std::string deleted = " (deleted)";
  if (p.size() > deleted.size() && p.ends_with(deleted)) p.resize(p.size() - deleted.size());
  return p;
}

// A word for sh: as is when it holds only characters sh never reads specially.
std::string shell_quote(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || std::string("_./+-=:,@%").find(ch) != std::string::npos;
  });
  if (plain) return s;
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

}  // namespace

std::array<int, 3> subdomain_split(int np, const std::array<int, 3>& cells) {
  // Every n_x n_y n_z = np; the cost is the faces the cuts make: (n_a - 1) planes of
  // cells_b cells_c faces each. Ties go to the first found (the fewest parts along x).
  std::array<int, 3> best{np, 1, 1};
  double best_cost = -1;
  for (int nx = 1; nx <= np; ++nx) {
    if (np % nx) continue;
    for (int ny = 1; ny <= np / nx; ++ny) {
      if ((np / nx) % ny) continue;
      const int nz = np / nx / ny;
      const std::array<int, 3> n{nx, ny, nz};
      bool fits = true;
      for (int a = 0; a < 3; ++a) fits = fits && n[a] <= cells[a];
      if (!fits) continue;
      const double cost = double(nx - 1) * cells[1] * cells[2] + double(ny - 1) * cells[0] * cells[2] +
                          double(nz - 1) * cells[0] * cells[1];
      if (best_cost < 0 || cost < best_cost) {
        best_cost = cost;
        best = n;
      }
    }
  }
  return best;
}

bool scotch_works() {
  // Debian 12's libscotchDecomp.so is the dummy (it never calls SCOTCH): decomposePar would stop.
  for (const char* dir : {"/usr/lib", "/usr/lib/openfoam/lib", "/usr/lib/x86_64-linux-gnu"}) {
    std::ifstream in(fs::path(dir) / "libscotchDecomp.so", std::ios::binary);
    if (!in) continue;
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return bytes.find("SCOTCH_graphInit") != std::string::npos;
  }
  return false;
}

std::string decomposition_method(const std::string& configured) {
  if (configured != "auto") return configured;
  return scotch_works() ? "scotch" : "hierarchical";
}

namespace {

std::string allrun_text(const Case& c, const FoamCase& fc) {
  std::string s =
      "#!/bin/sh\n"
      "# Written by mpapic foam. Reruns this case by hand: mesh, fields, solver, forces.csv, probes.csv.\n"
      "cd \"${0%/*}\" || exit 1\n"
      "export WM_PROJECT_DIR=\"${WM_PROJECT_DIR:-/usr/share/openfoam}\"\n"
      "run() { log=$1; shift; echo \"Running $1 (log.$log)\"; \"$@\" > \"log.$log\" 2>&1 || { echo \"$1 failed, see log.$log\"; tail -n 20 \"log.$log\"; exit 1; }; }\n"
      "# The initial fields in 0.orig are for the final mesh: keep them out of subsetMesh's way.\n"
      "rm -rf 0 processor* postProcessing VTK forces.csv probes.csv\n";
  auto line = [&](const FoamStep& st) {
    std::string l = "run " + st.log + " ";
    if (st.parallel) l += "mpirun --allow-run-as-root --oversubscribe -np " + std::to_string(fc.options.np) + " ";
    l += st.utility;
    for (auto& a : st.args) l += " " + shell_quote(a);
    if (st.parallel) l += " -parallel";
    return l + "\n";
  };
  for (auto& st : fc.mesh_steps) s += line(st);
  s += "cp -r 0.orig 0\n";
  for (auto& st : fc.solve_steps) s += line(st);
  if (fc.options.np > 1 && !fc.options.reconstruct)
    s += "# The case stays decomposed (processor*/): mpapic compare and ParaView (case.foam, Case Type\n"
         "# \"Decomposed Case\") read it as it is. To reconstruct it anyway: reconstructPar\n";
  // forces.csv and probes.csv hold mpapic's columns and coefficients (data_formats/
  // force_coefficients.md): mpapic writes them, so the format has one writer.
  if (!c.obstacles.empty() || !c.probes.empty()) {
    s += "# forces.csv, probes.csv from postProcessing/ by mpapic (MPAPIC=/path/to/mpapic chooses it;\n"
         "# else the mpapic that wrote this case, else the one on PATH).\n"
         "mpapic=${MPAPIC:-" + shell_quote(mpapic_executable()) + "}\n"
         "[ -x \"$mpapic\" ] || mpapic=mpapic\n"
         "echo \"Running mpapic foam --csv-only (forces.csv, probes.csv)\"\n"
         "\"$mpapic\" foam case.toml --csv-only . --mesh " + std::string(fc.options.mesh == FoamMesh::matched ? "matched" : "bodyfitted") +
         " --quiet || { echo \"mpapic foam --csv-only failed\"; exit 1; }\n";
  }
  return s;
}

// Removes what Allrun makes (meshes, time directories, logs, postProcessing, VTK) and keeps
// what mpapic foam wrote (system/, constant/ dictionaries, 0.orig, the CSV files).
std::string allclean_text() {
  return "#!/bin/sh\n"
         "# Written by mpapic foam. Removes what Allrun makes; keeps the case itself (system/, constant/*Properties,\n"
         "# 0.orig with the initial fields, case.toml) and mpapic's files (forces.csv, probes.csv, foam_run.json).\n"
         "cd \"${0%/*}\" || exit 1\n"
         "for d in [0-9]* -[0-9]*; do\n"
         "  case \"$d\" in 0.orig|*[!0-9.e+-]*) continue ;; esac\n"
         "  [ -d \"$d\" ] && rm -rf \"$d\"\n"
         "done\n"
         "rm -rf processor* postProcessing VTK constant/polyMesh log.*\n";
}

}  // namespace

double velocity_scale(const Case& c) {
  double u = 0;
  if (c.inflow.given) u = std::max(u, c.inflow.max_velocity);
  for (auto& w : c.domain.wall_velocity) u = std::max(u, std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
  if (c.initial.type != InitialType::rest) {
    double amp = std::abs(c.initial.velocity);
    if (c.initial.type == InitialType::abc) amp = std::abs(c.initial.abc[0]) + std::abs(c.initial.abc[1]) + std::abs(c.initial.abc[2]);
    u = std::max(u, amp);
  }
  for (auto& o : c.obstacles) u = std::max(u, std::abs(o.angular_velocity) * (o.shape == ObstacleShape::box ? 0.5 * std::max({o.size[0], o.size[1], o.size[2]}) : o.radius));
  return u > 0 ? u : 1.0;
}

double mid_plane_z(const Case& c, const MeshPlan& m) { return c.domain.dim == 2 ? 0.5 * m.thickness : 0.0; }

void check_foam_case(const Case& c, const FoamOptions& options) {
  check_mesh_mode(c, options.mesh);
  if (options.np < 1) throw CaseError("--np: expected an integer >= 1, got " + std::to_string(options.np));
  // OpenFOAM's patch names are words: a name with spaces or braces cannot be a patch.
  for (std::size_t i = 0; i < c.obstacles.size(); ++i) {
    const std::string& n = c.obstacles[i].name;
    bool ok = !n.empty() && std::all_of(n.begin(), n.end(), [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; });
    for (const char* side : side_names) ok = ok && n != side;
    ok = ok && n != front_and_back;
    if (!ok)
      throw CaseError(c.source.string() + ": obstacle[" + std::to_string(i) + "].name: expected a word of letters, digits and _ "
                      "that is not a side name (it names the OpenFOAM patch), got \"" + n + "\"");
    for (std::size_t j = 0; j < i; ++j)
      if (c.obstacles[j].name == n)
        throw CaseError(c.source.string() + ": obstacle[" + std::to_string(i) + "].name: expected a name no other obstacle has, got \"" + n + "\"");
  }
  if (c.openfoam.solver == "icoFoam" && c.fluid.gravity != Vec3d{0, 0, 0})
    throw CaseError(c.source.string() + ": fluid.gravity: icoFoam has no body force; expected zeros or openfoam.solver = \"pimpleFoam\"");
}

FoamCase plan_foam_case(const Case& c, const FoamOptions& options, const fs::path& dir) {
  check_foam_case(c, options);
  FoamCase fc;
  fc.dir = fs::absolute(dir);  // utilities run with the case as their cwd
  fc.options = options;
  fc.solver = c.openfoam.solver;
  fc.mesh = plan_mesh(c, options.mesh);
  fc.mesh_steps.push_back({"blockMesh", {}, "blockMesh"});
  for (auto& cut : fc.mesh.cuts) {
    fc.mesh_steps.push_back({"topoSet", {"-dict", "system/topoSetDict." + cut.obstacle}, "topoSet." + cut.obstacle});
    fc.mesh_steps.push_back({"subsetMesh", {"fluid", "-patch", cut.obstacle, "-overwrite"}, "subsetMesh." + cut.obstacle});
  }
  if (fc.mesh.uses_snappy) fc.mesh_steps.push_back({"snappyHexMesh", {"-overwrite"}, "snappyHexMesh"});
  fc.mesh_steps.push_back({"checkMesh", {}, "checkMesh"});
  if (options.np > 1) fc.solve_steps.push_back({"decomposePar", {"-force"}, "decomposePar"});
  fc.solve_steps.push_back({fc.solver, {}, fc.solver, options.np > 1});
  if (options.np > 1 && options.reconstruct) fc.solve_steps.push_back({"reconstructPar", {}, "reconstructPar"});
  if (options.vtk) fc.solve_steps.push_back({"foamToVTK", {"-fields", "(U p vorticity)"}, "foamToVTK"});
  return fc;
}

FoamCase write_foam_case(const Case& c, const FoamOptions& options, const fs::path& dir) {
  FoamCase fc = plan_foam_case(c, options, dir);
  fs::create_directories(dir / "system");
  fs::create_directories(dir / "constant");

  write_foam_file(dir / "system/blockMeshDict", "dictionary", "blockMeshDict", fc.mesh.block_mesh, "system");
  if (fc.mesh.uses_snappy)
    write_foam_file(dir / "system/snappyHexMeshDict", "dictionary", "snappyHexMeshDict", fc.mesh.snappy, "system");
  for (auto& cut : fc.mesh.cuts) {
    std::string dict = "topoSetDict." + cut.obstacle;
    write_foam_file(dir / "system" / dict, "dictionary", dict, cut.topo_set, "system");
  }

  write_foam_file(dir / "system/controlDict", "dictionary", "controlDict", control_dict(c, fc), "system");
  write_foam_file(dir / "system/fvSchemes", "dictionary", "fvSchemes", fv_schemes(c, fc), "system");
  write_foam_file(dir / "system/fvSolution", "dictionary", "fvSolution", fv_solution(c, fc), "system");
  FoamDictionary decompose;
  const std::string method = decomposition_method(c.openfoam.decomposition);
  decompose.set("numberOfSubdomains", options.np).set("method", method);
  if (method == "simple") {
    int longest = 0;
    for (int a = 1; a < c.domain.dim; ++a)
      if (c.domain.size[a] > c.domain.size[longest]) longest = a;
    std::array<int, 3> split{1, 1, 1};
    split[longest] = options.np;
    decompose.sub("simpleCoeffs").set("n", foam::list({split[0], split[1], split[2]})).set("delta", 0.001);
  } else if (method == "hierarchical") {
    std::array<int, 3> cells{1, 1, 1};
    for (int a = 0; a < c.domain.dim; ++a) cells[a] = c.domain.cells[a];
    const auto split = subdomain_split(options.np, cells);
    decompose.sub("hierarchicalCoeffs").set("n", foam::list({split[0], split[1], split[2]})).set("delta", 0.001).set("order", "xyz");
  }
  write_foam_file(dir / "system/decomposeParDict", "dictionary", "decomposeParDict", decompose, "system");

  FoamDictionary transport;
  transport.set("transportModel", "Newtonian").set("nu", foam::dimensioned(dim_viscosity, c.fluid.nu));
  write_foam_file(dir / "constant/transportProperties", "dictionary", "transportProperties", transport, "constant");
  FoamDictionary turbulence;
  turbulence.set("simulationType", "laminar");
  write_foam_file(dir / "constant/turbulenceProperties", "dictionary", "turbulenceProperties", turbulence, "constant");
  if (c.fluid.gravity != Vec3d{0, 0, 0}) {
    FoamDictionary g;
    g.set("dimensions", foam::dimensions({0, 1, -2, 0, 0, 0, 0})).set("value", foam::vector(c.fluid.gravity));
    write_foam_file(dir / "constant/g", "uniformDimensionedVectorField", "g", g, "constant");
  }

  // The case as loaded (after --set), for Allrun's `mpapic foam case.toml --csv-only .`.
  write_text(dir / "case.toml", c.resolved_toml);
  write_text(dir / "Allrun", allrun_text(c, fc));
  write_text(dir / "Allclean", allclean_text());
  for (auto f : {"Allrun", "Allclean"})
    fs::permissions(dir / f, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  // ParaView's built-in OpenFOAM reader opens a case through an empty file named *.foam.
  write_text(dir / "case.foam", "");
  return fc;
}

void write_initial_fields(const Case& c, const FoamCase& fc, const FoamFieldValues& centres) {
  const auto& d = c.domain;
  auto flat = [&](Vec3d x) {
    if (d.dim == 2) x[2] = 0;  // the case's 2D functions live in the plane
    return x;
  };
  // (snappyHexMesh decides its own cell count: fc.mesh.cells is 0 then)
  if (fc.mesh.cells != 0 && centres.internal.size() != fc.mesh.cells)
    throw std::runtime_error("the mesh has " + std::to_string(centres.internal.size()) + " cells, the generator planned " +
                             std::to_string(fc.mesh.cells));
  std::vector<Vec3d> u0;
  u0.reserve(centres.internal.size());
  for (auto& x : centres.internal) u0.push_back(initial_velocity(c, flat(x)));

  FoamDictionary U, p;
  U.set("dimensions", foam::dimensions(dim_velocity)).set("internalField", foam::vector_field(u0));
  p.set("dimensions", foam::dimensions(dim_kinematic_pressure)).set("internalField", foam::uniform(FoamValue(0.0)));
  auto& ub = U.sub("boundaryField");
  auto& pb = p.sub("boundaryField");
  for (int s = 0; s < 2 * d.dim; ++s) {
    auto& up = ub.sub(side_names[s]);
    auto& pp = pb.sub(side_names[s]);
    switch (d.boundary[s]) {
      case SideType::periodic:
        up.set("type", "cyclic");
        pp.set("type", "cyclic");
        break;
      case SideType::no_slip: {
        const Vec3d& w = d.wall_velocity[s];
        if (w == Vec3d{0, 0, 0}) up.set("type", "noSlip");
        else up.set("type", "fixedValue").set("value", foam::uniform(foam::vector(w)));
        pp.set("type", "zeroGradient");
        break;
      }
      case SideType::free_slip:
        up.set("type", "slip");
        pp.set("type", "zeroGradient");
        break;
      case SideType::inflow: {
        auto it = centres.patches.find(side_names[s]);
        if (it == centres.patches.end()) throw std::runtime_error(std::string("no face centres for patch ") + side_names[s]);
        std::vector<Vec3d> v;
        for (auto& x : it->second) v.push_back(inflow_velocity(c, s, flat(x)));
        up.set("type", "fixedValue").set("value", foam::vector_field(v));
        pp.set("type", "zeroGradient");
        break;
      }
      case SideType::outflow:
        up.set("type", "inletOutlet").set("inletValue", foam::uniform(foam::vector({0, 0, 0}))).set("value", foam::uniform(foam::vector({0, 0, 0})));
        pp.set("type", "fixedValue").set("value", foam::uniform(FoamValue(0.0)));
        break;
    }
  }
  if (d.dim == 2) {
    ub.sub(front_and_back).set("type", "empty");
    pb.sub(front_and_back).set("type", "empty");
  }
  for (auto& o : c.obstacles) {
    auto& up = ub.sub(o.name);
    if (o.angular_velocity != 0) {
      up.set("type", "rotatingWallVelocity").set("origin", foam::vector(in_mesh(c, fc.mesh, o.center)));
      up.set("axis", foam::vector(o.axis)).set("omega", o.angular_velocity).set("value", foam::uniform(foam::vector({0, 0, 0})));
    } else {
      up.set("type", "noSlip");
    }
    pb.sub(o.name).set("type", "zeroGradient");
  }
  for (const char* dir : {"0.orig", "0"}) {
    write_foam_file(fc.dir / dir / "U", "volVectorField", "U", U, dir);
    write_foam_file(fc.dir / dir / "p", "volScalarField", "p", p, dir);
  }
}

}  // namespace mpapic::openfoam
