#pragma once
// Matrix-free preconditioned conjugate gradient (Hestenes-Stiefel with z = M^-1 r), used for
// the pressure Poisson problem and for implicit viscosity. A and M must be symmetric positive
// (semi-)definite; a null space of A is handled by projecting it out of b, z and x.

#include <cmath>
#include <cstddef>
#include <vector>

namespace mpapic {

struct CgResult {
  int iterations = 0;
  double relative_residual = 0;
  bool converged = false;
};

namespace cg_vector {

// Below this many entries a loop runs serially: the OpenMP fork/join costs about as much as
// the loop, and every parallel region is a barrier that stalls when a thread is descheduled
// on a shared machine.
inline constexpr std::ptrdiff_t parallel_threshold = 32768;

inline double dot(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = static_cast<std::ptrdiff_t>(a.size());
  double s = 0;
#pragma omp parallel for reduction(+ : s) schedule(static) if (n > parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

inline void remove_mean(std::vector<double>& v) {
  if (v.empty()) return;
  const auto n = static_cast<std::ptrdiff_t>(v.size());
  double s = 0;
#pragma omp parallel for reduction(+ : s) schedule(static) if (n > parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) s += v[i];
  const double mean = s / static_cast<double>(n);
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) v[i] -= mean;
}

}  // namespace cg_vector

// The vectors of one solve; keep one across solves to avoid reallocating (and page-faulting)
// them every time.
struct CgWorkspace {
  std::vector<double> b, r, z, p, q;
};

// General form: project_null(v) removes the null space of A from v in place (identity for a
// non-singular A). Solves A x = P b; the relative residual is ||P b - A x|| / ||P b||.
template <class ApplyA, class ApplyM, class ProjectNull>
CgResult conjugate_gradient_projected(ApplyA&& apply_a, ApplyM&& apply_m, ProjectNull&& project_null,
                                      const std::vector<double>& b_in, std::vector<double>& x,
                                      double relative_tolerance, int max_iterations,
                                      CgWorkspace& work) {
  using namespace cg_vector;
  CgResult result;
  const std::size_t n = b_in.size();
  x.resize(n, 0.0);
  std::vector<double>& b = work.b;
  b = b_in;
  project_null(b);
  const double b_norm = std::sqrt(dot(b, b));
  if (b_norm == 0.0) {
    x.assign(n, 0.0);
    result.converged = true;
    return result;
  }
  project_null(x);
  std::vector<double>& r = work.r, &z = work.z, &p = work.p, &q = work.q;
  r.resize(n);
  z.resize(n);
  q.resize(n);
  apply_a(x, q);
  // r = b - A x
  {
    const auto nn = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) if (nn > parallel_threshold)
    for (std::ptrdiff_t i = 0; i < nn; ++i) r[i] = b[i] - q[i];
  }
  project_null(r);
  double r_norm = std::sqrt(dot(r, r));
  result.relative_residual = r_norm / b_norm;
  if (result.relative_residual <= relative_tolerance) {
    result.converged = true;
    return result;
  }
  apply_m(r, z);
  project_null(z);
  p = z;
  double rz = dot(r, z);
  const auto nn = static_cast<std::ptrdiff_t>(n);
  for (int k = 1; k <= max_iterations; ++k) {
    apply_a(p, q);
    // p.q, then x += alpha p, r -= alpha q with |r|^2: one parallel region.
    double pq = 0, rr = 0;
#pragma omp parallel if (nn > parallel_threshold)
    {
#pragma omp for reduction(+ : pq) schedule(static)
      for (std::ptrdiff_t i = 0; i < nn; ++i) pq += p[i] * q[i];
      if (pq > 0.0) {
        const double alpha = rz / pq;
#pragma omp for reduction(+ : rr) schedule(static)
        for (std::ptrdiff_t i = 0; i < nn; ++i) {
          x[i] += alpha * p[i];
          r[i] -= alpha * q[i];
          rr += r[i] * r[i];
        }
      }
    }
    if (!(pq > 0.0)) break;  // breakdown: A not positive definite on p (or NaN)
    r_norm = std::sqrt(rr);
    result.iterations = k;
    result.relative_residual = r_norm / b_norm;
    if (result.relative_residual <= relative_tolerance) {
      result.converged = true;
      break;
    }
    apply_m(r, z);
    project_null(z);
    // r.z, then p = z + beta p: one parallel region.
    double rz_new = 0;
#pragma omp parallel if (nn > parallel_threshold)
    {
#pragma omp for reduction(+ : rz_new) schedule(static)
      for (std::ptrdiff_t i = 0; i < nn; ++i) rz_new += r[i] * z[i];
      if (rz_new > 0.0) {
        const double beta = rz_new / rz;
#pragma omp for schedule(static)
        for (std::ptrdiff_t i = 0; i < nn; ++i) p[i] = z[i] + beta * p[i];
      }
    }
    if (!(rz_new > 0.0)) break;  // preconditioner not positive definite (or NaN)
    rz = rz_new;
  }
  project_null(x);
  return result;
}

// Solves A x = b. apply_a(in, out) and apply_m(in, out) (preconditioner, z = M^-1 r) write out.
// x holds the initial guess. remove_mean: project the constant null space out of b and the
// iterates (pure-Neumann or periodic Poisson problems).
template <class ApplyA, class ApplyM>
CgResult conjugate_gradient(ApplyA&& apply_a, ApplyM&& apply_m, const std::vector<double>& b,
                            std::vector<double>& x, double relative_tolerance, int max_iterations,
                            bool remove_mean = false) {
  auto project = [remove_mean](std::vector<double>& v) {
    if (remove_mean) cg_vector::remove_mean(v);
  };
  CgWorkspace work;
  return conjugate_gradient_projected(apply_a, apply_m, project, b, x, relative_tolerance,
                                      max_iterations, work);
}

}  // namespace mpapic
