#include "compare/vorticity.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace mpapic::compare {

namespace {
// Neighbour of point index i at offset d along an axis of n points: -1 outside (non-periodic).
inline int shifted(int i, int d, int n, bool periodic) {
  int j = i + d;
  if (periodic) return ((j % n) + n) % n;
  return (j < 0 || j >= n) ? -1 : j;
}
}  // namespace

std::vector<double> velocity_gradient(const SampleGrid& g, const std::vector<double>& v,
                                      const std::vector<std::uint8_t>& valid) {
  std::vector<double> grad(9 * g.size(), 0.0);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        std::size_t p = g.index(i, j, k);
        if (!valid[p]) continue;
        int ijk[3] = {i, j, k};
        for (int a = 0; a < g.dim; ++a) {
          auto at = [&](int d) -> long {
            int s = shifted(ijk[a], d, g.n[a], g.periodic[a]);
            if (s < 0) return -1;
            int q[3] = {i, j, k};
            q[a] = s;
            std::size_t idx = g.index(q[0], q[1], q[2]);
            return valid[idx] ? long(idx) : -1;
          };
          long pp = at(1), pm = at(-1);
          for (int c = 0; c < 3; ++c) {
            double d = 0;
            auto f = [&](long idx) { return v[3 * idx + c]; };
            if (pp >= 0 && pm >= 0) {
              d = (f(pp) - f(pm)) / (2 * g.h);
            } else if (pp >= 0) {
              long p2 = at(2);
              d = p2 >= 0 ? (-3 * f(p) + 4 * f(pp) - f(p2)) / (2 * g.h) : (f(pp) - f(p)) / g.h;
            } else if (pm >= 0) {
              long m2 = at(-2);
              d = m2 >= 0 ? (3 * f(p) - 4 * f(pm) + f(m2)) / (2 * g.h) : (f(p) - f(pm)) / g.h;
            }
            grad[9 * p + 3 * c + a] = d;
          }
        }
      }
  return grad;
}

std::vector<double> vorticity(const std::vector<double>& grad) {
  std::size_t n = grad.size() / 9;
  std::vector<double> w(3 * n);
  for (std::size_t p = 0; p < n; ++p) {
    const double* G = &grad[9 * p];  // G[3 i + j] = du_i/dx_j
    w[3 * p + 0] = G[3 * 2 + 1] - G[3 * 1 + 2];
    w[3 * p + 1] = G[3 * 0 + 2] - G[3 * 2 + 0];
    w[3 * p + 2] = G[3 * 1 + 0] - G[3 * 0 + 1];
  }
  return w;
}

std::vector<double> vortex_indicator(const SampleGrid& g, const std::vector<double>& grad) {
  std::size_t n = grad.size() / 9;
  std::vector<double> q(n);
  for (std::size_t p = 0; p < n; ++p) {
    const double* G = &grad[9 * p];
    if (g.dim == 2) {
      double sn = G[0] - G[4], ss = G[3] + G[1], om = G[3] - G[1];
      q[p] = sn * sn + ss * ss - om * om;
    } else {
      Eigen::Matrix3d J;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) J(a, b) = G[3 * a + b];
      Eigen::Matrix3d S = 0.5 * (J + J.transpose()), O = 0.5 * (J - J.transpose());
      Eigen::Matrix3d M = S * S + O * O;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(M, Eigen::EigenvaluesOnly);
      q[p] = es.eigenvalues()[1];  // ascending: the middle one is lambda2
    }
  }
  return q;
}

int count_regions_below(const SampleGrid& g, const std::vector<double>& ind, const std::vector<std::uint8_t>& valid,
                        double threshold, int min_cells) {
  std::vector<std::uint8_t> seen(g.size(), 0);
  std::vector<std::size_t> stack;
  int regions = 0;
  for (std::size_t start = 0; start < g.size(); ++start) {
    if (seen[start] || !valid[start] || !(ind[start] < threshold)) continue;
    int cells = 0;
    stack.assign(1, start);
    seen[start] = 1;
    while (!stack.empty()) {
      std::size_t p = stack.back();
      stack.pop_back();
      ++cells;
      int ijk[3] = {int(p % g.n[0]), int((p / g.n[0]) % g.n[1]), int(p / (std::size_t(g.n[0]) * g.n[1]))};
      for (int a = 0; a < g.dim; ++a)
        for (int d : {-1, 1}) {
          int s = shifted(ijk[a], d, g.n[a], g.periodic[a]);
          if (s < 0) continue;
          int q[3] = {ijk[0], ijk[1], ijk[2]};
          q[a] = s;
          std::size_t idx = g.index(q[0], q[1], q[2]);
          if (!seen[idx] && valid[idx] && ind[idx] < threshold) seen[idx] = 1, stack.push_back(idx);
        }
    }
    if (cells >= min_cells) ++regions;
  }
  return regions;
}

int count_vortices(const SampleGrid& g, const std::vector<double>& ind, const std::vector<std::uint8_t>& valid, int min_cells) {
  if (g.dim == 3) return count_regions_below(g, ind, valid, 0.0, min_cells);
  double s = 0, s2 = 0;
  std::size_t n = 0;
  for (std::size_t p = 0; p < ind.size(); ++p)
    if (valid[p]) s += ind[p], s2 += ind[p] * ind[p], ++n;
  if (n == 0) return 0;
  double mean = s / n, sigma = std::sqrt(std::max(s2 / n - mean * mean, 0.0));
  if (sigma == 0) return 0;
  return count_regions_below(g, ind, valid, -0.2 * sigma, min_cells);
}

FieldStatistics field_statistics(const SampleGrid& g, const std::vector<double>& v, const std::vector<double>& omega,
                                 const std::vector<double>& ind, const std::vector<double>& micro, double theta,
                                 const std::vector<std::uint8_t>& valid, int min_cells) {
  FieldStatistics st;
  std::size_t n = 0;
  double ke = 0, ens = 0, me = 0;
  for (std::size_t p = 0; p < valid.size(); ++p) {
    if (!valid[p]) continue;
    ++n;
    for (int c = 0; c < 3; ++c) {
      ke += v[3 * p + c] * v[3 * p + c];
      ens += omega[3 * p + c] * omega[3 * p + c];
      if (!micro.empty()) me += micro[3 * p + c] * micro[3 * p + c];
    }
  }
  if (n == 0) return st;
  st.kinetic_energy = 0.5 * ke / n;
  st.enstrophy = 0.5 * ens / n;
  st.vorticity_rms = std::sqrt(ens / n);
  if (!micro.empty()) st.microrotation_energy = 0.5 * theta * me / n;
  // Moments of the PDF samples (omega_z in 2D, pooled components in 3D).
  double s1 = 0, cnt = 0, amax = 0;
  for_each_vorticity_sample(g, omega, valid, [&](double w) { s1 += w, cnt += 1, amax = std::max(amax, std::abs(w)); });
  double mean = s1 / cnt, m2 = 0, m3 = 0, m4 = 0;
  for_each_vorticity_sample(g, omega, valid, [&](double w) {
    double d = w - mean;
    m2 += d * d, m3 += d * d * d, m4 += d * d * d * d;
  });
  m2 /= cnt, m3 /= cnt, m4 /= cnt;
  st.vorticity_mean = g.dim == 2 ? mean : [&] {
    double s = 0;
    for (std::size_t p = 0; p < valid.size(); ++p)
      if (valid[p]) s += std::sqrt(omega[3 * p] * omega[3 * p] + omega[3 * p + 1] * omega[3 * p + 1] + omega[3 * p + 2] * omega[3 * p + 2]);
    return s / n;
  }();
  st.vorticity_skewness = m2 > 0 ? m3 / std::pow(m2, 1.5) : 0.0;
  st.vorticity_flatness = m2 > 0 ? m4 / (m2 * m2) : 0.0;
  st.vorticity_max_abs = amax;
  st.vortex_count = count_vortices(g, ind, valid, min_cells);
  return st;
}

}  // namespace mpapic::compare
