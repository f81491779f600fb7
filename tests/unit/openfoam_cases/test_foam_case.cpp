// The OpenFOAM case generator: refusals before OpenFOAM starts, mesh planning, and (with
// OpenFOAM itself, which CI has installed: these tests fail, never skip, without it) the
// matched mesh's cells and the written initial and inflow fields read back from disk.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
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
FoamFieldValues build_mesh(FoamCase& fc) {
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

TEST(FoamCaseChecks, Bodyfitted3DNeedsOneZCylinderOrOneSphere) {
  // A cylinder along x cannot be the extruded O-grid: the axis is named.
  std::string m = message_of([] { check_foam_case(shipped("channel_3d", {"obstacle.0.axis=[1.0, 0.0, 0.0]",
                                                                        "obstacle.0.center=[0.5, 0.2, 0.205]"}),
                                                  {FoamMesh::bodyfitted, 1}); });
  EXPECT_NE(m.find("obstacle[0].axis"), std::string::npos) << m;
  // A box has no body-fitted mesh in 3D.
  const Case tg = shipped("taylor_green_3d", {"domain.cells=[10, 10, 10]"});
  m = message_of([&] {
    check_foam_case(parse_case(tg.resolved_toml + "\n[[obstacle]]\nname = \"block\"\nshape = \"box\"\ncenter = [3.0, 3.0, 3.0]\n"
                                                  "size = [1.0, 1.0, 1.0]\n", "tg3d_box.toml"),
                    {FoamMesh::bodyfitted, 1});
  });
  EXPECT_NE(m.find("openfoam.mesh"), std::string::npos) << m;
  EXPECT_NE(m.find("\"sphere\""), std::string::npos) << m;
  // A sphere one cell from a side leaves snappy no room.
  m = message_of([] { check_foam_case(shipped("vortex_sheet_3d", {"obstacle.0.center=[1.0, 0.17, 0.5]"}), {FoamMesh::bodyfitted, 1}); });
  EXPECT_NE(m.find("obstacle[0].center"), std::string::npos) << m;
  EXPECT_NO_THROW(check_foam_case(shipped("channel_3d"), {FoamMesh::bodyfitted, 1}));
  EXPECT_NO_THROW(check_foam_case(shipped("vortex_sheet_3d"), {FoamMesh::bodyfitted, 1}));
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

// The 3D O-grid is the 2D one extruded in layers of the O-grid box's cell size through the
// channel, with walls (not an empty pair) on the z sides.
TEST(FoamMesh, BodyfittedChannel3DIsThe2DOgridExtrudedInZ) {
  Case c3 = shipped("channel_3d");
  MeshPlan m3 = plan_mesh(c3, FoamMesh::bodyfitted);
  Case c2 = shipped("channel_2d", {"domain.size=[2.46, 0.41]", "domain.cells=[192, 32]", "obstacle.0.center=[0.5, 0.2]",
                                   "openfoam.obstacle_faces=64"});
  MeshPlan m2 = plan_mesh(c2, FoamMesh::bodyfitted);
  const double ds = 2 * 0.1 / (64 / 4);  // O-grid box of half-width 2R, 16 cells per side
  const std::size_t nz = static_cast<std::size_t>(std::lround(0.41 / ds));
  EXPECT_EQ(m3.cells, m2.cells * nz);
  EXPECT_EQ(m3.thickness, 0.0);
  EXPECT_EQ(std::count(m3.patches.begin(), m3.patches.end(), front_and_back), 0);
  for (const char* side : {"z_min", "z_max"}) EXPECT_EQ(std::count(m3.patches.begin(), m3.patches.end(), side), 1) << side;
}

// far_field = "grid" (vortex_sheet_2d ships it): away from the disc the reference has the
// case grid's cells at any resolution, so a resolution study refines both solvers alike.
TEST(FoamMesh, FarFieldAtTheGridFollowsDomainCells) {
  std::size_t previous = 0;
  for (int n : {64, 128, 256}) {
    const Case c = shipped("vortex_sheet_2d", {"domain.cells=[" + std::to_string(2 * n) + ", " + std::to_string(n) + "]"});
    ASSERT_TRUE(c.openfoam.far_field_at_grid);
    const double h = c.domain.h();
    const OgridSizes s = ogrid_sizes(c);
    // O-grid box half-width 2R = 0.2: the fewest arc cells with box cells <= h.
    EXPECT_EQ(s.faces, 4 * static_cast<int>(std::ceil(0.4 / h))) << n;
    EXPECT_LE(s.box, h * (1 + 1e-12)) << n;
    EXPECT_GT(s.box, h * (1 - 4.0 / s.faces)) << n;
    EXPECT_DOUBLE_EQ(s.far, h) << n;
    const MeshPlan m = plan_mesh(c, FoamMesh::bodyfitted);
    // The box of 2 x 1 in cells of h, plus the ring's radial grading: 1-1.3 x the grid's cells.
    const double grid_cells = 2.0 / h * (1.0 / h);
    EXPECT_GT(m.cells, 1.0 * grid_cells) << n;
    EXPECT_LT(m.cells, 1.3 * grid_cells) << n;
    if (previous) EXPECT_NEAR(static_cast<double>(m.cells) / previous, 4.0, 0.4) << n;
    previous = m.cells;
  }
  // One source for each size: an explicit face count or far cell is refused, naming the key.
  std::string m = message_of([] { shipped("vortex_sheet_2d", {"openfoam.obstacle_faces=64"}); });
  EXPECT_NE(m.find("openfoam.obstacle_faces"), std::string::npos) << m;
  EXPECT_NE(m.find("far_field"), std::string::npos) << m;
  m = message_of([] { shipped("vortex_sheet_2d", {"openfoam.far_cell=0.01"}); });
  EXPECT_NE(m.find("openfoam.far_cell"), std::string::npos) << m;
  EXPECT_NO_THROW(shipped("vortex_sheet_2d", {"openfoam.far_field=\"graded\"", "openfoam.obstacle_faces=64"}));
  // The sphere's snappy background is the case grid already.
  m = message_of([] { check_foam_case(shipped("vortex_sheet_3d", {"openfoam.far_field=\"grid\""}), {FoamMesh::bodyfitted, 1}); });
  EXPECT_NE(m.find("openfoam.far_field"), std::string::npos) << m;
}

TEST(FoamMesh, SnappySphereRefinesToPutObstacleFacesAroundTheEquator) {
  // R = 0.15, h = 1/32: 30.2 cells around at level 0; 100 asked -> level 2 (121).
  Case c = shipped("vortex_sheet_3d", {"openfoam.mesh=\"bodyfitted\"", "openfoam.obstacle_faces=100"});
  MeshPlan m = plan_mesh(c, FoamMesh::bodyfitted);
  ASSERT_TRUE(m.uses_snappy);
  EXPECT_EQ(m.cells, 0u);
  EXPECT_EQ(sphere_refinement_level(c, c.obstacles[0]), 2);
  EXPECT_EQ(sphere_refinement_level(shipped("vortex_sheet_3d", {"openfoam.obstacle_faces=28"}), c.obstacles[0]), 0);
  EXPECT_EQ(sphere_refinement_level(shipped("vortex_sheet_3d", {"openfoam.obstacle_faces=4096"}), c.obstacles[0]), max_sphere_level);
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
  FoamFieldValues C = build_mesh(fc);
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
  // With writeFormat binary OpenFOAM writes the centres (0/C) as raw doubles; `mpapic
  // foam` could not read them back and stopped.
  expect_matched_mesh_is_fluid_cells(shipped("vortex_sheet_2d", {"domain.cells=[48, 24]", "openfoam.write_format=\"binary\""}),
                                     "matched_disc_binary");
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
  FoamFieldValues C = build_mesh(fc);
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
  Case b = shipped("vortex_sheet_2d", {"domain.cells=[32, 16]", "initial.perturbation=0.1"});
  expect_initial_field_is_analytic(b, FoamMesh::bodyfitted, "sheet_bodyfitted");
}

// The inflow patch carries the parabolic profile at its face centres (U_max 4 s (1 - s)):
// mean 2/3 U_max over the channel, zero at the walls.
TEST(FoamOpenFoam, InflowPatchIsTheParabolicProfileAtFaceCentres) {
  for (FoamMesh mesh : {FoamMesh::matched, FoamMesh::bodyfitted}) {
    // A short channel keeps the test quick; the profile only depends on the inflow side.
    Case c = shipped("channel_2d", {"domain.size=[0.82, 0.41]", "domain.cells=[40, 20]", "openfoam.obstacle_faces=32"});
    FoamCase fc = write_foam_case(c, {mesh, 1}, scratch(mesh == FoamMesh::matched ? "inflow_m" : "inflow_b"));
    FoamFieldValues C = build_mesh(fc);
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

// The extruded O-grid passes checkMesh, has the planned cells, the cylinder's faces on the
// circle (a face centre lies R cos(pi/N) from the axis, N faces around) in every z layer,
// and the 3D product inflow profile 16 Um s (1 - s) t (1 - t) at its inflow face centres.
TEST(FoamOpenFoam, ExtrudedOgridPassesCheckMeshWithTheCylinderOnItsFaces) {
  Case c = shipped("channel_3d", {"domain.cells=[48, 8, 8]", "openfoam.obstacle_faces=16"});
  FoamCase fc = write_foam_case(c, {FoamMesh::bodyfitted, 1}, scratch("ogrid3d"));
  FoamFieldValues C = build_mesh(fc);  // throws if checkMesh reports a failed check
  EXPECT_EQ(C.internal.size(), fc.mesh.cells);
  const double R = 0.05, N = 16;
  const auto& wall = C.patches.at("cylinder");
  const std::size_t nz = static_cast<std::size_t>(std::lround(0.41 / (0.2 / 4)));
  EXPECT_EQ(wall.size(), 16 * nz);
  for (auto& x : wall) {
    const double r = std::hypot(x[0] - 0.5, x[1] - 0.2);
    EXPECT_GT(r, R * std::cos(std::numbers::pi / N) * (1 - 1e-6));
    EXPECT_LE(r, R * (1 + 1e-9));
    EXPECT_GT(x[2], 0.0);
    EXPECT_LT(x[2], 0.41);
  }
  for (auto [side, z] : {std::pair{"z_min", 0.0}, {"z_max", 0.41}})
    for (auto& x : C.patches.at(side)) ASSERT_NEAR(x[2], z, 1e-9) << side;
  write_initial_fields(c, fc, C);
  FoamFieldValues U = read_foam_field(fc.dir / "0/U");
  const auto& faces = C.patches.at("x_min");
  const auto& values = U.patches.at("x_min");
  ASSERT_EQ(faces.size(), values.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const double s = faces[i][1] / 0.41, t = faces[i][2] / 0.41;
    EXPECT_NEAR(values[i][0], 0.45 * 16 * s * (1 - s) * t * (1 - t), 1e-8);
  }
}

// snappyHexMesh on the searchableSphere: checkMesh passes, no cell centre inside the sphere,
// the sphere's faces lie on it, and the prism layers were added (snappy's own summary).
TEST(FoamOpenFoam, SnappySpherePassesCheckMeshWithLayers) {
  Case c = shipped("vortex_sheet_3d", {"domain.cells=[32, 16, 16]", "openfoam.obstacle_faces=32"});
  FoamCase fc = write_foam_case(c, {FoamMesh::bodyfitted, 1}, scratch("snappy_sphere"));
  FoamFieldValues C = build_mesh(fc);
  const Vec3d centre{1.0, 0.5, 0.5};
  const double R = 0.15;
  auto distance = [&](const Vec3d& x) { return std::hypot(x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]); };
  for (auto& x : C.internal) ASSERT_GT(distance(x), R) << x[0] << " " << x[1] << " " << x[2];
  const auto& wall = C.patches.at("sphere");
  ASSERT_GT(wall.size(), 100u);
  ASSERT_EQ(sphere_refinement_level(c, c.obstacles[0]), 2);  // 2 pi R / h = 15: 30 at level 1, 60 >= 32 at level 2
  const double h2 = c.domain.h() / 4;
  for (auto& x : wall) EXPECT_NEAR(distance(x), R, 0.1 * h2);
  // "sphere <faces> <layers> <thickness> <%>" in the layer summary: most faces got all 3.
  std::ifstream log(fc.dir / "log.snappyHexMesh");
  double layers = -1;
  for (std::string line; std::getline(log, line);) {
    std::istringstream w(line);
    std::string name;
    double faces = 0, n = 0;
    if (w >> name >> faces >> n && name == "sphere") layers = n;
  }
  EXPECT_GT(layers, 2.0) << "average layers on the sphere";
  write_initial_fields(c, fc, C);  // the rotating wall on the snapped patch
  std::ifstream u(fc.dir / "0/U");
  std::string text((std::istreambuf_iterator<char>(u)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("rotatingWallVelocity"), std::string::npos);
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
