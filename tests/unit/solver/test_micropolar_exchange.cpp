// The micropolar exchange alone and inside full steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <utility>

#include "solver/micropolar_exchange.hpp"
#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

// Exchange-only Fourier mode on the periodic MAC grid. With the stream function
// psi = sin(kx x) sin(ky y) on nodes, v = a curl psi and w = b psi stay in the mode, and
// curl v = k_h^2 psi with k_h^2 = (4/h^2) sum sin^2(k_d h/2). The amplitudes obey
// a' = nu_t b, Theta b' = nu_t (k_h^2 a - 2 b): growth rate
// lambda+ = (nu_t/Theta)(-1 + sqrt(1 + Theta k_h^2)) > 0 (the graphics model's growth).
// Checks the measured rate against lambda+ within 1 % and against the scheme's exact
// discrete amplification to round-off.
void check_mode_growth(ExchangeScheme scheme) {
  const Case c = test_cases::taylor_green(2, 32, "graphics", 0.0, 0.05, 0.0, 0.0, 1.0);
  const auto g = case_grid<2>(c);
  const auto k = build_constraints<2>(c, g);
  MicropolarSpec mp = c.micropolar;
  mp.scheme = scheme;
  const double kx = 3, ky = 2, h = g.h, nt = mp.nu_t, th = mp.theta;
  const double k2 = 4 / (h * h) * (std::pow(std::sin(kx * h / 2), 2) + std::pow(std::sin(ky * h / 2), 2));
  const double lambda = nt / th * (-1 + std::sqrt(1 + th * k2));
  auto psi = make_microrotation<2>(g);
  for (std::size_t l = 0; l < psi[0].size(); ++l) {
    const auto x = g.position(psi[0].stagger, GridShape<2>::unlinear(psi[0].dims, l));
    psi[0].data[l] = std::sin(kx * x[0]) * std::sin(ky * x[1]);
  }
  auto shape = make_face_velocity<2>(g);
  curl_of_microrotation<2>(g, psi, shape);
  // Start on the growing eigenvector: b = lambda a / nu_t.
  double a = 1, b = lambda / nt;
  auto v = shape;
  auto w = psi;
  for (double& x : w[0].data) x *= b;
  const double dt = 0.01;
  const int steps = 1000;
  for (int n = 0; n < steps; ++n) {
    exchange_on_grid<2>(g, k, {}, mp, dt, 1e-12, v, w);
    // The scheme's own amplification of (a, b).
    if (scheme == ExchangeScheme::explicit_euler) {
      const double a1 = a + dt * nt * b, b1 = b + dt * nt / th * (k2 * a - 2 * b);
      a = a1;
      b = b1;
    } else {
      b = (th * b + dt * nt * k2 * a) / (th + 2 * dt * nt);
      a = a + dt * nt * b;
    }
  }
  double va = 0, ss = 0;
  for (int d = 0; d < 2; ++d)
    for (std::size_t l = 0; l < v[d].size(); ++l) {
      va += v[d].data[l] * shape[d].data[l];
      ss += shape[d].data[l] * shape[d].data[l];
    }
  const double measured_a = va / ss;
  EXPECT_NEAR(measured_a, a, 1e-9 * a);
  const double rate = std::log(measured_a) / (steps * dt);
  std::printf("k_h^2 %.4f lambda+ %.6f measured %.6f\n", k2, lambda, rate);
  EXPECT_NEAR(rate, lambda, 0.01 * lambda);
  // The continuum wavenumber would be 13: the modified one differs by more than the tolerance.
  const double lambda_continuum = nt / th * (-1 + std::sqrt(1 + th * (kx * kx + ky * ky)));
  EXPECT_GT(std::abs(lambda_continuum - lambda), 0.01 * lambda);
}

TEST(ExchangeMode, GrowthRateSemiImplicit) { check_mode_growth(ExchangeScheme::semi_implicit); }
TEST(ExchangeMode, GrowthRateExplicit) { check_mode_growth(ExchangeScheme::explicit_euler); }

// Energy of full steps (transfer, exchange, viscosity, projection): Eringen's model is
// dissipative (dE/dt = -(nu + nu_t/2)|curl v|^2 - (nu_t/2)|curl v - 2w|^2 <= 0), so the grid
// energy after each projection never increases; the graphics model with nu = 0 on the same
// flow grows (w relaxes towards curl v / 2 and feeds A), which the same check detects.
double energy_trend(const char* model, bool& monotone) {
  const Case c = test_cases::taylor_green(2, 32, model, 0.0, 0.1, 1.0, 0.0, 2.0);
  Simulation<2> s(c);
  double prev = s.kinetic_energy() + s.microrotation_energy(), first = prev;
  monotone = true;
  while (s.time() < c.time.end - 1e-12) {
    s.advance(s.choose_dt(c.time.end));
    const double e = s.budget().kinetic + s.budget().microrotation;
    if (e > prev * (1 + 1e-13)) monotone = false;
    prev = e;
  }
  return prev / first;
}

TEST(ExchangeEnergy, EringenNeverIncreases) {
  bool monotone = false;
  const double ratio = energy_trend("eringen", monotone);
  EXPECT_TRUE(monotone);
  EXPECT_LT(ratio, 1.0);
  bool graphics_monotone = true;
  const double graphics = energy_trend("graphics", graphics_monotone);
  std::printf("E(2)/E(0): eringen %.6f graphics %.6f\n", ratio, graphics);
  EXPECT_FALSE(graphics_monotone);
}

// nu_t = 0 is plain APIC bit for bit: a run through advance() equals a run whose step
// leaves the exchange out entirely. Theta = 3 and B(0) != 0, so that any exchange
// arithmetic on w ((Theta w + 0) / (Theta + 0) rounds) would change bits. The hand-made
// step below is Chorin's splitting (one pass of dt), so the runs use it.
TEST(PlainApic, NuTZeroIsBitwisePlainApic) {
  for (const char* where : {"grid", "particle"}) {
    const Case c = test_cases::taylor_green(2, 32, "eringen", 0.001, 0.0, 1.0, 0.7, 2.0,
                                            {"micropolar.theta=3.0", std::string("micropolar.exchange_on=") + where,
                                             "apic.splitting=chorin"});
    Simulation<2> a(c), b(c);
    for (int n = 0; n < 5; ++n) {
      const double dt = a.choose_dt(c.time.end);
      a.advance(dt);
      StepReport r;
      r.force.resize(0);
      if (n > 0) {  // the transport the last step left, over this step's dt
        b.transfer_to_particles();
        b.advect(dt);
        b.fix_boundaries();
      }
      b.transfer_to_grid();
      b.apply_body_force(dt);
      b.apply_viscosity(dt, r);
      b.project(dt, r);
    }
    ASSERT_EQ(a.particles().size(), b.particles().size());
    EXPECT_EQ(0, std::memcmp(a.particles().data(), b.particles().data(), a.particles().size() * sizeof(Particle<2>)));
    for (int d = 0; d < 2; ++d) EXPECT_EQ(a.velocity()[d].data, b.velocity()[d].data);
    // And a small nu_t does change them (the comparison can fail).
    const Case c2 = test_cases::taylor_green(2, 32, "eringen", 0.001, 1e-6, 1.0, 0.7, 2.0,
                                             {"micropolar.theta=3.0", std::string("micropolar.exchange_on=") + where,
                                              "apic.splitting=chorin"});
    Simulation<2> d(c2), e(c);
    for (int n = 0; n < 2; ++n) {  // the second step's G2P hands the first's exchange to the particles
      d.advance(a.choose_dt(c.time.end));
      e.advance(a.choose_dt(c.time.end));
    }
    EXPECT_NE(0, std::memcmp(d.particles().data(), e.particles().data(), d.particles().size() * sizeof(Particle<2>)));
  }
}

// At nu_t = 0 nothing acts on the microrotation but the transfers, so a w that is zero on
// every particle stays zero and P2G / G2P leave its channel out. That changes no bit: the
// run equals one that carries the channel (a zero microrotation source makes it carry it),
// in velocity, pressure and every particle (its w by value). A non-zero w at nu_t = 0 is
// still carried: P2G puts it on the grid and it moves with the flow.
TEST(PlainApic, ZeroMicrorotationLeftOutOfTheTransfersChangesNoBit) {
  const Case c = test_cases::taylor_green(2, 32, "graphics", 0.001, 0.0, 1.0, 0.0, 2.0, {"apic.splitting=chorin"});
  Simulation<2> dormant(c), carried(c);
  carried.set_body_force({}, [](const Vec3d&, double) { return Vec3d{0, 0, 0}; });
  for (int n = 0; n < 5; ++n) {
    const double dt = dormant.choose_dt(c.time.end);
    dormant.advance(dt);
    carried.advance(dt);
  }
  EXPECT_EQ(dormant.transfer_channels(), 2);
  EXPECT_EQ(carried.transfer_channels(), 3);
  const auto& pd = std::as_const(dormant).particles();
  const auto& pc = std::as_const(carried).particles();
  ASSERT_EQ(pd.size(), pc.size());
  // Positions and velocity channels bit for bit; w by value (the seeding's -0 stays where
  // the carried G2P writes +0).
  std::size_t differ = 0;
  for (std::size_t i = 0; i < pd.size(); ++i) {
    differ += std::memcmp(pd[i].x.data(), pc[i].x.data(), sizeof pd[i].x) != 0;
    for (int k = 0; k < 3; ++k) {
      differ += (k < 2 ? std::memcmp(&pd[i].q[k], &pc[i].q[k], sizeof(double)) != 0 : pd[i].q[k] != pc[i].q[k]);
      differ += (k < 2 ? std::memcmp(pd[i].c[k].data(), pc[i].c[k].data(), sizeof pd[i].c[k]) != 0 : pd[i].c[k] != pc[i].c[k]);
    }
  }
  EXPECT_EQ(differ, 0u);
  for (int d = 0; d < 2; ++d) EXPECT_EQ(dormant.velocity()[d].data, carried.velocity()[d].data);
  EXPECT_EQ(dormant.pressure().data, carried.pressure().data);
  EXPECT_EQ(std::as_const(dormant).microrotation()[0].data, std::as_const(carried).microrotation()[0].data);

  const Case spun = test_cases::taylor_green(2, 32, "graphics", 0.001, 0.0, 1.0, 0.7, 2.0, {"apic.splitting=chorin"});
  Simulation<2> s(spun);
  for (int n = 0; n < 5; ++n) s.advance(s.choose_dt(spun.time.end));
  EXPECT_EQ(s.transfer_channels(), 3);
  double w_max = 0, wp_max = 0;
  for (double w : std::as_const(s).microrotation()[0].data) w_max = std::max(w_max, std::abs(w));
  for (const auto& p : std::as_const(s).particles()) wp_max = std::max(wp_max, std::abs(p.q[2]));
  std::printf("nu_t = 0, B(0) = 0.7: max |w| grid %.4f, particles %.4f\n", w_max, wp_max);
  EXPECT_GT(w_max, 0.5);
  EXPECT_GT(wp_max, 0.5);
}

// Same seed, same bits; another seed, other bits (positions and, through the transfers,
// the fields).
TEST(Seeding, SameSeedSameBits) {
  auto run = [](int seed) {
    const Case c = test_cases::taylor_green(2, 16, "graphics", 0.0, 0.01, 1.0, 0.0, 2.0,
                                            {"apic.seed=" + std::to_string(seed)});
    Simulation<2> s(c);
    for (int n = 0; n < 3; ++n) s.advance(s.choose_dt(c.time.end));
    return s.particles();
  };
  const auto a = run(1), b = run(1), c = run(2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(Particle<2>)));
  ASSERT_EQ(a.size(), c.size());
  EXPECT_NE(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(Particle<2>)));
  // The stream itself: 53-bit uniforms in [0, 1), reproducible from the raw engine.
  UniformStream u(42);
  std::mt19937_64 raw(42);
  for (int i = 0; i < 100; ++i) {
    const double x = u.next();
    EXPECT_EQ(x, static_cast<double>(raw() >> 11) * 0x1.0p-53);
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
}

}  // namespace
}  // namespace mpapic
