// 3D exact solutions through the same dimension-generic solver.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

// Least-squares amplitude of the face velocity against a shape function of x.
template <class Shape>
double velocity_amplitude(const Simulation<3>& s, Shape&& shape) {
  const auto& g = s.grid();
  double num = 0, den = 0;
  for (int c = 0; c < 3; ++c) {
    const auto& f = s.velocity()[c];
    for (std::size_t l = 0; l < f.size(); ++l) {
      const double e = shape(c, g.position(f.stagger, GridShape<3>::unlinear(f.dims, l)));
      num += f.data[l] * e;
      den += e * e;
    }
  }
  return num / den;
}

void run(Simulation<3>& s, double end) {
  while (s.time() < end - 1e-12) s.advance(s.choose_dt(end));
}

// ABC flow (A sin z + C cos y, B sin x + A cos z, C sin y + B cos x) is a Beltrami field:
// the advection term is a gradient and lap v = -v, so at nu_t = 0 it decays exactly as
// exp(-nu t). The decay measured against a nu = 0 run of the same particles (APIC's own
// error cancels) must match 1 - exp(-nu t) within 3 %; the amplitude itself within 1 %.
TEST(Solver3D, AbcFlowDecaysAsExpMinusNuT) {
  const double nu = 0.1, end = 0.5;
  auto make = [&](double viscosity) {
    return test_cases::taylor_green(3, 24, "graphics", viscosity, 0.0, 1.0, 0.0, end,
                                    {"initial.type=abc", "time.cfl=0.5"});
  };
  auto abc = [](int c, const std::array<double, 3>& x) {
    return c == 0 ? std::sin(x[2]) + std::cos(x[1]) : c == 1 ? std::sin(x[0]) + std::cos(x[2]) : std::sin(x[1]) + std::cos(x[0]);
  };
  Simulation<3> viscous(make(nu)), inviscid(make(0.0));
  const double a0 = velocity_amplitude(viscous, abc);
  run(viscous, end);
  run(inviscid, end);
  const double a = velocity_amplitude(viscous, abc) / a0, a_inv = velocity_amplitude(inviscid, abc) / a0;
  const double want = std::exp(-nu * end);
  std::printf("ABC: A(t)/A(0) %.6f (exact %.6f), inviscid run %.6f\n", a, want, a_inv);
  EXPECT_NEAR(a, want, 0.01 * want);
  EXPECT_NEAR(1 - a / a_inv, 1 - want, 0.03 * (1 - want));
}

// The micropolar Taylor-Green vortex laid in each coordinate plane: v in the plane, w on
// the normal's edges. A(t) and B(t) follow the amplitude ODE (test_taylor_green.cpp): the
// exchange's effect (against a nu_t = 0 run) within 5 %; the amplitudes (relative to the
// grid's at t = 0) within 3 %, since plain APIC at 16 cells per period and CFL 0.5 is
// itself 2 % off by t = 0.5 (kept coarse for the test's run time; 2D at 64^2 meets 1 %).
TEST(Solver3D, MicropolarTaylorGreenInEachPlane) {
  const double end = 0.5, nt = 0.1, b0 = 0.5;
  for (const char* plane : {"xy", "yz", "zx"}) {
    const int pa = plane[0] - 'x', pb = plane[1] - 'x', pn = 3 - pa - pb;
    auto shape = [&](int c, const std::array<double, 3>& x) {
      if (c == pa) return std::sin(x[pa]) * std::cos(x[pb]);
      if (c == pb) return -std::cos(x[pa]) * std::sin(x[pb]);
      return 0.0;
    };
    auto make = [&](double nu_t) {
      return test_cases::taylor_green(3, 16, "graphics", 0.0, nu_t, 1.0, b0, end,
                                      {std::string("initial.plane=") + plane, "time.cfl=0.5"});
    };
    // B from the normal component of w.
    auto rotation_amplitude = [&](const Simulation<3>& sim) {
      const auto& w = sim.microrotation()[pn];
      double num = 0, den = 0;
      for (std::size_t l = 0; l < w.size(); ++l) {
        const auto x = sim.grid().position(w.stagger, GridShape<3>::unlinear(w.dims, l));
        const double e = std::sin(x[pa]) * std::sin(x[pb]);
        num += w.data[l] * e;
        den += e * e;
      }
      return num / den;
    };
    Simulation<3> s(make(nt)), plain(make(0.0));
    // Amplitudes relative to the grid's at t = 0: on 16 cells per period the first P2G's
    // quadratic B-spline moments already put them ~1.5 % off (a resolution effect).
    const double a_grid0 = velocity_amplitude(s, shape), b_grid0 = rotation_amplitude(s);
    run(s, end);
    run(plain, end);
    const double a = velocity_amplitude(s, shape) / a_grid0, a_plain = velocity_amplitude(plain, shape) / a_grid0;
    const double b = rotation_amplitude(s) / b_grid0 * b0, b_plain = rotation_amplitude(plain) / b_grid0 * b0;
    // Exact: A' = nu_t B, Theta B' = 2 nu_t (A - B), Theta = 2 (RK4).
    double ea = 1, eb = b0;
    const int n = 5000;
    const double h = end / n;
    auto f = [&](double A, double B) { return std::array<double, 2>{nt * B, nt * (A - B)}; };
    for (int i = 0; i < n; ++i) {
      auto k1 = f(ea, eb), k2 = f(ea + h / 2 * k1[0], eb + h / 2 * k1[1]);
      auto k3 = f(ea + h / 2 * k2[0], eb + h / 2 * k2[1]), k4 = f(ea + h * k3[0], eb + h * k3[1]);
      ea += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
      eb += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
    }
    std::printf("plane %s: A %.6f (exact %.6f) B %.6f (exact %.6f), plain A %.6f\n", plane, a, ea, b, eb, a_plain);
    EXPECT_NEAR(a, ea, 0.03 * ea);
    EXPECT_NEAR(b, eb, 0.03 * eb);
    EXPECT_NEAR(a - a_plain, ea - 1.0, 0.05 * (ea - 1.0));
    EXPECT_NEAR(b - b_plain, eb - b0, 0.05 * (eb - b0));
  }
}

}  // namespace
}  // namespace mpapic
