// One force, two solvers: the same prescribed force on an obstacle must give the same c_D
// and c_L in the APIC solver's forces.csv (solver/run_loop.cpp writes append_force_values
// of the force per unit depth) and in OpenFOAM's (write_forces_csv from postProcessing's
// force.dat, whose 2D force is over the one-cell slab), and both must equal
// 2 F / (rho U^2 A) with A the body's reference area written out by hand here: D per unit
// depth in 2D, pi D^2 / 4 for a sphere, D times the channel height for a cylinder that
// spans it (Schaefer-Turek 3D), the frontal y-z face of a box. Before, OpenFOAM used L^2
// in 3D and the APIC solver L * span: a cylinder's c_D differed by span / L (4.1 for 3D-1Z).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "data_formats/force_coefficients.hpp"
#include "data_formats/time_series_csv.hpp"
#include "openfoam_cases/foam_case.hpp"
#include "openfoam_cases/foam_mesh.hpp"
#include "openfoam_cases/foam_run.hpp"

namespace mpapic::openfoam {
namespace {

namespace fs = std::filesystem;
constexpr double pi = std::numbers::pi;

struct Prescribed {
  std::string name, toml;
  Vec3d force;          // per unit depth in 2D
  double area;          // the reference area, by hand
  double density, speed;
};

// A postProcessing/forces_<o>/0/force.dat as OpenFOAM v1912 writes it: total, pressure and
// viscous parts, the total over the mesh (the slab in 2D).
void write_force_dat(const fs::path& dir, const std::string& obstacle, const Vec3d& total) {
  fs::create_directories(dir / "postProcessing" / ("forces_" + obstacle) / "0");
  std::ofstream f(dir / "postProcessing" / ("forces_" + obstacle) / "0" / "force.dat");
  f << "# Force\n# CofR                : (0 0 0)\n#\n"
    << "# Time                total_x total_y total_z pressure_x pressure_y pressure_z viscous_x viscous_y viscous_z\n";
  for (double t : {0.01, 0.02})
    f << t << "\t(" << total[0] << " " << total[1] << " " << total[2] << ")\t(0 0 0)\t(0 0 0)\n";
}

void expect_both_solvers_agree(const Prescribed& p) {
  SCOPED_TRACE(p.name);
  const Case c = parse_case(p.toml, p.name + ".toml");
  ASSERT_EQ(c.obstacles.size(), 1u);
  const ObstacleSpec& o = c.obstacles[0];
  const double q = 0.5 * p.density * p.speed * p.speed * p.area;
  EXPECT_NEAR(reference_area(c, o), p.area, 1e-12 * p.area);

  // APIC: the row solver/run_loop.cpp writes for this force.
  std::vector<double> apic;
  append_force_values(apic, c, o, p.force);
  ASSERT_EQ(apic.size(), forces_csv_columns(c).size());
  const double apic_cd = apic[c.domain.dim], apic_cl = apic[c.domain.dim + 1];
  EXPECT_NEAR(apic_cd, p.force[0] / q, 1e-12 * std::abs(p.force[0] / q));
  EXPECT_NEAR(apic_cl, p.force[1] / q, 1e-12 * std::abs(p.force[1] / q));

  // OpenFOAM: the same physical force in force.dat (over the slab in 2D) -> forces.csv.
  FoamCase fc;
  fc.dir = fs::path(MPAPIC_BINARY_DIR) / "test_scratch" / ("force_coefficients_" + p.name);
  fs::remove_all(fc.dir);
  fc.mesh = plan_mesh(c, FoamMesh::matched);
  const double depth = c.domain.dim == 2 ? fc.mesh.thickness : 1.0;
  ASSERT_GT(depth, 0);
  write_force_dat(fc.dir, o.name, {p.force[0] * depth, p.force[1] * depth, p.force[2] * depth});
  ASSERT_EQ(write_forces_csv(c, fc), 2u);
  const TimeSeriesTable t = read_time_series_csv(fc.dir / "forces.csv");
  EXPECT_EQ(t.columns, forces_csv_columns(c));
  const auto* cd = t.find(o.name + "_cd");
  const auto* cl = t.find(o.name + "_cl");
  const auto* fx = t.find(o.name + "_fx");
  ASSERT_TRUE(cd && cl && fx);
  EXPECT_NEAR((*fx)[1], p.force[0], 1e-12 * std::abs(p.force[0]));
  EXPECT_NEAR((*cd)[1], apic_cd, 1e-12 * std::abs(apic_cd));
  EXPECT_NEAR((*cl)[1], apic_cl, 1e-12 * std::abs(apic_cl));
}

TEST(ForceCoefficients, BothSolversGiveTheSameCoefficientsForTheSameForce2D) {
  // Schaefer-Turek 2D geometry: c_D = 2 F / (rho U^2 D) per unit depth.
  expect_both_solvers_agree({"disc_2d", R"(
[domain]
dim = 2
size = [2.2, 0.41]
cells = [220, 41]
boundary = { x_min = "inflow", x_max = "outflow", y_min = "no-slip", y_max = "no-slip" }
[inflow]
profile = "parabolic"
max_velocity = 1.5
[fluid]
density = 1.7
[time]
end = 0.02
output_interval = 0.01
[[obstacle]]
name = "cylinder"
shape = "disc"
center = [0.2, 0.2]
radius = 0.05
reference = { velocity = 1.0 }
)", {0.31, -0.0123, 0}, 0.1, 1.7, 1.0});
  expect_both_solvers_agree({"box_2d", R"(
[domain]
dim = 2
size = [2.0, 1.0]
cells = [40, 20]
boundary = { x_min = "inflow", x_max = "outflow", y_min = "free-slip", y_max = "free-slip" }
[inflow]
profile = "uniform"
max_velocity = 2.0
[time]
end = 0.02
output_interval = 0.01
[[obstacle]]
name = "plate"
shape = "box"
center = [0.6, 0.5]
size = [0.1, 0.3]
reference = { velocity = 2.0 }
)", {0.9, 0.05, 0}, 0.3, 1.0, 2.0});
}

TEST(ForceCoefficients, BothSolversGiveTheSameCoefficientsForTheSameForce3D) {
  // Schaefer-Turek 3D-1Z: a cylinder of D = 0.1 through a channel of height H = 0.41,
  // c_D = 2 F / (rho U_mean^2 D H), U_mean = 0.2.
  expect_both_solvers_agree({"cylinder_3d", R"(
[domain]
dim = 3
size = [2.46, 0.41, 0.41]
cells = [48, 8, 8]
boundary = { x_min = "inflow", x_max = "outflow", y_min = "no-slip", y_max = "no-slip", z_min = "no-slip", z_max = "no-slip" }
[inflow]
profile = "parabolic"
max_velocity = 0.45
[time]
end = 0.02
output_interval = 0.01
[[obstacle]]
name = "cylinder"
shape = "cylinder"
center = [0.5, 0.2, 0.205]
radius = 0.05
axis = [0, 0, 1]
reference = { velocity = 0.2 }
)", {0.0025, 0.0000038, 1e-7}, 0.1 * 0.41, 1.0, 0.2});
  // A sphere: its frontal disc, pi D^2 / 4 (the usual sphere drag, c_D ~ 24 / Re at low Re).
  expect_both_solvers_agree({"sphere_3d", R"(
[domain]
dim = 3
size = [4.0, 2.0, 2.0]
cells = [16, 8, 8]
boundary = { x_min = "periodic", x_max = "periodic", y_min = "free-slip", y_max = "free-slip", z_min = "periodic", z_max = "periodic" }
[fluid]
density = 0.5
[time]
end = 0.02
output_interval = 0.01
[[obstacle]]
name = "ball"
shape = "sphere"
center = [2.0, 1.0, 1.0]
radius = 0.3
reference = { velocity = 1.5 }
)", {0.12, 0.034, -0.002}, pi * 0.3 * 0.3, 0.5, 1.5});
  // A box: its face normal to the flow, y edge (the default L) times z edge.
  expect_both_solvers_agree({"box_3d", R"(
[domain]
dim = 3
size = [4.0, 2.0, 2.0]
cells = [16, 8, 8]
boundary = { x_min = "periodic", x_max = "periodic", y_min = "free-slip", y_max = "free-slip", z_min = "periodic", z_max = "periodic" }
[time]
end = 0.02
output_interval = 0.01
[[obstacle]]
name = "brick"
shape = "box"
center = [2.0, 1.0, 1.0]
size = [0.4, 0.5, 0.6]
)", {0.2, 0.01, 0}, 0.5 * 0.6, 1.0, 1.0});
}

}  // namespace
}  // namespace mpapic::openfoam

namespace mpapic::openfoam {
namespace {

// Without obstacle.reference.velocity the coefficients are scaled by the inflow's mean
// speed, so a user who doubles inflow.max_velocity keeps c_D = 2 F / (rho U_mean^2 A): the
// same force then gives a quarter of the coefficient. With U fixed at 1 (the old default)
// c_D would not change and this fails. The shipped channels' means are the Schaefer-Turek
// ones: 2/3 of 1.5 = 1 in 2D, 4/9 of 0.45 = 0.2 in 3D-1Z. forces.csv states the scale.
TEST(ForceCoefficients, TheDefaultScaleIsTheInflowsMean) {
  const fs::path cases = fs::path(MPAPIC_SOURCE_DIR) / "cases";
  const Case c2 = load_case(cases / "channel_2d.toml");
  const Case c3 = load_case(cases / "channel_3d.toml");
  EXPECT_FALSE(c2.obstacles[0].reference_velocity_given);
  EXPECT_NEAR(c2.obstacles[0].reference_velocity, 1.0, 1e-15);
  EXPECT_NEAR(c3.obstacles[0].reference_velocity, 0.2, 1e-15);
  const Case fast = load_case(cases / "channel_2d.toml", {"inflow.max_velocity=3.0"});
  EXPECT_NEAR(fast.obstacles[0].reference_velocity, 2.0, 1e-15);
  const Vec3d force{0.5, 0.1, 0};
  const double cd = force_coefficients(c2, c2.obstacles[0], force).drag;
  const double cd_fast = force_coefficients(fast, fast.obstacles[0], force).drag;
  EXPECT_NEAR(cd_fast / cd, 0.25, 1e-14);
  const Case uniform = load_case(cases / "channel_2d.toml", {"inflow.profile=\"uniform\""});
  EXPECT_NEAR(uniform.obstacles[0].reference_velocity, 1.5, 1e-15);
  // A given velocity is kept whatever the inflow.
  const Case fixed = load_case(cases / "channel_2d.toml", {"obstacle.0.reference.velocity=0.7", "inflow.max_velocity=3.0"});
  EXPECT_TRUE(fixed.obstacles[0].reference_velocity_given);
  EXPECT_EQ(fixed.obstacles[0].reference_velocity, 0.7);
  // No inflow: 1.
  const Case sheet = load_case(cases / "vortex_sheet_2d.toml", {"obstacle.0.reference={ length = 0.2 }"});
  EXPECT_EQ(sheet.obstacles[0].reference_velocity, 1.0);
  const std::string head = forces_csv_head(fast, forces_csv_columns(fast));
  EXPECT_NE(head.find("# cylinder: c_D, c_L = 2 F / (rho U^2 A) with U = 2 (the inflow's mean), L = 0.1, A = 0.1"),
            std::string::npos)
      << head;
  EXPECT_NE(head.find("\ntime,cylinder_fx"), std::string::npos) << head;
}

}  // namespace
}  // namespace mpapic::openfoam
