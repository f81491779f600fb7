#pragma once
// Preconditioned MINRES (Paige & Saunders 1975) for symmetric, possibly indefinite A with a
// symmetric positive definite preconditioner M: the Lanczos process of M^-1 A with Givens
// rotations, minimising ||A x - b||_{M^-1} over the Krylov space. Used where CG breaks down:
// the coupled implicit exchange of the graphics model, whose growing mode makes I - dt L
// indefinite (solver/implicit_exchange.md).

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "solver/conjugate_gradient.hpp"

namespace mpapic {

// x holds the initial guess. The stopping test is on the preconditioned residual estimate
// relative to its initial value; the result carries the true relative 2-norm residual
// ||b - A x|| / ||b||, recomputed at the end.
template <class ApplyA, class ApplyM>
CgResult minres(ApplyA&& apply_a, ApplyM&& apply_m, const std::vector<double>& b, std::vector<double>& x,
                double relative_tolerance, int max_iterations) {
  using namespace cg_vector;
  CgResult result;
  const std::size_t n = b.size();
  x.resize(n, 0.0);
  const double b_norm = std::sqrt(dot(b, b));
  if (b_norm == 0.0) {
    x.assign(n, 0.0);
    result.converged = true;
    return result;
  }
  std::vector<double> r1(n), r2(n), y(n), v(n), w(n, 0.0), w1(n, 0.0), w2(n, 0.0);
  apply_a(x, y);
  for (std::size_t i = 0; i < n; ++i) r1[i] = b[i] - y[i];
  apply_m(r1, y);
  double beta1 = dot(r1, y);
  if (!(beta1 >= 0.0)) return result;  // preconditioner not positive definite (or NaN)
  beta1 = std::sqrt(beta1);
  const auto true_residual = [&] {
    std::vector<double> ax(n);
    apply_a(x, ax);
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += (b[i] - ax[i]) * (b[i] - ax[i]);
    return std::sqrt(s) / b_norm;
  };
  if (beta1 == 0.0) {
    result.relative_residual = true_residual();
    result.converged = true;
    return result;
  }
  r2 = r1;
  double beta = beta1, old_beta = 0, dbar = 0, epsilon = 0, phibar = beta1, cs = -1, sn = 0;
  for (int k = 1; k <= max_iterations; ++k) {
    // Lanczos step: v = y / beta, y = A v - (beta / old_beta) r1 - (alpha / beta) r2.
    const double s = 1.0 / beta;
    for (std::size_t i = 0; i < n; ++i) v[i] = s * y[i];
    apply_a(v, y);
    if (k >= 2)
      for (std::size_t i = 0; i < n; ++i) y[i] -= (beta / old_beta) * r1[i];
    const double alpha = dot(v, y);
    for (std::size_t i = 0; i < n; ++i) y[i] -= (alpha / beta) * r2[i];
    std::swap(r1, r2);
    r2 = y;
    apply_m(r2, y);
    old_beta = beta;
    beta = dot(r2, y);
    if (!(beta >= 0.0)) break;
    beta = std::sqrt(beta);
    // Apply the previous rotation, then make the next one.
    const double old_epsilon = epsilon;
    const double delta = cs * dbar + sn * alpha;
    const double gbar = sn * dbar - cs * alpha;
    epsilon = sn * beta;
    dbar = -cs * beta;
    const double gamma = std::max(std::hypot(gbar, beta), std::numeric_limits<double>::min());
    cs = gbar / gamma;
    sn = beta / gamma;
    const double phi = cs * phibar;
    phibar *= sn;
    // Search direction and update.
    std::swap(w1, w2);
    std::swap(w2, w);
    for (std::size_t i = 0; i < n; ++i) {
      w[i] = (v[i] - old_epsilon * w1[i] - delta * w2[i]) / gamma;
      x[i] += phi * w[i];
    }
    result.iterations = k;
    if (phibar <= relative_tolerance * beta1 || beta == 0.0) {
      result.converged = true;
      break;
    }
  }
  result.relative_residual = true_residual();
  // The estimate is in the M^-1 norm; accept on the true residual too.
  result.converged = result.converged || result.relative_residual <= relative_tolerance;
  return result;
}

}  // namespace mpapic
