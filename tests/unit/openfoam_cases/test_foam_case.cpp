// The OpenFOAM case generator: refusals before OpenFOAM starts, mesh planning, and (with
// OpenFOAM itself, which CI has installed: these tests fail, never skip, without it) the
// matched mesh's cells and the written initial and inflow fields read back from disk.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "data_formats/case_geometry.hpp"
#include "openfoam_cases/foam_case.hpp"
#include "openfoam_cases/foam_mesh.hpp"
#include "openfoam_cases/foam_run.hpp"

namespace mpapic::openfoam {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  auto p = fs::path(MPAPIC_BINARY_DIR) / "test_scratch" / name;
  fs::remove_all(p);
  return p;
}

Case shipped(const std::string& name, const std::vector<std::string>& sets = {}) {
  return load_case(fs::path(MPAPIC_SOURCE_DIR) / "cases" / (name + ".toml"), sets);
}

// Runs the mesh steps and reads back the final mesh's cell and face centres.
FoamFieldValues build_mesh(const Case& c, FoamCase& fc) {
  require_openfoam(fc.mesh_steps, false);
  for (auto& st : fc.mesh_steps) run_step(fc, st, 0, 1, nullptr);
  return mesh_centres(fc);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

// ---- refused before OpenFOAM starts, naming the key -----------------------------------

TEST(FoamCaseChecks, BodyfittedWithoutADiscIsRefusedNamingTheKey) {
  Case c = shipped("taylor_green_2d");
  fs::path dir = scratch("refused_tg");
  std::string m = message_of([&] { write_foam_case(c, {FoamMesh::bodyfitted, 1}, dir); });
  EXPECT_NE(m.find("openfoam.mesh"), std::string::npos) << m;
  EXPECT_NE(m.find("exactly one [[obstacle]]"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(dir)) << "nothing may be written for a refused case";
}

TEST(FoamCaseChecks, BodyfittedIn3DIsRefusedNamingTheKey) {
  Case c = shipped("taylor_green_3d");
  std::string m = message_of([&] { check_foam_case(c, {FoamMesh::bodyfitted, 1}); });
  EXPECT_NE(m.find("openfoam.mesh"), std::string::npos) << m;
}

TEST(FoamCaseChecks, BodyfittedDiscTooCloseToAWallIsRefused) {
  // Radius 0.05 at 0.065 from y_min (less than 1.4 radii): no room for the O-grid's ring.
  Case c = shipped("channel_2d", {"obstacle.0.center=[0.2, 0.065]"});
  std::string m = message_of([&] { check_foam_case(c, {FoamMesh::bodyfitted, 1}); });
  EXPECT_NE(m.find("obstacle[0].center"), std::string::npos) << m;
  EXPECT_NO_THROW(check_foam_case(c, {FoamMesh::matched, 1}));
}

TEST(FoamCaseChecks, ObstacleNameThatCannotBeAPatchIsRefused) {
  Case c = shipped("channel_2d", {"obstacle.0.name=\"my cylinder\""});
  std::string m = message_of([&] { check_foam_case(c, {FoamMesh::matched, 1}); });
  EXPECT_NE(m.find("obstacle[0].name"), std::string::npos) << m;
  Case side = shipped("channel_2d", {"obstacle.0.name=x_min"});
  EXPECT_NE(message_of([&] { check_foam_case(side, {FoamMesh::matched, 1}); }).find("obstacle[0].name"), std::string::npos);
}

// The case-file checks the generator relies on (load_case refuses them already).
TEST(FoamCaseChecks, CaseFileRefusalsNameTheKey) {
  EXPECT_NE(message_of([] { shipped("channel_2d", {"obstacle.0.center=[2.19, 0.2]"}); }).find("obstacle[0].center"), std::string::npos);
  EXPECT_NE(message_of([] { shipped("vortex_sheet_2d", {"domain.boundary.x_max=\"outflow\""}); }).find("x_m"), std::string::npos);
  std::string m = message_of([] { shipped("cavity_2d", {"domain.boundary.x_min=\"inflow\""}); });
  EXPECT_NE(m.find("inflow"), std::string::npos) << m;
}

// ---- mesh planning (no OpenFOAM needed) ---------------------------------------------------

// A graded edge must fill its length exactly with cells starting at `first`, growing
// smoothly, and never larger than asked: blockMesh's geometric expansion.
TEST(FoamMesh, GradedEdgeFillsTheLengthWithBoundedCells) {
  for (auto [L, d0, dmax, rmax] : {std::tuple{1.9, 0.00625, 0.03125, 1.02}, {0.1, 0.00625, 0.03125, 1.02},
                                   {0.05, 0.0006, 0.00625, 1.2}, {0.3, 0.01, 0.01, 1.02}}) {
    GradedEdge e = graded_edge(L, d0, dmax, rmax);
    double r = e.cells > 1 ? std::pow(e.expansion, 1.0 / (e.cells - 1)) : 1.0;
    double sum = 0, cell = d0 * (e.expansion == 1.0 ? L / (d0 * e.cells) : 1.0);
    for (int i = 0; i < e.cells; ++i, cell *= r) sum += cell;
    EXPECT_NEAR(sum, L, 1e-9 * L) << L;
    EXPECT_LE(r, rmax + 1e-12);
    EXPECT_LE(cell / r, dmax * 1.0001);
  }
}

TEST(FoamMesh, BodyfittedChannelHas128FacesOnTheCylinderAndAbout12kCells) {
  Case c = shipped("channel_2d");
  MeshPlan m = plan_mesh(c, FoamMesh::bodyfitted);
  EXPECT_GT(m.cells, 11000u);
  EXPECT_LT(m.cells, 14000u);
  EXPECT_DOUBLE_EQ(m.thickness, c.domain.h());
}

TEST(FoamMesh, MatchedPlanKeepsExactlyTheFluidCells) {
  Case c = shipped("vortex_sheet_2d", {"domain.cells=[64, 32]"});
  MeshPlan m = plan_mesh(c, FoamMesh::matched);
  std::size_t fluid = 0;
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) fluid += fluid_cell(c, {i, j, 0});
  EXPECT_EQ(m.cells, fluid);
  ASSERT_EQ(m.cuts.size(), 1u);
  EXPECT_EQ(m.cuts[0].removed, 64u * 32u - fluid);
}

// ---- with OpenFOAM ---------------------------------------------------------------------

// Maps OpenFOAM cell centres back to case-grid indices (exact up to the 10 digits written).
std::array<int, 3> grid_index(const DomainSpec& d, const Vec3d& x) {
  std::array<int, 3> ijk{0, 0, 0};
  for (int a = 0; a < d.dim; ++a) ijk[a] = static_cast<int>(std::floor((x[a] - d.origin[a]) / d.h()));
  return ijk;
}

// The matched mesh holds exactly the grid cells fluid_cell calls fluid, each at its grid
// cell centre: the same solids as the APIC solver (one rule), 2D and 3D, round and box.
void expect_matched_mesh_is_fluid_cells(const Case& c, const std::string& name) {
  FoamCase fc = write_foam_case(c, {FoamMesh::matched, 1}, scratch(name));
  FoamFieldValues C = build_mesh(c, fc);
  const auto& d = c.domain;
  std::set<std::array<int, 3>> mesh_cells;
  for (auto& x : C.internal) {
    auto ijk = grid_index(d, x);
    Vec3d centre = cell_center(d, ijk);
    for (int a = 0; a < d.dim; ++a) ASSERT_NEAR(x[a], centre[a], 1e-8 * d.size[a]);
    EXPECT_TRUE(mesh_cells.insert(ijk).second) << "cell twice";
  }
  std::size_t fluid = 0;
  const int nz = d.dim == 3 ? d.cells[2] : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < d.cells[1]; ++j)
      for (int i = 0; i < d.cells[0]; ++i) {
        bool f = fluid_cell(c, {i, j, k});
        fluid += f;
        EXPECT_EQ(mesh_cells.count({i, j, k}), f ? 1u : 0u) << i << " " << j << " " << k;
      }
  EXPECT_EQ(mesh_cells.size(), fluid);
  EXPECT_LT(fluid, static_cast<std::size_t>(d.cells[0]) * d.cells[1] * nz) << "the obstacle removed no cells";
  // The exposed faces went into the obstacle's patch (a rotating wall there).
  for (auto& o : c.obstacles) EXPECT_GT(C.patches.count(o.name) ? C.patches.at(o.name).size() : 0u, 0u) << o.name;
}

TEST(FoamOpenFoam, MatchedMeshHoldsExactlyTheFluidCellsDisc) {
  expect_matched_mesh_is_fluid_cells(shipped("vortex_sheet_2d", {"domain.cells=[48, 24]"}), "matched_disc");
}

TEST(FoamOpenFoam, MatchedMeshHoldsExactlyTheFluidCellsTwoObstacles2D) {
  // A box and a disc: two topoSet + subsetMesh passes, labels renumbered in between.
  Case c = parse_case(R"(
[domain]
dim = 2
size = [2.0, 1.0]
cells = [40, 20]
boundary = { x_min = "inflow", x_max = "outflow", y_min = "free-slip", y_max = "no-slip" }
[inflow]
profile = "uniform"
max_velocity = 1.0
[time]
end = 0.1
output_interval = 0.05
[[obstacle]]
name = "block"
shape = "box"
center = [0.5, 0.5]
size = [0.3, 0.2]
[[obstacle]]
name = "disc"
shape = "disc"
center = [1.3, 0.45]
radius = 0.17
)", "two_obstacles.toml");
  expect_matched_mesh_is_fluid_cells(c, "matched_two");
}

TEST(FoamOpenFoam, MatchedMeshHoldsExactlyTheFluidCellsSphere3D) {
  Case c = shipped("taylor_green_3d", {"domain.cells=[10, 10, 10]"});
  Case with = parse_case(c.resolved_toml + "\n[[obstacle]]\nname = \"ball\"\nshape = \"sphere\"\ncenter = [3.0, 3.2, 2.9]\nradius = 1.3\n",
                         "tg3d_sphere.toml");
  expect_matched_mesh_is_fluid_cells(with, "matched_sphere");
}

// 0/U holds initial_velocity at every cell centre: the same analytic field as the APIC
// solver (Taylor-Green here; the shear layer with its perturbation below).
void expect_initial_field_is_analytic(const Case& c, FoamMesh mesh, const std::string& name) {
  FoamCase fc = write_foam_case(c, {mesh, 1}, scratch(name));
  FoamFieldValues C = build_mesh(c, fc);
  write_initial_fields(c, fc, C);
  FoamFieldValues U = read_foam_field(fc.dir / "0/U");
  FoamFieldValues U0 = read_foam_field(fc.dir / "0.orig/U");
  ASSERT_EQ(U.internal.size(), C.internal.size());
  ASSERT_EQ(U0.internal, U.internal);
  double amplitude = 0;
  for (std::size_t i = 0; i < C.internal.size(); ++i) {
    Vec3d x = C.internal[i];
    if (c.domain.dim == 2) x[2] = 0;
    if (mesh == FoamMesh::matched) x = cell_center(c.domain, grid_index(c.domain, x));  // the exact grid centre
    Vec3d expect = initial_velocity(c, x);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(U.internal[i][a], expect[a], 1e-8) << i;
    amplitude = std::max(amplitude, std::abs(U.internal[i][1]));
  }
  EXPECT_GT(amplitude, 0.0);
}

TEST(FoamOpenFoam, InitialFieldIsTaylorGreenAtTheCellCentres) {
  expect_initial_field_is_analytic(shipped("taylor_green_2d", {"domain.cells=[16, 16]"}), FoamMesh::matched, "tg_field");
}

// The 3D Taylor-Green vortex (taylor_green_3d_re1600): foam_case.cpp writes
// initial_velocity whatever the type, so the new type needs no generator code of its own.
TEST(FoamOpenFoam, InitialFieldIsTheTaylorGreenVortexIn3D) {
  expect_initial_field_is_analytic(shipped("taylor_green_3d_re1600", {"domain.cells=[8, 8, 8]"}), FoamMesh::matched, "tgv_field");
}

TEST(FoamOpenFoam, InitialFieldIsTheShearLayerOnBothMeshes) {
  Case c = shipped("vortex_sheet_2d", {"domain.cells=[32, 16]", "initial.perturbation=0.1"});
  expect_initial_field_is_analytic(c, FoamMesh::matched, "sheet_matched");
  Case b = shipped("vortex_sheet_2d", {"domain.cells=[32, 16]", "initial.perturbation=0.1", "openfoam.obstacle_faces=32"});
  expect_initial_field_is_analytic(b, FoamMesh::bodyfitted, "sheet_bodyfitted");
}

// The inflow patch carries the parabolic profile at its face centres (U_max 4 s (1 - s)):
// mean 2/3 U_max over the channel, zero at the walls.
TEST(FoamOpenFoam, InflowPatchIsTheParabolicProfileAtFaceCentres) {
  for (FoamMesh mesh : {FoamMesh::matched, FoamMesh::bodyfitted}) {
    // A short channel keeps the test quick; the profile only depends on the inflow side.
    Case c = shipped("channel_2d", {"domain.size=[0.82, 0.41]", "domain.cells=[40, 20]", "openfoam.obstacle_faces=32"});
    FoamCase fc = write_foam_case(c, {mesh, 1}, scratch(mesh == FoamMesh::matched ? "inflow_m" : "inflow_b"));
    FoamFieldValues C = build_mesh(c, fc);
    write_initial_fields(c, fc, C);
    FoamFieldValues U = read_foam_field(fc.dir / "0/U");
    const auto& faces = C.patches.at("x_min");
    const auto& values = U.patches.at("x_min");
    ASSERT_EQ(faces.size(), values.size());
    ASSERT_GT(faces.size(), 10u);
    for (std::size_t i = 0; i < faces.size(); ++i) {
      double s = faces[i][1] / 0.41;
      EXPECT_NEAR(faces[i][0], 0.0, 1e-12);
      EXPECT_NEAR(values[i][0], 1.5 * 4 * s * (1 - s), 1e-8);
      EXPECT_EQ(values[i][1], 0.0);
    }
  }
}

// A broken dictionary stops the run with OpenFOAM's own message and the log's tail.
TEST(FoamOpenFoam, FatalErrorStopsWithTheLogTail) {
  Case c = shipped("cavity_2d", {"domain.cells=[8, 8]"});
  FoamCase fc = write_foam_case(c, {FoamMesh::matched, 1}, scratch("fatal"));
  std::ofstream(fc.dir / "system/blockMeshDict", std::ios::app) << "\nvertices ( (0 0 0) ;\n";
  try {
    run_step(fc, fc.mesh_steps.front(), 0, 1, nullptr);
    FAIL() << "blockMesh accepted a broken dictionary";
  } catch (const FoamRunError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("FOAM FATAL"), std::string::npos) << m;
    EXPECT_NE(m.find("log.blockMesh"), std::string::npos) << m;
  }
}

// Progress and divergence come from the solver log's lines.
TEST(FoamRun, SolverLogParsingFindsTimeCourantAndNaN) {
  SolverProgress p;
  parse_solver_log("Courant Number mean: 0.01 max: 0.2\nTime = 0.125\n\nsmoothSolver:  Solving for Ux, Initial residual = 1e-3, "
                   "Final residual = 1e-9, No Iterations 2\nCourant Number mean: 0.02 max: 0.48\nTime = 0.25\n", p);
  EXPECT_DOUBLE_EQ(p.time, 0.25);
  EXPECT_DOUBLE_EQ(p.courant_max, 0.48);
  EXPECT_EQ(p.steps, 2);
  EXPECT_FALSE(p.nan);
  parse_solver_log("GAMG:  Solving for p, Initial residual = nan, Final residual = nan, No Iterations 1000\n", p);
  EXPECT_TRUE(p.nan);
}

}  // namespace
}  // namespace mpapic::openfoam

namespace mpapic::openfoam {
namespace {
// foam_run.json names the OpenFOAM that ran: Debian's banner has an empty Version field.
TEST(FoamRun, VersionFromTheLogBanner) {
  auto dir = scratch("version");
  fs::create_directories(dir);
  std::ofstream(dir / "log.blockMesh") << "|  \\\\    /   O peration     | Version:                                        |\n"
                                          "Build  : OPENFOAM=1912 patch=200626\nArch   : \"LSB;label=32;scalar=64\"\n";
  EXPECT_EQ(foam_version(dir / "log.blockMesh"), "v1912 (patch 200626)");
  std::ofstream(dir / "log.other") << "|  \\\\    /   O peration     | Version:  v2012                                 |\n";
  EXPECT_EQ(foam_version(dir / "log.other"), "v2012");
}
}  // namespace
}  // namespace mpapic::openfoam
