// The exact micropolar Taylor-Green vortex (DESIGN.md "Equations"):
//   v = A(t)(sin x cos y, -cos x sin y), w = B(t) sin x sin y,
//   A' = -2 nu_v A + nu_t B,   Theta B' = 2 nu_t (A - B) - 2 gamma B,
// an exact solution of the full nonlinear system (the advection term is a gradient).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

using test_cases::Amplitudes;
using test_cases::fit;

// The amplitude ODE, integrated with RK4 at a tiny step.
Amplitudes exact(const Case& c, double t) {
  const auto& mp = c.micropolar;
  const double nu_v = mp.nu_v(c.fluid.nu), nt = mp.nu_t, th = mp.theta, ga = mp.gamma;
  auto rhs = [&](Amplitudes y) {
    return Amplitudes{-2 * nu_v * y.a + nt * y.b, (2 * nt * (y.a - y.b) - 2 * ga * y.b) / th};
  };
  Amplitudes y{c.initial.velocity, c.initial.microrotation};
  const int n = 20000;
  const double h = t / n;
  for (int i = 0; i < n; ++i) {
    auto k1 = rhs(y);
    auto k2 = rhs({y.a + 0.5 * h * k1.a, y.b + 0.5 * h * k1.b});
    auto k3 = rhs({y.a + 0.5 * h * k2.a, y.b + 0.5 * h * k2.b});
    auto k4 = rhs({y.a + h * k3.a, y.b + h * k3.b});
    y.a += h / 6 * (k1.a + 2 * k2.a + 2 * k3.a + k4.a);
    y.b += h / 6 * (k1.b + 2 * k2.b + 2 * k3.b + k4.b);
  }
  return y;
}

Amplitudes run(const Case& c) {
  Simulation<2> s(c);
  while (s.time() < c.time.end - 1e-12) s.advance(s.choose_dt(c.time.end));
  return fit(s);
}

struct TgParams {
  const char* model;
  double nu, nu_t, b0;
};

// time.cfl = 0.25: the projection method's splitting error is first order in dt (the
// energy the projection removes per step is |dt grad p|^2), measured at 64^2 with B(0) = 0:
// A(1) is 2.0 % low at CFL 1, 1.0 % at 0.5, 0.39 % at 0.25, 0.10 % at 128^2, CFL 0.125.
const std::vector<std::string> quarter_cfl = {"time.cfl=0.25"};

class TaylorGreen : public ::testing::TestWithParam<TgParams> {};

// A(1), B(1) within 1 % at 64^2, for both models and nu_t in {0, 0.01, 0.05}, starting
// with B(0) != 0 so the exchange moves A visibly. Sharper, and the part that fails when
// the exchange is wrong: the change the exchange makes against a plain run (nu_t = 0, same
// particles) matches the exact change within 5 %, where APIC's own error cancels.
TEST_P(TaylorGreen, AmplitudesWithinOnePercentAt64) {
  const auto p = GetParam();
  const Case c = test_cases::taylor_green(2, 64, p.model, p.nu, p.nu_t, 1.0, p.b0, 1.0, quarter_cfl);
  const Amplitudes got = run(c), want = exact(c, 1.0);
  std::printf("model %s nu %g nu_t %g: A %.6f (exact %.6f)  B %.6f (exact %.6f)\n", p.model, p.nu, p.nu_t, got.a,
              want.a, got.b, want.b);
  EXPECT_NEAR(got.a, want.a, 0.01 * std::abs(want.a));
  EXPECT_NEAR(got.b, want.b, 0.01 * std::abs(want.b) + 1e-6);
  if (p.nu_t == 0) return;
  const Case plain = test_cases::taylor_green(2, 64, p.model, p.nu, 0.0, 1.0, p.b0, 1.0, quarter_cfl);
  const Amplitudes got0 = run(plain), want0 = exact(plain, 1.0);
  EXPECT_NEAR(got.a - got0.a, want.a - want0.a, 0.05 * std::abs(want.a - want0.a));
  EXPECT_NEAR(got.b - got0.b, want.b - want0.b, 0.05 * std::abs(want.b - want0.b));
}

INSTANTIATE_TEST_SUITE_P(Models, TaylorGreen,
                         ::testing::Values(TgParams{"graphics", 0.0, 0.0, 0.5}, TgParams{"graphics", 0.0, 0.01, 0.5},
                                           TgParams{"graphics", 0.0, 0.05, 0.5}, TgParams{"eringen", 0.01, 0.0, 0.5},
                                           TgParams{"eringen", 0.01, 0.01, 0.5}, TgParams{"eringen", 0.01, 0.05, 0.5},
                                           TgParams{"graphics", 0.0, 0.05, 0.0}));

// Angular viscosity: with gamma > 0 the w update is the SPD solve
// ((Theta + 2 dt nu_t) I - dt gamma lap) w = ..., and B gains the -2 gamma B / Theta term
// (lap of sin x sin y is -2 times it). Both schemes that handle gamma, against the ODE.
TEST(TaylorGreenGamma, AngularViscosityDampsB) {
  for (const char* scheme : {"semi-implicit", "explicit"}) {
    const std::vector<std::string> extra = {"time.cfl=0.25", "micropolar.gamma=0.2", std::string("micropolar.scheme=") + scheme};
    const Case c = test_cases::taylor_green(2, 64, "graphics", 0.0, 0.05, 1.0, 0.5, 1.0, extra);
    const Case plain = test_cases::taylor_green(2, 64, "graphics", 0.0, 0.0, 1.0, 0.5, 1.0, {"time.cfl=0.25"});
    const Amplitudes got = run(c), want = exact(c, 1.0), got0 = run(plain), want0 = exact(plain, 1.0);
    std::printf("%s: B %.6f (exact %.6f), plain %.6f\n", scheme, got.b, want.b, got0.b);
    EXPECT_NEAR(got.b, want.b, 0.01 * want.b);
    EXPECT_NEAR(got.b - got0.b, want.b - want0.b, 0.05 * std::abs(want.b - want0.b));
  }
}

// Convergence: error of A(1) over 32^2, 64^2, 128^2 with dt ~ h^2 (CFL 0.5, 0.25, 0.125),
// since Chorin's projection splitting is first order in dt (see above); order >= 1.8.
// (With dt ~ h the same runs converge at first order: the splitting error dominates.)
// Chorin's splitting here: with advection-reflection the same runs measured order 1.47
// (pairs 1.63, 1.31; solver/validation.md), not yet understood.
TEST(TaylorGreenConvergence, SecondOrderWithDtLikeHSquared) {
  double err[3];
  for (int k = 0; k < 3; ++k) {
    const int n = 32 << k;
    const Case c = test_cases::taylor_green(2, n, "eringen", 0.0, 0.05, 1.0, 0.5, 1.0,
                                            {"time.cfl=" + std::to_string(0.5 / (1 << k)), "apic.splitting=chorin"});
    const Amplitudes got = run(c), want = exact(c, 1.0);
    err[k] = std::hypot(got.a - want.a, got.b - want.b);
    std::printf("n %d: error %.3e\n", n, err[k]);
  }
  // Least-squares slope over the three (measured 2.0; pairwise 1.76 and 2.28: 32^2 is
  // not yet asymptotic), and no pair below 1.6.
  const double slope = std::log2(err[0] / err[2]) / 2;
  std::printf("order: %.2f (pairs %.2f, %.2f)\n", slope, std::log2(err[0] / err[1]), std::log2(err[1] / err[2]));
  EXPECT_GE(slope, 1.8);
  EXPECT_GE(std::log2(err[0] / err[1]), 1.6);
  EXPECT_GE(std::log2(err[1] / err[2]), 1.6);
}

}  // namespace
}  // namespace mpapic
