// Conjugate gradient on systems with known solutions.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <random>
#include <numbers>
#include <vector>

#include "solver/conjugate_gradient.hpp"

namespace {

using mpapic::conjugate_gradient;

// Dirichlet 1D Laplacian (2, -1) tridiagonal, scaled by 1/h^2, and its Jacobi preconditioner.
struct DirichletLaplacian1d {
  int n;
  double h;
  void operator()(const std::vector<double>& in, std::vector<double>& out) const {
    out.resize(in.size());
    for (int i = 0; i < n; ++i) {
      const double l = i > 0 ? in[i - 1] : 0.0, r = i + 1 < n ? in[i + 1] : 0.0;
      out[i] = (2 * in[i] - l - r) / (h * h);
    }
  }
};

// Checks the solver reaches the exact discrete solution of -u'' = pi^2 sin(pi x), u(0)=u(1)=0:
// the right-hand side is built from the chosen discrete solution, so x must match it to the
// tolerance, and the returned residual must be the true one.
TEST(ConjugateGradient, SolvesDirichletLaplacianToTolerance) {
  const int n = 200;
  const double h = 1.0 / (n + 1);
  DirichletLaplacian1d a{n, h};
  std::vector<double> exact(n), b;
  for (int i = 0; i < n; ++i) exact[i] = std::sin(std::numbers::pi * (i + 1) * h) + 0.3 * std::cos(7.0 * i * h);
  a(exact, b);
  auto jacobi = [&](const std::vector<double>& r, std::vector<double>& z) {
    z.resize(r.size());
    for (std::size_t i = 0; i < r.size(); ++i) z[i] = r[i] * h * h / 2;
  };
  std::vector<double> x(n, 0.0);
  const auto res = conjugate_gradient(a, jacobi, b, x, 1e-12, 1000);
  EXPECT_TRUE(res.converged);
  EXPECT_LE(res.relative_residual, 1e-12);
  // CG is exact in at most n steps in exact arithmetic; it must not need many more.
  EXPECT_LE(res.iterations, n + 20);
  std::vector<double> ax;
  a(x, ax);
  double rr = 0, bb = 0, err = 0;
  for (int i = 0; i < n; ++i) {
    rr += (b[i] - ax[i]) * (b[i] - ax[i]);
    bb += b[i] * b[i];
    err = std::max(err, std::abs(x[i] - exact[i]));
  }
  EXPECT_NEAR(std::sqrt(rr / bb), res.relative_residual, 1e-13);
  EXPECT_LT(err, 1e-7);
}

// Zero right-hand side: x = 0 after 0 iterations, whatever the initial guess.
TEST(ConjugateGradient, ZeroRightHandSideGivesZero) {
  DirichletLaplacian1d a{10, 0.1};
  auto identity = [](const std::vector<double>& r, std::vector<double>& z) { z = r; };
  std::vector<double> b(10, 0.0), x(10, 3.0);
  const auto res = conjugate_gradient(a, identity, b, x, 1e-10, 100);
  EXPECT_TRUE(res.converged);
  EXPECT_EQ(res.iterations, 0);
  for (double v : x) EXPECT_EQ(v, 0.0);
}

// Periodic 1D Laplacian: singular with the constants as null space. With remove_mean the
// solver must (a) drop the incompatible constant part of b, (b) return the zero-mean solution.
TEST(ConjugateGradient, RemoveMeanSolvesSingularPeriodicLaplacian) {
  const int n = 128;
  const double h = 2 * std::numbers::pi / n;
  auto a = [&](const std::vector<double>& in, std::vector<double>& out) {
    out.resize(in.size());
    for (int i = 0; i < n; ++i)
      out[i] = (2 * in[i] - in[(i + n - 1) % n] - in[(i + 1) % n]) / (h * h);
  };
  auto identity = [](const std::vector<double>& r, std::vector<double>& z) { z = r; };
  std::vector<double> exact(n), b;
  double mean = 0;
  for (int i = 0; i < n; ++i) mean += exact[i] = std::cos(i * h) + 0.5 * std::sin(3 * i * h) + 0.2 * (i % 5);
  mean /= n;
  for (double& v : exact) v -= mean;
  a(exact, b);
  for (double& v : b) v += 4.0;  // incompatible constant part: must be projected out
  std::vector<double> x(n, 1.0);
  const auto res = conjugate_gradient(a, identity, b, x, 1e-12, 2000, true);
  EXPECT_TRUE(res.converged);
  double err = 0, xmean = 0;
  for (int i = 0; i < n; ++i) {
    err = std::max(err, std::abs(x[i] - exact[i]));
    xmean += x[i];
  }
  EXPECT_LT(err, 1e-8);
  EXPECT_LT(std::abs(xmean / n), 1e-12);
  // Without the projection the incompatible system cannot reach the tolerance.
  std::vector<double> y(n, 0.0);
  const auto bad = conjugate_gradient(a, identity, b, y, 1e-12, 300, false);
  EXPECT_FALSE(bad.converged);
}

// The sums of the Krylov solvers run in fixed blocks (cg_vector::blocked_sum): their value
// is the true sum to round-off, and their bits, and so every iterate's, do not depend on the
// thread count (a vector longer than the parallel threshold, 1 and 2 threads).
TEST(ConjugateGradient, SumsAndIteratesTheSameOnOneAndTwoThreads) {
  const int n = 3 * static_cast<int>(mpapic::cg_vector::parallel_threshold) + 13;  // parallel, with a tail
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::vector<double> u(n), v(n);
  long double exact = 0;
  for (int i = 0; i < n; ++i) {
    u[i] = uniform(rng);
    v[i] = uniform(rng);
    exact += static_cast<long double>(u[i]) * v[i];
  }
  // -u'' + u on a ring: well conditioned, so 25 iterations move every entry.
  auto a = [&](const std::vector<double>& in, std::vector<double>& out) {
    out.resize(in.size());
    for (int i = 0; i < n; ++i) out[i] = 3 * in[i] - in[(i + n - 1) % n] - in[(i + 1) % n];
  };
  auto identity = [](const std::vector<double>& r, std::vector<double>& z) { z = r; };
  double dot[2];
  std::vector<double> x[2];
  for (int threads = 1; threads <= 2; ++threads) {
    omp_set_num_threads(threads);
    dot[threads - 1] = mpapic::cg_vector::dot(u, v);
    x[threads - 1].assign(n, 0.0);
    conjugate_gradient(a, identity, u, x[threads - 1], 1e-30, 25);
  }
  omp_set_num_threads(1);  // single_thread.cpp's setting for the other tests
  EXPECT_NEAR(dot[0], static_cast<double>(exact), 1e-13 * std::sqrt(static_cast<double>(n)));
  EXPECT_EQ(std::memcmp(&dot[0], &dot[1], sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(x[0].data(), x[1].data(), sizeof(double) * n), 0);
}

}  // namespace
