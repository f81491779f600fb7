// The incremental splittings (solver/pressure_projection.md "Incremental splitting") against
// Chorin's on steady plane Poiseuille flow, u = 4 U y (1 - y), p = -8 nu U x, in a channel
// with a parabolic inflow, an outflow and no-slip walls. Chorin's viscous solve makes the
// wall faces no-slip before the projection adds dt G to every face along the channel: its
// steady state slips at the walls by about dt G = 8 nu U dt, first order in dt. With the
// previous pressure gradient in the predictor the projection only adds the increment (zero
// in steady flow), so the steady state is the discrete Poiseuille profile at any dt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>
#include <vector>

#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

constexpr double nu = 0.1, u_max = 1.0;

// apic.splitting and apic.predictor.
struct Scheme {
  const char* splitting;
  const char* predictor;
};

Case channel(Scheme scheme, double cfl) {
  std::ostringstream s;
  s << "[case]\nname = \"poiseuille\"\n"
    << "[domain]\ndim = 2\norigin = [0.0, 0.0]\nsize = [2.0, 1.0]\ncells = [32, 16]\n"
    << "boundary = { x_min = \"inflow\", x_max = \"outflow\", y_min = \"no-slip\", y_max = \"no-slip\" }\n"
    << "[fluid]\nnu = " << nu << "\n[micropolar]\nnu_t = 0.0\n"
    << "[apic]\nsplitting = \"" << scheme.splitting << "\"\npredictor = \"" << scheme.predictor << "\"\n"
    << "[inflow]\nprofile = \"parabolic\"\nmax_velocity = " << u_max << "\n"
    << "[time]\nend = 12.0\noutput_interval = 12.0\ncfl = " << cfl << "\n"
    << "[initial]\ntype = \"uniform\"\nvelocity = " << 2 * u_max / 3 << "\n";
  return parse_case(s.str(), "poiseuille_test");
}

struct Profile {
  double max_error;  // max |u - 4 U y (1 - y)| / U over the column of x faces at x = 1.5
  double wall_slip;  // the mean of the two wall-adjacent faces' errors (the slip), / U
  long steps;
};

// By t = 12 the slowest transient, exp(-pi^2 nu t), is down to 7e-6: what is left is the
// scheme's steady state.
Profile run(Scheme scheme, double cfl) {
  const Case c = channel(scheme, cfl);
  Simulation<2> s(c);
  while (s.time() < c.time.end - 1e-12) s.advance(s.choose_dt(c.time.end));
  const auto& g = s.grid();
  const auto& u = s.velocity()[0];
  const int i = 24;  // the x face at x = 1.5, past the short entrance length (Re = 10)
  Profile p{0, 0, s.step_index()};
  for (int j = 0; j < g.n[1]; ++j) {
    const double y = (j + 0.5) * g.h;
    const double e = (u(Index<2>{i, j}) - 4 * u_max * y * (1 - y)) / u_max;
    p.max_error = std::max(p.max_error, std::abs(e));
    if (j == 0 || j == g.n[1] - 1) p.wall_slip += 0.5 * e;
  }
  return p;
}

void show(const std::vector<std::pair<const char*, Profile>>& profiles) {
  for (const auto& [name, p] : profiles)
    std::printf("%-32s max error %.3e, wall slip %+.3e, %ld steps\n", name, p.max_error, p.wall_slip, p.steps);
}

// Measured (32 x 16, nu = 0.1, t = 12): max error / wall slip of Chorin 4.10e-2 / 4.10e-2
// at CFL 1 and 2.30e-2 / 2.29e-2 at CFL 0.5; incremental 3.33e-3 / 3.32e-3 and
// 3.43e-3 / 3.39e-3; rotational 3.33e-3 / 3.31e-3.
TEST(IncrementalSplitting, SteadyPoiseuilleKeepsNoSlipAtAnyStep) {
  const Profile chorin1 = run({"chorin", "none"}, 1.0), chorin05 = run({"chorin", "none"}, 0.5);
  const Profile incremental1 = run({"chorin", "incremental"}, 1.0), rotational1 = run({"chorin", "rotational"}, 1.0);
  const Profile incremental05 = run({"chorin", "incremental"}, 0.5);
  show({{"chorin CFL 1", chorin1}, {"chorin CFL 0.5", chorin05}, {"incremental CFL 1", incremental1},
        {"incremental CFL 0.5", incremental05}, {"rotational CFL 1", rotational1}});
  // Chorin's slip is first order in dt: dt G = 8 nu U dt at dt = cfl h / U.
  const double dt1 = 1.0 / 16 / u_max;
  EXPECT_GT(chorin1.wall_slip, 0.5 * 8 * nu * u_max * dt1);
  EXPECT_NEAR(chorin05.wall_slip / chorin1.wall_slip, 0.5, 0.1);
  // The incremental steady state does not depend on dt: what is left (3.3e-3, 0.85 h^2 U)
  // is the spatial error of the wall ghost and the transfers, a tenth of Chorin's at CFL 1.
  EXPECT_LT(incremental1.max_error, 0.1 * chorin1.max_error);
  EXPECT_LT(incremental1.max_error, 0.2 * chorin05.max_error);
  EXPECT_NEAR(incremental1.max_error, incremental05.max_error, 0.1 * incremental05.max_error);
  EXPECT_NEAR(incremental1.wall_slip, incremental05.wall_slip, 0.1 * std::abs(incremental05.wall_slip));
  EXPECT_LT(rotational1.max_error, 0.1 * chorin1.max_error);
}

// The reflection's passes slip as Chorin's do, and the reflection hands the first pass's slip
// to the second transport doubled; each pass with its own previous pressure in the predictor
// keeps the no-slip at any dt, as the incremental step does. Measured (32 x 16, t = 12):
// max error / wall slip of reflection 1.04e-2 / 1.03e-2 at CFL 1 and 7.44e-3 / 7.43e-3 at
// CFL 0.5; incremental-reflection 3.50e-3 / 3.44e-3 and 3.65e-3 / 3.58e-3; the rotational
// predictor under reflection 3.51e-3 / 3.44e-3 at CFL 1.
TEST(IncrementalSplitting, IncrementalReflectionKeepsNoSlipAtAnyStep) {
  const Profile reflection1 = run({"reflection", "none"}, 1.0), reflection05 = run({"reflection", "none"}, 0.5);
  const Profile incremental1 = run({"reflection", "incremental"}, 1.0);
  const Profile incremental05 = run({"reflection", "incremental"}, 0.5);
  const Profile rotational1 = run({"reflection", "rotational"}, 1.0);
  show({{"reflection CFL 1", reflection1}, {"reflection CFL 0.5", reflection05},
        {"incremental-reflection CFL 1", incremental1}, {"incremental-reflection CFL 0.5", incremental05},
        {"rotational-reflection CFL 1", rotational1}});
  // The reflection's slip falls with the step (0.72 of it at half the step: part of the
  // error is the spatial one below).
  EXPECT_LT(reflection05.wall_slip, 0.8 * reflection1.wall_slip);
  // With the increment: the spatial error only (Chorin's incremental step leaves 3.3e-3),
  // the same at both steps, a third of the reflection's at CFL 1 and half of it at CFL 0.5.
  EXPECT_LT(incremental1.max_error, 0.4 * reflection1.max_error);
  EXPECT_LT(incremental05.max_error, 0.6 * reflection05.max_error);
  EXPECT_NEAR(incremental1.max_error, incremental05.max_error, 0.1 * incremental05.max_error);
  EXPECT_NEAR(incremental1.wall_slip, incremental05.wall_slip, 0.1 * std::abs(incremental05.wall_slip));
  // The rotational predictor under reflection (the two keys combine freely): the same no-slip.
  EXPECT_LT(rotational1.max_error, 0.4 * reflection1.max_error);
}

// The periodic Taylor-Green vortex at viscosity nu, t = 2, 32^2: the velocity at the end.
FaceVelocity<2> taylor_green_velocity(Scheme scheme, double nu) {
  const Case c = test_cases::taylor_green(2, 32, "graphics", nu, 0.0, 1.0, 0.0, 2.0,
                                          {std::string("apic.splitting=") + scheme.splitting,
                                           std::string("apic.predictor=") + scheme.predictor, "pressure.tolerance=1e-12",
                                           "viscosity.tolerance=1e-12"});
  Simulation<2> s(c);
  while (s.time() < c.time.end - 1e-12) s.advance(s.choose_dt(c.time.end));
  EXPECT_GT(s.step_index(), 5);
  return s.velocity();
}

// Without walls the predictor's gradient is removed again by the projection (the periodic
// viscous operator commutes with the gradient): the viscous Taylor-Green vortex, whose
// pressure is far from zero, gives Chorin's velocity to the tolerance of the pressure and
// viscous solves.
TEST(IncrementalSplitting, ChangesNothingWithoutWalls) {
  auto velocity = [](Scheme scheme) { return taylor_green_velocity(scheme, 0.05); };
  const auto chorin = velocity({"chorin", "none"}), incremental = velocity({"chorin", "incremental"});
  const auto rotational = velocity({"chorin", "rotational"});
  double diff = 0, diff_rot = 0, norm = 0;
  for (int a = 0; a < 2; ++a)
    for (std::size_t l = 0; l < chorin[a].size(); ++l) {
      diff = std::max(diff, std::abs(incremental[a].data[l] - chorin[a].data[l]));
      diff_rot = std::max(diff_rot, std::abs(rotational[a].data[l] - chorin[a].data[l]));
      norm = std::max(norm, std::abs(chorin[a].data[l]));
    }
  std::printf("max |incremental - chorin| %.3e, |rotational - chorin| %.3e, max |v| %.3f\n", diff, diff_rot, norm);
  EXPECT_GT(norm, 0.5);
  EXPECT_LT(diff, 1e-8 * norm);
  EXPECT_LT(diff_rot, 1e-8 * norm);
}

// The same for the reflection on the inviscid vortex: the passes' pressures are far from
// zero and of opposite signs, so a pass that predicted with the other's, or a reflection of
// the increment only (projecting the predictor's impulse away), would leave the reflection's
// velocity. (With viscosity the predictor's gradient passes through the viscous solve, and
// the field the reflection turns differs from the reflection's by a gradient of order
// dt^2 nu lap p, which the second pass's projection takes out again.)
TEST(IncrementalSplitting, IncrementalReflectionIsTheReflectionWithoutWalls) {
  auto velocity = [](Scheme scheme) { return taylor_green_velocity(scheme, 0.0); };
  const auto chorin = velocity({"chorin", "none"});
  const auto reflection = velocity({"reflection", "none"}), incremental_reflection = velocity({"reflection", "incremental"});
  double diff_refl = 0, moved = 0, norm = 0;
  for (int a = 0; a < 2; ++a)
    for (std::size_t l = 0; l < reflection[a].size(); ++l) {
      diff_refl = std::max(diff_refl, std::abs(incremental_reflection[a].data[l] - reflection[a].data[l]));
      moved = std::max(moved, std::abs(reflection[a].data[l] - chorin[a].data[l]));
    }
  for (int a = 0; a < 2; ++a)
    for (double x : reflection[a].data) norm = std::max(norm, std::abs(x));
  std::printf("max |incremental-reflection - reflection| %.3e (|reflection - chorin| %.3e), max |v| %.3f\n", diff_refl,
              moved, norm);
  EXPECT_GT(moved, 1e3 * diff_refl);
  EXPECT_LT(diff_refl, 1e-8 * norm);
}

}  // namespace
}  // namespace mpapic
