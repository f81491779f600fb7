// The control-volume force (solver/control_volume_force.md): the momentum balance of a box
// around a body, checked on exact flows, and against the surface force the solver writes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>

#include "data_formats/case_file.hpp"
#include "data_formats/time_series_csv.hpp"
#include "solver/control_volume_force.hpp"
#include "solver/run_loop.hpp"
#include "solver/simulation.hpp"

namespace {

using namespace mpapic;

// A 2D case on [0, 1]^2 with one disc at the centre; `extra` adds tables or overrides.
Case disc_box(int n, const std::string& boundary, double nu, const std::string& extra = "") {
  std::ostringstream s;
  s.precision(17);
  s << "[case]\nname = \"cv_test\"\n[domain]\ndim = 2\nsize = [1.0, 1.0]\ncells = [" << n << ", " << n << "]\n"
    << "boundary = " << boundary << "\n[fluid]\nnu = " << nu << "\n[micropolar]\nnu_t = 0.0\n"
    << "[time]\nend = 1.0\noutput_interval = 1.0\n"
    << "[[obstacle]]\nname = \"disc\"\nshape = \"disc\"\ncenter = [0.5, 0.5]\nradius = 0.2\n"
    << "reference = { velocity = 1.0, length = 0.4 }\n"
    << extra;
  return parse_case(s.str(), "cv_test");
}

const std::string closed = "{ x_min = \"no-slip\", x_max = \"no-slip\", y_min = \"no-slip\", y_max = \"no-slip\" }";
const std::string periodic = "{ x_min = \"periodic\", x_max = \"periodic\", y_min = \"periodic\", y_max = \"periodic\" }";

// Fills face velocity component a and a cell-centred pressure from functions of x.
template <class U, class P>
void fill(const GridShape<2>& g, FaceVelocity<2>& v, StaggeredField<2>& p, U u, P pressure) {
  for (int a = 0; a < 2; ++a)
    for (std::size_t l = 0; l < v[a].size(); ++l)
      v[a].data[l] = u(g.position(v[a].stagger, GridShape<2>::unlinear(v[a].dims, l)))[a];
  for (std::size_t l = 0; l < p.size(); ++l) p.data[l] = pressure(g.position(p.stagger, GridShape<2>::unlinear(p.dims, l)));
}

// Plane Poiseuille flow u = G/(2 nu) y (1 - y), p = -G x is a steady solution with no body:
// the box's pressure drop G L H and the shear on its top and bottom planes, nu |u''| L H,
// must cancel. The CV evaluation is exact for it (u quadratic, p linear): the sum vanishes
// to rounding, while either term alone, or a flipped viscous sign, leaves 2 G L H.
TEST(ControlVolumeForce, PoiseuilleFluxesCancel) {
  const double nu = 0.01, G = 0.3;
  const Case c = disc_box(40, closed, nu);
  const GridShape<2> g = case_grid<2>(c);
  ControlVolumeForce<2> cv(c, g);
  FaceVelocity<2> v = make_face_velocity<2>(g);
  Microrotation<2> w = make_microrotation<2>(g);
  StaggeredField<2> p(g, GridShape<2>::cell_staggering());
  fill(g, v, p, [&](const std::array<double, 2>& x) { return std::array<double, 2>{G / (2 * nu) * x[1] * (1 - x[1]), 0.0}; },
       [&](const std::array<double, 2>& x) { return -G * x[0]; });
  const Vec3d pressure = cv.flux(v, w, p, false, true, false)[0];
  const Vec3d shear = cv.flux(v, w, p, false, false, true)[0];
  const Vec3d all = cv.flux(v, w, p, true, true, true)[0];
  // The disc [0.3, 0.7]^2 grown by max(L/2, 3h) = 0.2: the box [0.1, 0.9]^2, L = H = 0.8.
  const double box = 0.8 * 0.8;
  EXPECT_NEAR(pressure[0], -G * box, 1e-12);  // oint p n_x = (p(x1) - p(x0)) H
  EXPECT_NEAR(shear[0], G * box, 1e-12);      // -nu oint du/dy n_y = -nu u'' L H
  EXPECT_NEAR(all[0], 0.0, 1e-12);
  EXPECT_NEAR(all[1], 0.0, 1e-12);
}

// Solid-body rotation u = Omega (-y, x) about the box centre with p = Omega^2 r^2 / 2 is a
// steady Euler solution: the momentum flux u u n through the box balances the pressure,
// which holds the fluid on its circles. The pressure's mean of two cells is second order
// (p quadratic): the sum must be O(h^2) of either term, which is O(Omega^2 L^3).
TEST(ControlVolumeForce, RigidRotationConvectionBalancesPressure) {
  const double omega = 2.0;
  const Case c = disc_box(40, closed, 0.0);
  const GridShape<2> g = case_grid<2>(c);
  ControlVolumeForce<2> cv(c, g);
  FaceVelocity<2> v = make_face_velocity<2>(g);
  Microrotation<2> w = make_microrotation<2>(g);
  StaggeredField<2> p(g, GridShape<2>::cell_staggering());
  // Centred off the box centre so that neither term vanishes by symmetry.
  const double xc = 0.3, yc = 0.6;
  fill(g, v, p, [&](const std::array<double, 2>& x) { return std::array<double, 2>{-omega * (x[1] - yc), omega * (x[0] - xc)}; },
       [&](const std::array<double, 2>& x) {
         return 0.5 * omega * omega * ((x[0] - xc) * (x[0] - xc) + (x[1] - yc) * (x[1] - yc));
       });
  const Vec3d convective = cv.flux(v, w, p, true, false, false)[0];
  const Vec3d pressure = cv.flux(v, w, p, false, true, false)[0];
  const Vec3d all = cv.flux(v, w, p, true, true, true)[0];
  for (int a = 0; a < 2; ++a) {
    EXPECT_GT(std::abs(pressure[a]), 0.1) << a;
    EXPECT_NEAR(convective[a], -pressure[a], 0.02 * std::abs(pressure[a])) << a;
    EXPECT_LT(std::abs(all[a]), 0.02 * std::abs(pressure[a])) << a;
  }
}

// Fluid at rest in a closed box under gravity around a disc: the pressure is hydrostatic
// and the force on the disc is the buoyancy -rho g pi R^2 (Archimedes). Both the surface
// force (pressure on the cut cells' closed faces) and the control-volume force must give
// it to 1 %; without the CV's g |V_fluid| term it would be -rho g |V_box|, 5 times larger,
// and with the fluid volume counted by cell centres 1.7 % off at this resolution.
TEST(ControlVolumeForce, ArchimedesBuoyancyBothWays) {
  const double g = -2.0, rho = 1.5;
  Case c = disc_box(64, closed, 0.0, "");
  c.fluid.gravity = {0.0, g, 0.0};
  c.fluid.density = rho;
  Simulation<2> s(c);
  StepReport r;
  for (int k = 0; k < 3; ++k) r = s.advance(0.01);
  const double buoyancy = -rho * g * std::numbers::pi * 0.2 * 0.2;
  ASSERT_EQ(r.force.size(), 1u);
  ASSERT_EQ(r.force_control_volume.size(), 1u);
  EXPECT_NEAR(r.force[0][1], buoyancy, 0.01 * buoyancy);
  EXPECT_NEAR(r.force_control_volume[0][1], buoyancy, 0.01 * buoyancy);
  EXPECT_NEAR(r.force[0][0], 0.0, 1e-3 * buoyancy);
  EXPECT_NEAR(r.force_control_volume[0][0], 0.0, 1e-3 * buoyancy);
}

// A 3D case on [0, 1]^3, no-slip walls at z = 0 and 1, with a cylinder along z through
// (0.5, 0.5) that spans the walls (Schaefer-Turek 3D-1Z's kind of body); `xy` the x and y
// sides.
Case wall_cylinder_3d(int n, const std::string& xy, double nu) {
  std::ostringstream s;
  s.precision(17);
  s << "[case]\nname = \"cv_test_3d\"\n[domain]\ndim = 3\nsize = [1.0, 1.0, 1.0]\ncells = [" << n << ", " << n << ", "
    << n << "]\nboundary = { " << xy << ", z_min = \"no-slip\", z_max = \"no-slip\" }\n[fluid]\nnu = " << nu
    << "\n[micropolar]\nnu_t = 0.0\n[time]\nend = 1.0\noutput_interval = 1.0\n"
    << "[[obstacle]]\nname = \"cylinder\"\nshape = \"cylinder\"\ncenter = [0.5, 0.5, 0.5]\nradius = 0.1\n"
    << "axis = [0.0, 0.0, 1.0]\nreference = { velocity = 1.0, length = 0.2 }\n";
  return parse_case(s.str(), "cv_test_3d");
}

// Plane Poiseuille flow between the z walls, u = G/(2 nu) z (1 - z), p = -G x, past a
// cylinder that spans them: the box reaches the walls, so their shear on the fluid,
// nu u'(wall) = G/2 on each, balances the pressure drop G L_x L_y L_z. The walls' term is
// the viscous solve's link nu u(h/2) / (h/2), first order: the sum is G L_x L_y h/2. A box
// kept a cell clear of the walls (and crossing the body there) misses the shear entirely.
TEST(ControlVolumeForce, WallShearJoinsTheBalanceWhereTheBoxReachesAWall) {
  const double nu = 0.01, G = 0.3;
  const int n = 20;
  const Case c = wall_cylinder_3d(n, "x_min = \"periodic\", x_max = \"periodic\", y_min = \"free-slip\", y_max = \"free-slip\"", nu);
  const GridShape<3> g = case_grid<3>(c);
  ControlVolumeForce<3> cv(c, g);
  FaceVelocity<3> v = make_face_velocity<3>(g);
  Microrotation<3> w = make_microrotation<3>(g);
  StaggeredField<3> p(g, GridShape<3>::cell_staggering());
  for (std::size_t l = 0; l < v[0].size(); ++l) {
    const auto x = g.position(v[0].stagger, GridShape<3>::unlinear(v[0].dims, l));
    v[0].data[l] = G / (2 * nu) * x[2] * (1 - x[2]);
  }
  for (std::size_t l = 0; l < p.size(); ++l) p.data[l] = -G * g.position(p.stagger, GridShape<3>::unlinear(p.dims, l))[0];
  const Vec3d pressure = cv.flux(v, w, p, false, true, false)[0];
  const Vec3d shear = cv.flux(v, w, p, false, false, true)[0];
  const Vec3d all = cv.flux(v, w, p, true, true, true)[0];
  // The cylinder [0.4, 0.6] in x and y grown by max(L/2, 3h) = 0.15: L_x = L_y = 0.5.
  const double footprint = 0.5 * 0.5, h = 1.0 / n;
  EXPECT_NEAR(pressure[0], -G * footprint, 1e-12);
  EXPECT_NEAR(shear[0], G * footprint * (1 - h / 2), 1e-12);
  EXPECT_NEAR(all[0], -G * footprint * h / 2, 1e-12);
  EXPECT_NEAR(all[1], 0.0, 1e-12);
}

// Fluid at rest under gravity around a cylinder that spans a closed 3D box wall to wall:
// the buoyancy on it is -rho g pi R^2 L_z. The box reaches the z walls, so the whole
// cylinder is inside it; a box kept a cell clear of them would hold (n - 2) / n of it (and
// the old rounding of the unbounded axis held one cell layer: 1/24 of the buoyancy).
TEST(ControlVolumeForce, ArchimedesOnACylinderSpanningTheWalls3D) {
  const double gy = -2.0;
  Case c = wall_cylinder_3d(24, "x_min = \"no-slip\", x_max = \"no-slip\", y_min = \"no-slip\", y_max = \"no-slip\"", 0.0);
  c.fluid.gravity = {0.0, gy, 0.0};
  Simulation<3> s(c);
  StepReport r;
  for (int k = 0; k < 3; ++k) r = s.advance(0.01);
  const double buoyancy = -gy * std::numbers::pi * 0.1 * 0.1;
  ASSERT_EQ(r.force_control_volume.size(), 1u);
  EXPECT_NEAR(r.force_control_volume[0][1], buoyancy, 0.01 * buoyancy);
  EXPECT_NEAR(r.force_control_volume[0][0], 0.0, 1e-3 * buoyancy);
}

// Steady flow past a cylinder (Schaefer-Turek 2D-1's Re 20, U_max 0.3, D = 0.1 at 10 cells,
// in a channel shortened to 0.8): once steady, dM/dt vanishes and the momentum the wall
// takes out of the flow (surface force) must equal the momentum deficit through the box
// (CV force). Measured on the full 2.2 channel: 5.708 and 5.698 at D/10, 5.691 and 5.662
// at D/20 (solver/validation.md); a sign or scale slip in either is tens of per cent. The
// shared column carries the one apic.force selects. ~1 s.
TEST(ControlVolumeForce, SteadyCylinderBothForcesAgree) {
  const std::string toml = R"([case]
name = "steady_cylinder"
[domain]
dim = 2
size = [0.8, 0.41]
cells = [80, 41]
boundary = { x_min = "inflow", x_max = "outflow", y_min = "no-slip", y_max = "no-slip" }
[fluid]
nu = 1e-3
[micropolar]
nu_t = 0.0
[inflow]
profile = "parabolic"
max_velocity = 0.3
[apic]
force = "control-volume"
[time]
end = 3.0
output_interval = 1.5
[initial]
type = "rest"
[[obstacle]]
name = "cylinder"
shape = "disc"
center = [0.2, 0.2]
radius = 0.05
reference = { velocity = 0.2, length = 0.1 }
)";
  const Case c = parse_case(toml, "steady_cylinder.toml");
  const std::filesystem::path out = std::filesystem::path(MPAPIC_BINARY_DIR) / "test_output" / "steady_cylinder";
  std::filesystem::remove_all(out);
  ASSERT_EQ(run_case(c, {out, true}), 0);
  const TimeSeriesTable t = read_time_series_csv(out / "forces.csv");
  const auto *cd = t.find("cylinder_cd"), *cd_cv = t.find("cylinder_cd_cv"), *cd_surface = t.find("cylinder_cd_surface");
  ASSERT_TRUE(cd && cd_cv && cd_surface);
  double cv = 0, surface = 0;
  int n = 0;
  for (std::size_t i = 0; i < t.time.size(); ++i) {
    EXPECT_EQ((*cd)[i], (*cd_cv)[i]);
    if (t.time[i] < 2.5) continue;
    cv += (*cd_cv)[i];
    surface += (*cd_surface)[i];
    ++n;
  }
  ASSERT_GT(n, 10);
  cv /= n;
  surface /= n;
  EXPECT_NEAR(cv, surface, 0.015 * surface);
  // Near the published 5.58 (this short channel and coarse grid: within 8 %).
  EXPECT_NEAR(cv, 5.58, 0.08 * 5.58);
}

}  // namespace
