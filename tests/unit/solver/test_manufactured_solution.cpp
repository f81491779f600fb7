// A manufactured solution of the full 3D micropolar system (Roache 2002; derivation in
// solver/manufactured_solution.md): every velocity and microrotation component depends on
// x, y, z and t,
//   v = T(t) curl(phi, phi, phi),  phi = sin x sin y sin z,   T = 1 + sin(t) / 2,
//   w = S(t) (chi, chi, chi),      chi = cos x cos y cos z,   S = cos(t) / 2,   p = 0,
// on the periodic cube [0, 2 pi]^3, driven by the body forces the equations then need
//   f = T' v^ + T^2 (v^ . grad) v^ + 3 nu_v T v^ - nu_t S curl w^,
//   Theta g = Theta (S' w^ + T S (v^ . grad chi)) - nu_t (T curl v^ - 2 S w^) + 3 gamma S w^,
// (Simulation::set_body_force). The test measures the order of convergence against the
// exact solution with dt ~ h^2 (space) and with dt ~ h (time joins in) and fails when either
// drops.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

struct Manufactured {
  double nu_v, nu_t, theta, gamma;

  static double T(double t) { return 1 + 0.5 * std::sin(t); }
  static double dT(double t) { return 0.5 * std::cos(t); }
  static double S(double t) { return 0.5 * std::cos(t); }
  static double dS(double t) { return -0.5 * std::sin(t); }

  // phi = sin x sin y sin z: its gradient and Hessian.
  struct Phi {
    Vec3d d;                          // d phi / dx_i
    std::array<Vec3d, 3> dd;          // d2 phi / dx_i dx_j
  };
  static Phi phi(const Vec3d& x) {
    const double s[3] = {std::sin(x[0]), std::sin(x[1]), std::sin(x[2])};
    const double c[3] = {std::cos(x[0]), std::cos(x[1]), std::cos(x[2])};
    Phi p;
    for (int i = 0; i < 3; ++i) {
      double d = 1;
      for (int k = 0; k < 3; ++k) d *= k == i ? c[k] : s[k];
      p.d[i] = d;
      for (int j = 0; j < 3; ++j) {
        double e = 1;
        for (int k = 0; k < 3; ++k) e *= (k == i) != (k == j) ? c[k] : s[k];
        p.dd[i][j] = i == j ? -s[0] * s[1] * s[2] : e;
      }
    }
    return p;
  }
  // v^ = (phi_y - phi_z, phi_z - phi_x, phi_x - phi_y) and its Jacobian J[i][j] = d v^_i / dx_j.
  static Vec3d vhat(const Phi& p) { return {p.d[1] - p.d[2], p.d[2] - p.d[0], p.d[0] - p.d[1]}; }
  static std::array<Vec3d, 3> jac(const Phi& p) {
    std::array<Vec3d, 3> J;
    for (int j = 0; j < 3; ++j) {
      J[0][j] = p.dd[1][j] - p.dd[2][j];
      J[1][j] = p.dd[2][j] - p.dd[0][j];
      J[2][j] = p.dd[0][j] - p.dd[1][j];
    }
    return J;
  }
  static double chi(const Vec3d& x) { return std::cos(x[0]) * std::cos(x[1]) * std::cos(x[2]); }
  static Vec3d grad_chi(const Vec3d& x) {
    const double s[3] = {std::sin(x[0]), std::sin(x[1]), std::sin(x[2])};
    const double c[3] = {std::cos(x[0]), std::cos(x[1]), std::cos(x[2])};
    return {-s[0] * c[1] * c[2], -c[0] * s[1] * c[2], -c[0] * c[1] * s[2]};
  }

  Vec3d velocity(const Vec3d& x, double t) const {
    Vec3d v = vhat(phi(x));
    for (double& c : v) c *= T(t);
    return v;
  }
  Vec3d microrotation(const Vec3d& x, double t) const {
    const double w = S(t) * chi(x);
    return {w, w, w};
  }
  // dv/dt the body force adds (per unit mass).
  Vec3d force(const Vec3d& x, double t) const {
    const Phi p = phi(x);
    const Vec3d v = vhat(p);
    const auto J = jac(p);
    const Vec3d gc = grad_chi(x);
    const Vec3d curl_w{gc[1] - gc[2], gc[2] - gc[0], gc[0] - gc[1]};
    Vec3d f;
    for (int i = 0; i < 3; ++i) {
      const double adv = J[i][0] * v[0] + J[i][1] * v[1] + J[i][2] * v[2];
      f[i] = dT(t) * v[i] + T(t) * T(t) * adv + 3 * nu_v * T(t) * v[i] - nu_t * S(t) * curl_w[i];
    }
    return f;
  }
  // dw/dt the torque adds (per unit microinertia: g / Theta).
  Vec3d torque(const Vec3d& x, double t) const {
    const Phi p = phi(x);
    const Vec3d v = vhat(p);
    const Vec3d gc = grad_chi(x);
    const double c = chi(x), adv = v[0] * gc[0] + v[1] * gc[1] + v[2] * gc[2];
    Vec3d g;
    for (int i = 0; i < 3; ++i) {
      // curl v^ = curl curl (phi, phi, phi) = grad div - lap: sum_j phi_ij + 3 phi.
      const double curl_v = p.dd[i][0] + p.dd[i][1] + p.dd[i][2] + 3 * std::sin(x[0]) * std::sin(x[1]) * std::sin(x[2]);
      g[i] = (theta * (dS(t) * c + T(t) * S(t) * adv) - nu_t * (T(t) * curl_v - 2 * S(t) * c) + 3 * gamma * S(t) * c) / theta;
    }
    return g;
  }
};

Case mms_case(int n, double nu, double nu_t, double end, const std::vector<std::string>& extra) {
  std::ostringstream s;
  s.precision(17);
  s << "[case]\nname = \"mms_test\"\n" << test_cases::periodic_box(3, n) << "[fluid]\nnu = " << nu << "\n"
    << "[micropolar]\nmodel = \"eringen\"\nnu_t = " << nu_t << "\ntheta = 2.0\n"
    << "[apic]\nsplitting = \"chorin\"\n"
    << "[time]\nend = " << end << "\noutput_interval = " << end << "\n";
  return parse_case(s.str(), "mms_test", extra);
}

struct Errors {
  double v, w;  // relative L2 over the grid samples
};

// Runs the case from the exact state at t = 0 (particles: values and affine gradients)
// to c.time.end; returns the grid fields' relative L2 errors against the exact solution.
struct Result {
  Errors error;
};

Result run(const Case& c) {
  const Manufactured m{c.micropolar.nu_v(c.fluid.nu), c.micropolar.nu_t, c.micropolar.theta, c.micropolar.gamma};
  Simulation<3> s(c);
  s.set_body_force([&](const Vec3d& x, double t) { return m.force(x, t); },
                   [&](const Vec3d& x, double t) { return m.torque(x, t); });
  const double eps = 1e-5;
  for (auto& p : s.particles()) {
    const Vec3d x = to_vec3<3>(p.x);
    auto q_at = [&](const Vec3d& y) {
      const Vec3d v = m.velocity(y, 0), w = m.microrotation(y, 0);
      return std::array<double, 6>{v[0], v[1], v[2], w[0], w[1], w[2]};
    };
    const auto q = q_at(x);
    for (int ch = 0; ch < 6; ++ch) p.q[ch] = q[ch];
    for (int b = 0; b < 3; ++b) {
      Vec3d xp = x, xm = x;
      xp[b] += eps, xm[b] -= eps;
      const auto qp = q_at(xp), qm = q_at(xm);
      for (int ch = 0; ch < 6; ++ch) p.c[ch][b] = (qp[ch] - qm[ch]) / (2 * eps);
    }
  }
  while (s.time() < c.time.end - 1e-12) s.advance(s.choose_dt(c.time.end));
  const double t = s.time();
  const auto& g = s.grid();
  double ev = 0, nv = 0, ew = 0, nw = 0;
  for (int a = 0; a < 3; ++a) {
    const auto& f = s.velocity()[a];
    for (std::size_t l = 0; l < f.size(); ++l) {
      const double want = m.velocity(to_vec3<3>(g.position(f.stagger, GridShape<3>::unlinear(f.dims, l))), t)[a];
      ev += (f.data[l] - want) * (f.data[l] - want), nv += want * want;
    }
    const auto& r = s.microrotation()[a];
    for (std::size_t l = 0; l < r.size(); ++l) {
      const double want = m.microrotation(to_vec3<3>(g.position(r.stagger, GridShape<3>::unlinear(r.dims, l))), t)[a];
      ew += (r.data[l] - want) * (r.data[l] - want), nw += want * want;
    }
  }
  return {{std::sqrt(ev / nv), std::sqrt(ew / nw)}};
}

struct MmsParams {
  double nu, nu_t;
};
class ManufacturedSolution : public ::testing::TestWithParam<MmsParams> {};

// 8^3, 16^3, 32^3 over t = 0..0.1, twice: with dt ~ h^2 (CFL 0.4, 0.2, 0.1) the error is the
// spatial one, second order; at a fixed CFL 0.4 (dt ~ h) the time error joins it, and
// Chorin's splitting is first order in dt (solver/validation.md), so the order falls to ~1.
// (A self-convergence study in dt on one grid does not work for APIC: every step's P2G and
// G2P add an error of their own, so on a fixed grid more, shorter steps lose more; measured:
// the difference between runs at dt/2 and dt/4 is twice that between dt and dt/2.)
TEST_P(ManufacturedSolution, SecondOrderInSpaceFirstInTime) {
  const auto p = GetParam();
  auto error = [&](int n, double cfl) {
    const Errors e = run(mms_case(n, p.nu, p.nu_t, 0.1, {"time.cfl=" + std::to_string(cfl)})).error;
    std::printf("nu %g nu_t %g n %d cfl %g: error v %.3e  w %.3e\n", p.nu, p.nu_t, n, cfl, e.v, e.w);
    return e;
  };
  const Errors coarse = error(8, 0.4);
  const Errors space[2] = {error(16, 0.2), error(32, 0.1)};
  const Errors time[2] = {error(16, 0.4), error(32, 0.4)};
  const double sv = std::log2(space[0].v / space[1].v), sw = std::log2(space[0].w / space[1].w);
  const double tv = std::log2(time[0].v / time[1].v), tw = std::log2(time[0].w / time[1].w);
  std::printf("dt ~ h^2: order v %.2f, w %.2f (8 -> 16: %.2f, %.2f); dt ~ h: order v %.2f, w %.2f\n", sv, sw,
              std::log2(coarse.v / space[0].v), std::log2(coarse.w / space[0].w), tv, tw);
  EXPECT_GE(sv, 1.7);
  EXPECT_GE(sw, 1.7);
  EXPECT_GE(tv, 0.8);
  EXPECT_GE(tw, 0.8);
}

INSTANTIATE_TEST_SUITE_P(Models, ManufacturedSolution,
                         ::testing::Values(MmsParams{0.01, 0.0}, MmsParams{0.01, 0.05}));

}  // namespace
}  // namespace mpapic
