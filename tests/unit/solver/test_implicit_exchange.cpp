// The coupled implicit exchange (solver/implicit_exchange.md): per-mode amplification, the
// exact micropolar Taylor-Green at large nu_t dt / h^2, time order, energy identity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "solver/implicit_exchange.hpp"
#include "solver/minres.hpp"
#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"
#include "tests/support/micropolar_modes.hpp"

namespace mpapic {
namespace {

using modes::amplitude_matrix;
using modes::ModeShape;

MicropolarSpec spec(const char* model, ExchangeScheme scheme, double nu_t, double gamma = 0.0) {
  MicropolarSpec mp;
  mp.model = std::string(model) == "eringen" ? MicropolarModel::eringen : MicropolarModel::graphics;
  mp.scheme = scheme;
  mp.nu_t = nu_t;
  mp.theta = 2.0;
  mp.gamma = gamma;
  return mp;
}

const char* name(ExchangeScheme s) { return exchange_scheme_name(s); }

// One step on an eigenvector (a, b) of the mode's amplitude matrix multiplies it by the
// scheme's R(dt lambda) (backward Euler 1/(1-z), Crank-Nicolson (1+z/2)/(1-z/2)), to round-off:
// on both sides of the pole z = 1/implicit weight, for the growing and the decaying root,
// with and without the micropolar viscosity (eringen) and the angular viscosity (the full
// system's solver). The rates themselves are the issue's formula for nu_v = gamma = 0.
TEST(CoupledMode, AmplificationIsTheSchemeFormulaPerMode) {
  const Case c = test_cases::taylor_green(2, 32, "graphics", 0.0, 0.05, 0.0, 0.0, 1.0);
  const auto g = case_grid<2>(c);
  const auto k = build_constraints<2>(c, g);
  const ImplicitViscosity<2> viscosity(g, k);
  const double kx = 3, ky = 2, k2 = modes::modified_k2(kx, ky, g.h);
  const ModeShape shape(g, kx, ky);
  int checked = 0;
  for (ExchangeScheme scheme : {ExchangeScheme::implicit_euler, ExchangeScheme::crank_nicolson})
    for (const char* model : {"graphics", "eringen"})
      for (double gamma : {0.0, 0.05}) {
        const MicropolarSpec mp = spec(model, scheme, 0.5, gamma);
        const auto A = amplitude_matrix(micropolar_viscosity(mp), mp.nu_t, mp.theta, gamma, k2);
        const auto l = modes::eigenvalues(A);
        const ExchangeModeRates rates = exchange_mode_rates(mp, k2);
        EXPECT_NEAR(rates.growing, l[0], 1e-12 * std::abs(l[0]));
        EXPECT_NEAR(rates.decaying, l[1], 1e-12 * std::abs(l[1]));
        if (gamma == 0 && mp.model == MicropolarModel::graphics) {
          const double issue = mp.nu_t / mp.theta * (-1 + std::sqrt(1 + mp.theta * k2));
          EXPECT_NEAR(l[0], issue, 1e-12 * issue);
        }
        // z of the growing root for graphics (across the pole), of the decaying one for eringen.
        const double scale = mp.model == MicropolarModel::graphics ? l[0] : -l[1];
        for (double z : {0.1, 0.5, 0.9, 1.5, 3.0, 10.0, 100.0}) {
          const double dt = z / scale;
          for (int root = 0; root < 2; ++root) {
            const auto e = modes::eigenvector(A, l[root]);
            FaceVelocity<2> v = make_face_velocity<2>(g);
            Microrotation<2> w = make_microrotation<2>(g);
            shape.set(e[0], e[1], v, w);
            const ExchangeBudget b = coupled_exchange<2>(g, k, {}, mp, &viscosity, dt, 1e-14, v, w);
            ASSERT_TRUE(b.converged) << name(scheme) << " " << model << " z " << z;
            const auto got = shape.amplitudes(v, w);
            const double R = coupled_amplification(scheme, dt * l[root]);
            const double tol = 1e-10 * std::max(1.0, std::abs(R));
            EXPECT_NEAR(got[0] / e[0], R, tol) << name(scheme) << " " << model << " gamma " << gamma << " z " << z;
            EXPECT_NEAR(got[1] / e[1], R, tol) << name(scheme) << " " << model << " gamma " << gamma << " z " << z;
            ++checked;
          }
        }
      }
  EXPECT_EQ(checked, 2 * 2 * 2 * 7 * 2);
  // The continuum wavenumber (k^2 = 13) would give another R by far more than the tolerance.
  const MicropolarSpec mp = spec("graphics", ExchangeScheme::crank_nicolson, 0.5);
  const double dt = 1.0 / exchange_mode_rates(mp, k2).growing;
  const double r_grid = coupled_amplification(mp.scheme, dt * exchange_mode_rates(mp, k2).growing);
  const double r_cont = coupled_amplification(mp.scheme, dt * exchange_mode_rates(mp, kx * kx + ky * ky).growing);
  EXPECT_GT(std::abs(r_grid - r_cont), 1e-3);
}

// The same in 3D (one code path): the Taylor-Green mode in each coordinate plane, psi on the
// normal's edges, v = curl psi in the plane; one step multiplies each eigenvector by R.
TEST(CoupledMode, AmplificationIn3DEachPlane) {
  const Case c = test_cases::taylor_green(3, 12, "graphics", 0.0, 0.05, 0.0, 0.0, 1.0);
  const auto g = case_grid<3>(c);
  const auto k = build_constraints<3>(c, g);
  const ImplicitViscosity<3> viscosity(g, k);
  const double k2 = modes::modified_k2(1, 1, g.h);
  for (int pn = 0; pn < 3; ++pn) {
    const int pa = (pn + 1) % 3, pb = (pn + 2) % 3;
    Microrotation<3> psi = make_microrotation<3>(g);
    for (std::size_t l = 0; l < psi[pn].size(); ++l) {
      const auto x = g.position(psi[pn].stagger, GridShape<3>::unlinear(psi[pn].dims, l));
      psi[pn].data[l] = std::sin(x[pa]) * std::sin(x[pb]);
    }
    FaceVelocity<3> shape = make_face_velocity<3>(g);
    curl_of_microrotation<3>(g, psi, shape);
    auto project = [&](const FaceVelocity<3>& v, const Microrotation<3>& w) {
      double va = 0, ss = 0, wb = 0, pp = 0;
      for (int d = 0; d < 3; ++d)
        for (std::size_t l = 0; l < v[d].size(); ++l) {
          va += v[d].data[l] * shape[d].data[l];
          ss += shape[d].data[l] * shape[d].data[l];
        }
      for (std::size_t l = 0; l < w[pn].size(); ++l) {
        wb += w[pn].data[l] * psi[pn].data[l];
        pp += psi[pn].data[l] * psi[pn].data[l];
      }
      return std::array<double, 2>{va / ss, wb / pp};
    };
    for (ExchangeScheme scheme : {ExchangeScheme::implicit_euler, ExchangeScheme::crank_nicolson})
      for (const char* model : {"graphics", "eringen"}) {
        const MicropolarSpec mp = spec(model, scheme, 0.5);
        const auto A = amplitude_matrix(micropolar_viscosity(mp), mp.nu_t, mp.theta, 0.0, k2);
        const auto l = modes::eigenvalues(A);
        const double dt = 0.7 / std::abs(l[1]);
        for (int root = 0; root < 2; ++root) {
          const auto e = modes::eigenvector(A, l[root]);
          FaceVelocity<3> v = shape;
          Microrotation<3> w = psi;
          for (auto& f : v)
            for (double& x : f.data) x *= e[0];
          for (auto& f : w)
            for (double& x : f.data) x *= e[1];
          ASSERT_TRUE(coupled_exchange<3>(g, k, {}, mp, &viscosity, dt, 1e-14, v, w).converged);
          const auto got = project(v, w);
          const double R = coupled_amplification(scheme, dt * l[root]);
          EXPECT_NEAR(got[0] / e[0], R, 1e-10) << "plane normal " << pn << " " << name(scheme) << " " << model;
          EXPECT_NEAR(got[1] / e[1], R, 1e-10) << "plane normal " << pn << " " << name(scheme) << " " << model;
        }
      }
  }
}

// Crank-Nicolson's region of absolute stability is exactly Re z <= 0: it never damps the
// graphics model's growing root and never amplifies a decaying one; backward Euler damps
// growth for z > 2 (and both have a pole: z = 1, z = 2).
TEST(CoupledMode, CrankNicolsonNeverDampsGrowth) {
  for (double z : {1e-3, 0.5, 1.9, 2.1, 10.0, 1e3}) {
    EXPECT_GT(std::abs(coupled_amplification(ExchangeScheme::crank_nicolson, z)), 1.0) << z;
    EXPECT_LT(std::abs(coupled_amplification(ExchangeScheme::crank_nicolson, -z)), 1.0) << z;
    EXPECT_LT(std::abs(coupled_amplification(ExchangeScheme::implicit_euler, -z)), 1.0) << z;
  }
  EXPECT_LT(std::abs(coupled_amplification(ExchangeScheme::implicit_euler, 3.0)), 1.0);
}

// The definiteness of M - tau K (CG or MINRES) against the mode determinant on a dense k^2 scan.
TEST(CoupledMode, DefinitenessBoundMatchesModes) {
  for (const char* model : {"graphics", "eringen"})
    for (double gamma : {0.0, 0.3})
      for (double tau : {1e-3, 0.05, 0.2, 1.0, 5.0}) {
        const MicropolarSpec mp = spec(model, ExchangeScheme::implicit_euler, 1.0, gamma);
        const double k2_max = 200;
        bool all = true;
        for (int i = 0; i <= 4000; ++i) {
          const double k2 = k2_max * i / 4000.0;
          const ExchangeModeRates r = exchange_mode_rates(mp, k2);
          all = all && 1 - tau * r.growing > 0;
        }
        EXPECT_EQ(coupled_definite(mp, tau, k2_max), all) << model << " gamma " << gamma << " tau " << tau;
      }
  EXPECT_TRUE(coupled_definite(spec("eringen", ExchangeScheme::implicit_euler, 1.0), 1e3, 1e6));
  EXPECT_FALSE(coupled_definite(spec("graphics", ExchangeScheme::implicit_euler, 1.0), 1.0, 1e2));
}

// The exact micropolar Taylor-Green (DESIGN.md): v = A (sin x cos y, -cos x sin y),
// w = B sin x sin y; on the grid A, B are the amplitudes of the k = (1, 1) mode, whose ODE is
// exact with k^2 = 8 sin^2(h/2)/h^2 (tests/support/micropolar_modes.hpp). Steps through the
// solver's own phases (exchange, viscosity, projection), from fields with 1e-10 white noise
// (the transfers' round-off stand-in). Returns max over steps of the energy ratio E_n / E_0 and
// writes the final amplitudes.
struct TgRun {
  double energy_growth = 0;  // max_n E_n / E_0
  bool finite = true;
  std::array<double, 2> ab{};
  bool monotone = true;
};

TgRun run_taylor_green(const char* model, const char* scheme, double nu_t, double dt, int steps, double noise,
                       double a0 = 1.0, double b0 = 0.3) {
  const Case c = test_cases::taylor_green(2, 32, model, 0.0, nu_t, 0.0, 0.0, 1.0, {std::string("micropolar.scheme=") + scheme});
  Simulation<2> s(c);
  const ModeShape shape(s.grid(), 1, 1);
  const double sigma = 2 * std::sin(s.grid().h / 2) / s.grid().h;  // curl_h psi = sigma (sin x cos y, ..)
  shape.set(a0 / sigma, b0, s.velocity(), s.microrotation());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-noise, noise);
  for (auto& f : s.velocity())
    for (double& x : f.data) x += u(rng);
  for (double& x : s.microrotation()[0].data) x += u(rng);
  TgRun out;
  const double e0 = s.kinetic_energy() + s.microrotation_energy();
  double prev = e0;
  for (int n = 0; n < steps; ++n) {
    StepReport r;
    try {
      s.exchange_grid(dt);
      s.apply_viscosity(dt, r);
      s.project(dt, r);
    } catch (const std::exception&) {
      out.finite = false;
      break;
    }
    const double e = s.kinetic_energy() + s.microrotation_energy();
    if (!std::isfinite(e)) {
      out.finite = false;
      break;
    }
    out.monotone = out.monotone && e <= prev * (1 + 1e-12);
    out.energy_growth = std::max(out.energy_growth, e / e0);
    prev = e;
  }
  const auto ab = shape.amplitudes(s.velocity(), s.microrotation());
  out.ab = {ab[0] * sigma, ab[1]};
  return out;
}

// Eringen's model (stable equations) at nu_t dt / h^2 = 1, 10, 100 on 32^2: the coupled schemes
// follow their own per-mode solution (R(dt L)^n applied to (A, B), to 1e-7: the noise) and
// the energy never rises; the split explicit exchange (+ implicit viscosity) blows up at 100.
// Its threshold for this grid from the mode matrices: nu_t dt / h^2 = 34.7 (30 < it < 40).
TEST(CoupledTaylorGreen, EringenAtLargeNuTDtOverH2) {
  const double h = 2 * M_PI / 32, sigma = 2 * std::sin(h / 2) / h, k2 = 2 * sigma * sigma;
  const int steps = 40;
  for (double ratio : {1.0, 10.0, 100.0}) {
    const double nu_t = 1.0, dt = ratio * h * h / nu_t;
    // The amplitudes of (a, b) with a = A / sigma: a' = -nu_t k^2 a + nu_t b, Theta b' = nu_t (k^2 a - 2b).
    const auto M = amplitude_matrix(nu_t, nu_t, 2.0, 0.0, k2);
    const std::array<double, 2> x0 = {1.0 / sigma, 0.3};
    const auto exact = modes::evolve(M, x0, steps * dt);
    for (const char* scheme : {"implicit", "crank-nicolson"}) {
      const TgRun r = run_taylor_green("eringen", scheme, nu_t, dt, steps, 1e-10);
      ASSERT_TRUE(r.finite) << scheme << " " << ratio;
      EXPECT_TRUE(r.monotone) << scheme << " " << ratio;
      // The scheme's own discrete solution: R(dt M) = (I - tau M)^-1 (I + (dt - tau) M), n times.
      const double t = std::string(scheme) == "crank-nicolson" ? 0.5 : 1.0;
      const double tau = t * dt, e = dt - tau;
      const double d00 = 1 - tau * M[0][0], d01 = -tau * M[0][1], d10 = -tau * M[1][0], d11 = 1 - tau * M[1][1];
      const double det = d00 * d11 - d01 * d10;
      std::array<double, 2> x = x0;
      for (int n = 0; n < steps; ++n) {
        const double r0 = x[0] + e * (M[0][0] * x[0] + M[0][1] * x[1]), r1 = x[1] + e * (M[1][0] * x[0] + M[1][1] * x[1]);
        x = {(d11 * r0 - d01 * r1) / det, (d00 * r1 - d10 * r0) / det};
      }
      const double scale = std::abs(x0[0]) + std::abs(x0[1]);
      EXPECT_NEAR(r.ab[0] / sigma, x[0], 1e-7 * scale) << scheme << " " << ratio;
      EXPECT_NEAR(r.ab[1], x[1], 1e-7 * scale) << scheme << " " << ratio;
      std::printf("eringen nu_t dt/h^2 %5.0f %-14s A %.6e (exact %.6e)  B %.6e (exact %.6e)  max E/E0 %.3f\n", ratio,
                  scheme, r.ab[0], exact[0] * sigma, r.ab[1], exact[1], r.energy_growth);
    }
    const TgRun ex = run_taylor_green("eringen", "explicit", nu_t, dt, steps, 1e-10);
    std::printf("eringen nu_t dt/h^2 %5.0f explicit       finite %d max E/E0 %.3e\n", ratio, ex.finite, ex.energy_growth);
    if (ratio < 20) {
      EXPECT_TRUE(ex.finite && ex.energy_growth < 2.0) << ratio;
    } else {
      EXPECT_TRUE(!ex.finite || ex.energy_growth > 1e6) << ratio;
    }
  }
  // Where the split explicit step starts to amplify some mode of this grid (spectral radius > 1).
  auto explicit_radius = [&](double ratio) {
    const double nu_t = 1.0, dt = ratio * h * h;
    double rho = 0;
    for (int i = 0; i <= 16; ++i)
      for (int j = 0; j <= 16; ++j) {
        if (i == 0 && j == 0) continue;
        const double q2 = modes::modified_k2(i, j, h);
        // Explicit exchange then backward Euler viscosity nu_v = nu_t on (a, b).
        const double g00 = 1 / (1 + dt * nu_t * q2);
        const double m00 = g00, m01 = g00 * dt * nu_t, m10 = dt * nu_t * q2 / 2, m11 = 1 - dt * nu_t;
        const double tr = m00 + m11, dd = m00 * m11 - m01 * m10, disc = tr * tr / 4 - dd;
        const double r = disc >= 0 ? std::max(std::abs(tr / 2 + std::sqrt(disc)), std::abs(tr / 2 - std::sqrt(disc)))
                                   : std::sqrt(dd);
        rho = std::max(rho, r);
      }
    return rho;
  };
  EXPECT_LT(explicit_radius(30), 1.0);
  EXPECT_GT(explicit_radius(40), 1.0);
  std::printf("split explicit spectral radius: %.4f at 30, %.4f at 40\n", explicit_radius(30), explicit_radius(40));
}

// The graphics model grows: below the pole the coupled schemes follow the exact growth of
// the Taylor-Green amplitudes (nu_t dt / h^2 = 1: z = dt lambda+ = 0.024 for this mode).
TEST(CoupledTaylorGreen, GraphicsGrowthFollowed) {
  const double h = 2 * M_PI / 32, sigma = 2 * std::sin(h / 2) / h, k2 = 2 * sigma * sigma;
  const int steps = 40;
  const double nu_t = 1.0, dt = h * h;
  const auto M = amplitude_matrix(0.0, nu_t, 2.0, 0.0, k2);
  const auto exact = modes::evolve(M, {1.0 / sigma, 0.3}, steps * dt);
  for (const char* scheme : {"implicit", "crank-nicolson"}) {
    const TgRun r = run_taylor_green("graphics", scheme, nu_t, dt, steps, 0.0);
    const double err = std::hypot(r.ab[0] / sigma - exact[0], r.ab[1] - exact[1]) / std::hypot(exact[0], exact[1]);
    std::printf("graphics nu_t dt/h^2 1 %-14s A %.6f (exact %.6f) rel. error %.2e\n", scheme, r.ab[0], exact[0] * sigma, err);
    EXPECT_GT(r.ab[0], 1.0);  // it grew
    EXPECT_LT(err, std::string(scheme) == "crank-nicolson" ? 1e-4 : 2e-2);
  }
}

// Time order on the Taylor-Green mode, through the solver's phases: error at t = 1 against
// the exact amplitudes for dt = 1/8 .. 1/64; backward Euler 1, Crank-Nicolson 2.
TEST(CoupledTaylorGreen, TimeOrder) {
  const double h = 2 * M_PI / 32, sigma = 2 * std::sin(h / 2) / h, k2 = 2 * sigma * sigma;
  for (const char* model : {"graphics", "eringen"}) {
    const double nu_t = 1.0, nu_m = std::string(model) == "eringen" ? nu_t : 0.0;
    const auto M = amplitude_matrix(nu_m, nu_t, 2.0, 0.0, k2);
    const auto exact = modes::evolve(M, {1.0 / sigma, 0.3}, 1.0);
    for (const char* scheme : {"implicit", "crank-nicolson"}) {
      std::vector<double> err;
      for (int n : {8, 16, 32, 64}) {
        const TgRun r = run_taylor_green(model, scheme, nu_t, 1.0 / n, n, 0.0);
        err.push_back(std::hypot(r.ab[0] / sigma - exact[0], r.ab[1] - exact[1]));
      }
      const double order = std::log2(err[2] / err[3]);
      std::printf("%s %-14s errors %.3e %.3e %.3e %.3e  order %.3f\n", model, scheme, err[0], err[1], err[2], err[3], order);
      const double want = std::string(scheme) == "crank-nicolson" ? 2.0 : 1.0;
      EXPECT_NEAR(order, want, 0.05) << model << " " << scheme;
    }
  }
}

// A box with walls and a disc: x periodic, a free-slip side and a no-slip lid moving at
// 0.1 omega, the disc spinning at omega, w at walls and in the disc by the rigid rule (nonzero fixed values).
Case walled_case(const char* model, const char* scheme, double nu_t, double omega) {
  std::ostringstream s;
  s << "[case]\nname = \"walled\"\n[domain]\ndim = 2\nsize = [1.0, 0.5]\ncells = [32, 16]\n"
    << "boundary = { x_min = \"periodic\", x_max = \"periodic\", y_min = \"free-slip\", y_max = \"no-slip\" }\n"
    << "wall_velocity = { y_max = [" << 0.1 * omega << ", 0.0] }\n"
    << "[fluid]\nnu = 0.0\n[micropolar]\nmodel = \"" << model << "\"\nnu_t = " << nu_t << "\nscheme = \"" << scheme
    << "\"\nwall_microrotation = \"rigid\"\n"
    << "[time]\nend = 0.1\noutput_interval = 0.1\n[initial]\ntype = \"rest\"\n"
    << "[[obstacle]]\nshape = \"disc\"\ncenter = [0.5, 0.25]\nradius = 0.1\nangular_velocity = " << omega << "\n";
  return parse_case(s.str(), "walled_test");
}

// Energy over the free entries, E = 1/2 |v|^2 + Theta/2 |w|^2 (times h^2).
double free_energy(const GridConstraints<2>& k, double h, double theta, const FaceVelocity<2>& v, const Microrotation<2>& w) {
  double e = 0;
  for (int a = 0; a < 2; ++a)
    for (std::size_t l = 0; l < v[a].size(); ++l)
      if (!k.face_fixed[a][l]) e += 0.5 * v[a].data[l] * v[a].data[l];
  for (std::size_t l = 0; l < w[0].size(); ++l)
    if (!k.rot_fixed[0][l]) e += 0.5 * theta * w[0].data[l] * w[0].data[l];
  return e * h * h;
}

// White noise on the free entries, the prescribed values on the fixed ones (w by the wall rule).
void random_fields(const Case& c, const GridShape<2>& g, const GridConstraints<2>& k, std::mt19937_64& rng,
                   FaceVelocity<2>& v, Microrotation<2>& w) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (int a = 0; a < 2; ++a)
    for (std::size_t l = 0; l < v[a].size(); ++l) v[a].data[l] = k.face_fixed[a][l] ? k.face_value[a].data[l] : n(rng);
  for (std::size_t l = 0; l < w[0].size(); ++l) w[0].data[l] = n(rng);
  Microrotation<2> cv = make_microrotation<2>(g);
  curl_of_velocity<2>(g, k.sides, v, cv);
  impose_wall_microrotation(k, c.obstacles, c.micropolar.wall, cv, w);
}

// Eringen's model: with walls at rest and a disc at rest, the coupled step never raises the
// energy, at any dt (nu_t dt / h^2 from 0.01 to 1e5), on white noise (every mode at once);
// the explicit exchange does raise it at large dt (the check can fail).
TEST(CoupledEnergy, EringenNeverIncreasesForAnyDt) {
  for (const char* scheme : {"implicit", "crank-nicolson"}) {
    const Case c = walled_case("eringen", scheme, 1.0, 0.0);
    const auto g = case_grid<2>(c);
    const auto k = build_constraints<2>(c, g);
    const ImplicitViscosity<2> viscosity(g, k);
    std::mt19937_64 rng(3);
    for (double ratio : {0.01, 0.1, 1.0, 10.0, 100.0, 1e3, 1e4, 1e5}) {
      const double dt = ratio * g.h * g.h;
      FaceVelocity<2> v = make_face_velocity<2>(g);
      Microrotation<2> w = make_microrotation<2>(g);
      random_fields(c, g, k, rng, v, w);
      const double e0 = free_energy(k, g.h, 2.0, v, w);
      const ExchangeBudget b = coupled_exchange<2>(g, k, c.obstacles, c.micropolar, &viscosity, dt, 1e-12, v, w);
      ASSERT_TRUE(b.converged);
      const double e1 = free_energy(k, g.h, 2.0, v, w);
      EXPECT_LE(e1, e0 * (1 + 1e-12)) << scheme << " ratio " << ratio;
      EXPECT_GE(b.numerical_damping, 0.0);
    }
  }
  const Case c = walled_case("eringen", "explicit", 1.0, 0.0);
  const auto g = case_grid<2>(c);
  const auto k = build_constraints<2>(c, g);
  std::mt19937_64 rng(3);
  FaceVelocity<2> v = make_face_velocity<2>(g);
  Microrotation<2> w = make_microrotation<2>(g);
  random_fields(c, g, k, rng, v, w);
  const double e0 = free_energy(k, g.h, 2.0, v, w);
  exchange_on_grid<2>(g, k, c.obstacles, c.micropolar, 100 * g.h * g.h, 1e-12, v, w);
  EXPECT_GT(free_energy(k, g.h, 2.0, v, w), e0);
}

// The discrete energy identity, with a spinning disc and a no-slip wall doing work:
//   E1 - E0 = (injection - dissipation) - numerical_damping,
// numerical_damping = (theta - 1/2)|u1 - u0|_M^2: 0 for Crank-Nicolson, > 0 for backward Euler.
TEST(CoupledEnergy, DiscreteIdentityWithBoundaryWork) {
  for (const char* model : {"graphics", "eringen"})
    for (const char* scheme : {"implicit", "crank-nicolson"})
      for (double ratio : {0.3, 30.0}) {
        const Case c = walled_case(model, scheme, 0.5, -3.0);
        const auto g = case_grid<2>(c);
        const auto k = build_constraints<2>(c, g);
        const ImplicitViscosity<2> viscosity(g, k);
        std::mt19937_64 rng(5);
        FaceVelocity<2> v = make_face_velocity<2>(g);
        Microrotation<2> w = make_microrotation<2>(g);
        random_fields(c, g, k, rng, v, w);
        const double e0 = free_energy(k, g.h, 2.0, v, w);
        const double dt = ratio * g.h * g.h / c.micropolar.nu_t;
        const ExchangeBudget b = coupled_exchange<2>(g, k, c.obstacles, c.micropolar, &viscosity, dt, 1e-13, v, w);
        ASSERT_TRUE(b.converged) << model << " " << scheme << " " << ratio;
        const double e1 = free_energy(k, g.h, 2.0, v, w);
        const double predicted = b.injection - b.dissipation - b.numerical_damping;
        EXPECT_NEAR(e1 - e0, predicted, 1e-9 * e0) << model << " " << scheme << " " << ratio;
        if (std::string(scheme) == "crank-nicolson") EXPECT_EQ(b.numerical_damping, 0.0);
        else EXPECT_GT(b.numerical_damping, 1e-6 * e0);
        std::printf("%s %-14s nu_t dt/h^2 %4.1f: dE %.6e, equations %.6e, numerical damping %.3e, %d iterations\n", model,
                    scheme, ratio, e1 - e0, b.injection - b.dissipation, b.numerical_damping, b.iterations);
      }
}

// Whole steps (P2G, exchange, viscosity, projection, G2P): with Crank-Nicolson the exchange
// phase's measured change is the predicted one (injection - dissipation) plus what the wall
// rule does to the microrotation P2G left on wall nodes (weight 1/2 there), to round-off.
TEST(CoupledEnergy, SimulationExchangePhaseMatchesPrediction) {
  for (const char* model : {"graphics", "eringen"}) {
    const Case c = walled_case(model, "crank-nicolson", 0.05, -3.0);
    Simulation<2> s(c);
    const auto& k = s.constraints();
    const double h2 = s.grid().h * s.grid().h;
    for (int n = 0; n < 6; ++n) {
      s.advance(0.01);
      s.transfer_to_particles();  // the G2P the next step would open with, without moving them
      s.transfer_to_grid();
      const Microrotation<2> before = s.microrotation();
      const double e0 = s.kinetic_energy() + s.microrotation_energy();
      const double predicted0 = s.budget().injection - s.budget().dissipation;
      s.exchange_grid(0.01);
      const double de = s.kinetic_energy() + s.microrotation_energy() - e0;
      const double predicted = s.budget().injection - s.budget().dissipation - predicted0;
      double wall_rule = 0;
      for (std::size_t l = 0; l < before[0].size(); ++l)
        if (k.rot_fixed[0][l] && k.rot_solid[0][l] < 0) {
          const double a = before[0].data[l], b = s.microrotation()[0].data[l];
          wall_rule += 0.5 * 0.5 * c.micropolar.theta * (b * b - a * a) * h2;
        }
      std::printf("%s step %d: exchange dE %.9e, predicted %.9e, wall rule %.3e\n", model, n, de, predicted, wall_rule);
      EXPECT_NEAR(de, predicted + wall_rule, 1e-10 * e0) << model;  // the solve stops at residual 1e-10
      EXPECT_NE(predicted, 0.0);
      s.transfer_to_particles();  // back to a consistent state for the next advance
    }
  }
}

TEST(CoupledCase, ParticleExchangeRejectsCoupledSchemes) {
  EXPECT_THROW(test_cases::taylor_green(2, 8, "graphics", 0.0, 0.01, 1.0, 0.0, 1.0,
                                        {"micropolar.scheme=crank-nicolson", "micropolar.exchange_on=particle"}),
               CaseError);
}

// MINRES on a symmetric indefinite system (where CG breaks down) against a dense solve.
TEST(Minres, SolvesIndefiniteSymmetric) {
  const int n = 200;
  auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
    y.assign(n, 0.0);
    for (int i = 0; i < n; ++i) {
      y[i] = (i % 3 == 0 ? -2.5 : 3.0 + 0.01 * i) * x[i];
      if (i > 0) y[i] += x[i - 1];
      if (i + 1 < n) y[i] += x[i + 1];
    }
  };
  std::vector<double> b(n), x(n, 0.0), y;
  for (int i = 0; i < n; ++i) b[i] = std::sin(0.1 * i) + 0.5;
  auto identity = [](const std::vector<double>& in, std::vector<double>& out) { out = in; };
  const CgResult r = minres(apply, identity, b, x, 1e-12, 1000);
  EXPECT_TRUE(r.converged);
  apply(x, y);
  double res = 0, bn = 0;
  for (int i = 0; i < n; ++i) {
    res += (y[i] - b[i]) * (y[i] - b[i]);
    bn += b[i] * b[i];
  }
  EXPECT_LT(std::sqrt(res / bn), 1e-11);
  std::vector<double> xc(n, 0.0);
  EXPECT_FALSE(conjugate_gradient(apply, identity, b, xc, 1e-12, 1000).converged);
}

}  // namespace
}  // namespace mpapic
