#include "compare/vorticity.hpp"

#include <algorithm>
#include <cmath>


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
          // The neighbour at offset d lies beyond a free-slip side of the domain (the
          // wall h/2 beyond this point): its ghost is this point's mirror image.
          auto mirror = [&](int d) {
            const int s = ijk[a] + d;
            return !g.periodic[a] && (s < 0 || s >= g.n[a]) && g.side[2 * a + (d > 0 ? 1 : 0)] == SideType::free_slip;
          };
          const bool gm = pm < 0 && pp >= 0 && mirror(-1), gp = pp < 0 && pm >= 0 && mirror(1);
          for (int c = 0; c < 3; ++c) {
            double d = 0;
            auto f = [&](long idx) { return v[3 * idx + c]; };
            // Free-slip ghost: tangential components even (ghost = f(p)), the normal one odd
            // (ghost = -f(p)); central differences through it. No-slip, inflow and outflow
            // sides and solids keep the one-sided stencil (at a no-slip wall it is exact for
            // a parabolic profile, where the odd ghost 2 u_wall - f(p) is only first order:
            // compare/vortex_statistics.md, test NoSlipWallKeepsTheOneSidedStencil).
            const double ghost_sign = c == a ? -1.0 : 1.0;
            if (pp >= 0 && pm >= 0) {
              d = (f(pp) - f(pm)) / (2 * g.h);
            } else if (gm) {
              d = (f(pp) - ghost_sign * f(p)) / (2 * g.h);
            } else if (gp) {
              d = (ghost_sign * f(p) - f(pm)) / (2 * g.h);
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

std::vector<double> q_criterion(const SampleGrid& g, const std::vector<double>& grad) {
  std::size_t n = grad.size() / 9;
  std::vector<double> q(n);
  for (std::size_t p = 0; p < n; ++p) {
    const double* G = &grad[9 * p];  // G[3 i + j] = du_i/dx_j
    if (g.dim == 2) {
      // |S|^2 = (s_n^2 + s_s^2) / 2, |Omega|^2 = omega^2 / 2: Q = -(s_n^2 + s_s^2 - omega^2) / 4.
      double sn = G[0] - G[4], ss = G[3] + G[1], om = G[3] - G[1];
      q[p] = -0.25 * (sn * sn + ss * ss - om * om);
    } else {
      double s2 = 0, o2 = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double s = 0.5 * (G[3 * a + b] + G[3 * b + a]), o = 0.5 * (G[3 * a + b] - G[3 * b + a]);
          s2 += s * s, o2 += o * o;
        }
      q[p] = 0.5 * (o2 - s2);
    }
  }
  return q;
}

int count_regions_above(const SampleGrid& g, const std::vector<double>& field, const std::vector<std::uint8_t>& valid,
                        double threshold, int min_cells) {
  std::vector<std::uint8_t> seen(g.size(), 0);
  std::vector<std::size_t> stack;
  int regions = 0;
  auto inside = [&](std::size_t p) { return valid[p] && field[p] > threshold; };
  for (std::size_t start = 0; start < g.size(); ++start) {
    if (seen[start] || !inside(start)) continue;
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
          if (!seen[idx] && inside(idx)) seen[idx] = 1, stack.push_back(idx);
        }
    }
    if (cells >= min_cells) ++regions;
  }
  return regions;
}

std::optional<double> vortex_threshold(const SampleGrid& g, const std::vector<double>& q, const std::vector<double>& omega,
                                       const std::vector<std::uint8_t>& valid, const VortexRule& rule) {
  if (g.dim == 2) {
    // sigma of Q (= sigma of Q_ow / 4): the sums are Q_ow's scaled by powers of 2, so the
    // decisions are those of the Okubo-Weiss rule exactly.
    double s = 0, s2 = 0;
    std::size_t n = 0;
    for (std::size_t p = 0; p < q.size(); ++p)
      if (valid[p]) s += q[p], s2 += q[p] * q[p], ++n;
    if (n == 0) return std::nullopt;
    double mean = s / n, sigma = std::sqrt(std::max(s2 / n - mean * mean, 0.0));
    if (sigma == 0) return std::nullopt;
    return 0.2 * sigma;
  }
  // <|Omega|^2> = <|omega|^2> / 2.
  double o2 = 0;
  std::size_t n = 0;
  for (std::size_t p = 0; p < valid.size(); ++p)
    if (valid[p]) o2 += 0.5 * (omega[3 * p] * omega[3 * p] + omega[3 * p + 1] * omega[3 * p + 1] + omega[3 * p + 2] * omega[3 * p + 2]), ++n;
  if (n == 0 || o2 == 0) return std::nullopt;
  return rule.q_threshold_3d * o2 / n;
}

int count_vortices(const SampleGrid& g, const std::vector<double>& q, const std::vector<double>& omega,
                   const std::vector<std::uint8_t>& valid, const VortexRule& rule) {
  auto t = vortex_threshold(g, q, omega, valid, rule);
  return t ? count_regions_above(g, q, valid, *t, rule.min_cells) : 0;
}

FieldStatistics field_statistics(const SampleGrid& g, const std::vector<double>& v, const std::vector<double>& omega,
                                 const std::vector<double>& q, const std::vector<double>& micro, double theta,
                                 const std::vector<std::uint8_t>& valid, const VortexRule& rule) {
  FieldStatistics st;
  std::size_t n = 0;
  double ke = 0, ens = 0, me = 0, hel = 0;
  for (std::size_t p = 0; p < valid.size(); ++p) {
    if (!valid[p]) continue;
    ++n;
    for (int c = 0; c < 3; ++c) {
      ke += v[3 * p + c] * v[3 * p + c];
      ens += omega[3 * p + c] * omega[3 * p + c];
      hel += v[3 * p + c] * omega[3 * p + c];
      if (!micro.empty()) me += micro[3 * p + c] * micro[3 * p + c];
    }
  }
  if (n == 0) return st;
  st.kinetic_energy = 0.5 * ke / n;
  st.enstrophy = 0.5 * ens / n;
  st.vorticity_rms = std::sqrt(ens / n);
  if (!micro.empty()) st.microrotation_energy = 0.5 * theta * me / n;
  // Moments of the PDF samples (omega_z in 2D, pooled components in 3D).
  const Moments pooled = sample_moments([&](auto&& f) { for_each_vorticity_sample(g, omega, valid, f); });
  double amax = 0;
  for_each_vorticity_sample(g, omega, valid, [&](double w) { amax = std::max(amax, std::abs(w)); });
  st.vorticity_skewness = pooled.skewness;
  st.vorticity_flatness = pooled.flatness;
  st.vorticity_max_abs = amax;
  if (g.dim == 2) {
    st.vorticity_mean = pooled.mean;
  } else {
    auto magnitude = [&](std::size_t p) {
      return std::sqrt(omega[3 * p] * omega[3 * p] + omega[3 * p + 1] * omega[3 * p + 1] + omega[3 * p + 2] * omega[3 * p + 2]);
    };
    const Moments mag = sample_moments([&](auto&& f) {
      for (std::size_t p = 0; p < valid.size(); ++p)
        if (valid[p]) f(magnitude(p));
    });
    st.vorticity_mean = mag.mean;
    st.magnitude_skewness = mag.skewness;
    st.magnitude_flatness = mag.flatness;
    for (int c = 0; c < 3; ++c) {
      const Moments mc = sample_moments([&](auto&& f) {
        for (std::size_t p = 0; p < valid.size(); ++p)
          if (valid[p]) f(omega[3 * p + c]);
      });
      st.component_skewness[c] = mc.skewness;
      st.component_flatness[c] = mc.flatness;
    }
    st.helicity = hel / n;
    if (ke > 0 && ens > 0) st.relative_helicity = hel / std::sqrt(ke * ens);
  }
  st.vortex_count = count_vortices(g, q, omega, valid, rule);
  return st;
}

}  // namespace mpapic::compare
