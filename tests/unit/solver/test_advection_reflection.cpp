// Advection-reflection (solver/advection_reflection.md) against Chorin's splitting on the
// exact Taylor-Green vortex at nu = nu_t = 0: v = (sin x cos y, -cos x sin y) is a steady
// Euler flow (its advection term is a gradient), so every loss of amplitude is the scheme's.
// Chorin's projection removes |dt grad p|^2 per step (first order in dt); the reflection
// keeps the first half step's energy and leaves a far smaller divergence for the last.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

struct Result {
  double amplitude;   // A(1) by least squares against the exact shape
  double projection;  // energy the projection phases changed over the run, / E(0)
  long steps;
};

Result run(const std::string& splitting, double cfl) {
  const Case c = test_cases::taylor_green(2, 64, "graphics", 0.0, 0.0, 1.0, 0.0, 1.0,
                                          {"apic.splitting=" + splitting, "time.cfl=" + std::to_string(cfl)});
  Simulation<2> s(c);
  const double e0 = s.kinetic_energy();
  while (s.time() < c.time.end - 1e-12) s.advance(s.choose_dt(c.time.end));
  return {test_cases::fit(s).a, s.budget().change[static_cast<int>(Phase::projection)] / e0, s.step_index()};
}

// Measured at 64^2, t = 1 (11 steps at CFL 1): A(1) = 0.9822 Chorin CFL 1, 0.9911 Chorin
// CFL 0.5, 1.0017 reflection CFL 1; projection dE / E0 = -3.95e-2, -2.21e-2, -1.04e-3.
TEST(AdvectionReflection, BeatsChorinAtHalfTheStep) {
  const Result chorin1 = run("chorin", 1.0), chorin05 = run("chorin", 0.5), reflection1 = run("reflection", 1.0);
  std::printf("chorin CFL 1: A %.6f, projection dE/E0 %.3e, %ld steps\n", chorin1.amplitude, chorin1.projection, chorin1.steps);
  std::printf("chorin CFL 0.5: A %.6f, projection dE/E0 %.3e, %ld steps\n", chorin05.amplitude, chorin05.projection, chorin05.steps);
  std::printf("reflection CFL 1: A %.6f, projection dE/E0 %.3e, %ld steps\n", reflection1.amplitude, reflection1.projection,
              reflection1.steps);
  // Chorin's loss is first order: halving dt halves it (the premise of the comparison).
  EXPECT_GT(1 - chorin1.amplitude, 1.5 * (1 - chorin05.amplitude));
  // The same work (two projections per CFL-1 step): the reflection loses far less.
  EXPECT_EQ(reflection1.steps, chorin1.steps);
  EXPECT_LT(std::abs(1 - reflection1.amplitude), 0.25 * (1 - chorin05.amplitude));
  EXPECT_LT(-reflection1.projection, 0.25 * -chorin05.projection);
}

// The reflection's projection loss is second order in dt (Chorin's is first), so a step
// twice as long costs little: at CFL 2 (two passes of CFL 1, the work of one Chorin step at
// CFL 1) it still loses less than Chorin at CFL 0.5, which does twice that work. channel_2d
// at D/40 relies on this (solver/validation.md, 2026-12-22: St and c_D max move by < 0.3 %
// from CFL 1.15 to 2.8). Measured: reflection CFL 2, 6 steps, A(1) = 1.0005, projection
// dE / E0 = -3.51e-3 against -1.04e-3 in 11 steps at CFL 1: observed order 2.0.
TEST(AdvectionReflection, AtTwiceTheStepStillBeatsChorinAtHalfIt) {
  const Result chorin1 = run("chorin", 1.0), chorin05 = run("chorin", 0.5);
  const Result reflection1 = run("reflection", 1.0), reflection2 = run("reflection", 2.0);
  const double order = std::log(reflection2.projection / reflection1.projection) /
                       std::log(static_cast<double>(reflection1.steps) / static_cast<double>(reflection2.steps));
  std::printf("reflection CFL 2: A %.6f, projection dE/E0 %.3e, %ld steps; order of the projection loss %.2f\n",
              reflection2.amplitude, reflection2.projection, reflection2.steps, order);
  EXPECT_LT(2 * reflection2.steps, chorin1.steps + 2);  // at most the work of Chorin at CFL 1
  EXPECT_GT(order, 1.7);
  EXPECT_LT(std::abs(1 - reflection2.amplitude), 0.5 * (1 - chorin05.amplitude));
  EXPECT_LT(-reflection2.projection, 0.5 * -chorin05.projection);
}

}  // namespace
}  // namespace mpapic
