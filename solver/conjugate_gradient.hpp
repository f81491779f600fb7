#pragma once
// Matrix-free preconditioned conjugate gradient (Hestenes-Stiefel with z = M^-1 r), used for
// the pressure Poisson problem and for implicit viscosity. A and M must be symmetric positive
// (semi-)definite; a null space of A is handled by projecting it out of b, z and x.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "solver/kernels.hpp"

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

// Sums run in fixed blocks of entries, each block in 8 interleaved partial sums (two Lanes4)
// and the block sums added in block order. One running sum would make every add wait for the
// one before it (about 4 cycles an entry: a third of a pressure solve at 256^2 went there),
// and the bits of a fixed blocking do not depend on the thread count.
inline constexpr std::size_t sum_block = 2048;

inline std::size_t sum_blocks(std::size_t n) { return (n + sum_block - 1) / sum_block; }

// partial[k] = the sum of block k of term over [0, n): term4(i) gives entries i .. i + 3 in
// lanes, term1(i) entry i (the block's tail); either may also update entry i's vectors. A
// worksharing loop: inside a parallel region the team shares the blocks (and meets at its
// end), outside it runs on the calling thread.
template <class Term4, class Term1>
void block_sums(std::size_t n, Term4& term4, Term1& term1, std::vector<double>& partial) {
  const auto blocks = static_cast<std::ptrdiff_t>(sum_blocks(n));
  auto one = [&](std::size_t k) MPAPIC_INLINE {
    const std::size_t lo = k * sum_block, hi = std::min(n, lo + sum_block);
    Lanes4 s0{}, s1{};
    std::size_t i = lo;
    for (; i + 8 <= hi; i += 8) {
      s0 += term4(i);
      s1 += term4(i + 4);
    }
    double tail = 0;
    for (; i < hi; ++i) tail += term1(i);
    partial[k] = lane_sum(s0 + s1) + tail;
  };
#pragma omp for schedule(static)
  for (std::ptrdiff_t k = 0; k < blocks; ++k) for_each_in(static_cast<std::size_t>(k), static_cast<std::size_t>(k) + 1, one);
}

inline double total(const std::vector<double>& partial, std::size_t n) {
  double s = 0;
  for (std::size_t k = 0; k < sum_blocks(n); ++k) s += partial[k];
  return s;
}

// sum of term over [0, n), in parallel above the threshold.
template <class Term4, class Term1>
double blocked_sum(std::size_t n, Term4&& term4, Term1&& term1) {
  thread_local std::vector<double> scratch;
  std::vector<double>& partial = scratch;  // the caller's, also inside the region
  partial.resize(sum_blocks(n));
#pragma omp parallel if (static_cast<std::ptrdiff_t>(n) > parallel_threshold)
  block_sums(n, term4, term1, partial);
  return total(partial, n);
}

// The terms of x . y for block_sums / blocked_sum: four products in lanes, and one.
inline auto product_terms(const double* x, const double* y) {
  return std::pair{[x, y](std::size_t i) MPAPIC_INLINE { return load_lanes(x + i) * load_lanes(y + i); },
                   [x, y](std::size_t i) MPAPIC_INLINE { return x[i] * y[i]; }};
}

inline double dot(const std::vector<double>& a, const std::vector<double>& b) {
  auto [four, one] = product_terms(a.data(), b.data());
  return blocked_sum(a.size(), four, one);
}

// to = from, in parallel above the threshold: a serial copy would also pull both vectors
// into the calling thread's cache, and the other thread would fetch its rows back.
inline void copy(const std::vector<double>& from, std::vector<double>& to) {
  to.resize(from.size());
  const auto n = static_cast<std::ptrdiff_t>(from.size());
  const double* f = from.data();
  double* t = to.data();
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) t[i] = f[i];
}

inline void remove_mean(std::vector<double>& v) {
  if (v.empty()) return;
  const auto n = static_cast<std::ptrdiff_t>(v.size());
  const double* x = v.data();
  const double s = blocked_sum(
      v.size(), [&](std::size_t i) MPAPIC_INLINE { return load_lanes(x + i); }, [&](std::size_t i) MPAPIC_INLINE { return x[i]; });
  const double mean = s / static_cast<double>(n);
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::ptrdiff_t i = 0; i < n; ++i) v[i] -= mean;
}

}  // namespace cg_vector

// The vectors of one solve; keep one across solves to avoid reallocating (and page-faulting)
// them every time.
struct CgWorkspace {
  std::vector<double> b, r, z, p, q;
  std::vector<double> partial[2];  // block sums (cg_vector::block_sums) of the two reductions of a region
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
  copy(b_in, b);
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
  copy(z, p);
  double rz = dot(r, z);
  const auto nn = static_cast<std::ptrdiff_t>(n);
  double* xd = x.data();
  double *rd = r.data(), *zd = z.data(), *pd = p.data(), *qd = q.data();
  for (auto& part : work.partial) part.resize(sum_blocks(n));
  std::vector<double>&first = work.partial[0], &second = work.partial[1];
  for (int k = 1; k <= max_iterations; ++k) {
    apply_a(p, q);
    // p.q, then x += alpha p, r -= alpha q with |r|^2: one parallel region. Every thread
    // adds the block sums itself (the same bits), so no thread waits for another to.
    double pq = 0, rr = 0;
#pragma omp parallel if (nn > parallel_threshold)
    {
      auto [pq4, pq1] = product_terms(pd, qd);
      block_sums(n, pq4, pq1, first);
      const double pq_all = total(first, n);
      if (pq_all > 0.0) {
        const double alpha = rz / pq_all;
        auto update4 = [&](std::size_t i) MPAPIC_INLINE {
          store_lanes(xd + i, load_lanes(xd + i) + alpha * load_lanes(pd + i));
          const Lanes4 ri = load_lanes(rd + i) - alpha * load_lanes(qd + i);
          store_lanes(rd + i, ri);
          return ri * ri;
        };
        auto update1 = [&](std::size_t i) MPAPIC_INLINE {
          xd[i] += alpha * pd[i];
          rd[i] -= alpha * qd[i];
          return rd[i] * rd[i];
        };
        block_sums(n, update4, update1, second);
      }
#pragma omp single
      {
        pq = pq_all;
        if (pq > 0.0) rr = total(second, n);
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
      auto [rz4, rz1] = product_terms(rd, zd);
      block_sums(n, rz4, rz1, first);
      const double rz_all = total(first, n);
      if (rz_all > 0.0) {
        const double beta = rz_all / rz;
#pragma omp for schedule(static)
        for (std::ptrdiff_t i = 0; i < nn; ++i) pd[i] = zd[i] + beta * pd[i];
      }
#pragma omp single nowait
      rz_new = rz_all;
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
