#pragma once
// APIC transfers (Jiang et al. 2015) between particles and the staggered grid, one scalar
// channel at a time (each velocity component on its faces, each microrotation component
// on its nodes / edges), for a B-spline kernel K (kernels.hpp).
//
// P2G: m_i q_i = sum_p w_ip (q_p + c_p . (x_i - x_p)),  m_i = sum_p w_ip.
// G2P: q_p = sum_i w_ip q_i,  c_p = D^-1 sum_i w_ip q_i (x_i - x_p)  (quadratic, D = h^2/4)
//                              c_p = sum_i grad w_ip q_i                 (linear).
// A linear field q = a + g.x survives P2G then G2P exactly with c = g (the sign: c is
// the gradient of q, as the x_i - x_p in both sums says).
// Stencil nodes outside a non-periodic axis are dropped; G2P renormalises by the weight
// it kept and takes the least-squares gradient there, so a linear field survives next to walls.

#include <array>
#include <cmath>
#include <vector>

#include "solver/kernels.hpp"
#include "solver/mac_grid.hpp"
#include "solver/particles.hpp"

namespace mpapic {

// The kernel stencil of a particle at x for samples at staggering s.
template <int Dim, class K>
struct Stencil {
  Index<Dim> base{};
  double w[Dim][K::width];
  double dw[Dim][K::width];
  double f[Dim];  // particle position minus base, in grid units

  Stencil(const GridShape<Dim>& g, const Staggering<Dim>& s, const std::array<double, Dim>& x) {
    for (int a = 0; a < Dim; ++a) {
      const double u = (x[a] - g.origin[a]) / g.h - (s[a] ? 0.5 : 0.0);
      base[a] = K::stencil(u, w[a], dw[a]);
      f[a] = u - base[a];
    }
  }

  // Calls visit(linear index, weight, offset x_i - x_p (length), gradient of weight) for
  // each stencil node inside the array.
  template <class Visit>
  void for_each(const GridShape<Dim>& g, const Index<Dim>& dims, Visit&& visit) const {
    constexpr int W = K::width;
    // Per axis: the wrapped index of each stencil offset, or -1 outside a non-periodic axis.
    int idx[Dim][W];
    for (int a = 0; a < Dim; ++a)
      for (int o = 0; o < W; ++o) {
        int i = base[a] + o;
        if (g.periodic[a]) {
          i %= g.n[a];
          if (i < 0) i += g.n[a];
        } else if (i < 0 || i >= dims[a]) {
          i = -1;
        }
        idx[a][o] = i;
      }
    const double ih = 1.0 / g.h;
    std::array<double, Dim> offset, grad;
    if constexpr (Dim == 2) {
      for (int oy = 0; oy < W; ++oy) {
        if (idx[1][oy] < 0) continue;
        offset[1] = (oy - f[1]) * g.h;
        const std::size_t row = static_cast<std::size_t>(idx[1][oy]) * dims[0];
        for (int ox = 0; ox < W; ++ox) {
          if (idx[0][ox] < 0) continue;
          offset[0] = (ox - f[0]) * g.h;
          grad[0] = dw[0][ox] * w[1][oy] * ih;
          grad[1] = w[0][ox] * dw[1][oy] * ih;
          visit(row + idx[0][ox], w[0][ox] * w[1][oy], offset, grad);
        }
      }
    } else {
      for (int oz = 0; oz < W; ++oz) {
        if (idx[2][oz] < 0) continue;
        offset[2] = (oz - f[2]) * g.h;
        for (int oy = 0; oy < W; ++oy) {
          if (idx[1][oy] < 0) continue;
          offset[1] = (oy - f[1]) * g.h;
          const std::size_t row = (static_cast<std::size_t>(idx[2][oz]) * dims[1] + idx[1][oy]) * dims[0];
          const double wyz = w[1][oy] * w[2][oz];
          for (int ox = 0; ox < W; ++ox) {
            if (idx[0][ox] < 0) continue;
            offset[0] = (ox - f[0]) * g.h;
            grad[0] = dw[0][ox] * wyz * ih;
            grad[1] = w[0][ox] * dw[1][oy] * w[2][oz] * ih;
            grad[2] = w[0][ox] * w[1][oy] * dw[2][oz] * ih;
            visit(row + idx[0][ox], w[0][ox] * wyz, offset, grad);
          }
        }
      }
    }
  }
};

// P2G of every channel: fields[ch] receives the mass-weighted APIC average, masses[ch]
// the kernel mass (0 where no particle reaches).
template <int Dim, class K>
void particles_to_grid(const GridShape<Dim>& g, const std::vector<Particle<Dim>>& particles,
                       std::vector<StaggeredField<Dim>*> fields, std::vector<StaggeredField<Dim>>& masses) {
  const int nch = static_cast<int>(fields.size());
  masses.resize(nch);
  for (int ch = 0; ch < nch; ++ch) {
    std::fill(fields[ch]->data.begin(), fields[ch]->data.end(), 0.0);
    masses[ch] = StaggeredField<Dim>(g, fields[ch]->stagger, 0.0);
  }
  for (int ch = 0; ch < nch; ++ch) {
    StaggeredField<Dim>& q = *fields[ch];
    StaggeredField<Dim>& m = masses[ch];
    for (const auto& p : particles) {
      Stencil<Dim, K> st(g, q.stagger, p.x);
      const double qp = p.q[ch];
      const auto& cp = p.c[ch];
      st.for_each(g, q.dims, [&](std::size_t i, double wt, const std::array<double, Dim>& d, const auto&) {
        double affine = qp;
        for (int a = 0; a < Dim; ++a) affine += cp[a] * d[a];
        m.data[i] += wt;
        q.data[i] += wt * affine;
      });
    }
    for (std::size_t i = 0; i < q.data.size(); ++i)
      if (m.data[i] > 0) q.data[i] /= m.data[i];
  }
}

// G2P of every channel: value and affine vector of each particle. `solid[ch]` (optional)
// marks samples inside solids (>= 0): they are left out like samples beyond a wall, so a
// particle next to a solid gets the fluid's fit rather than a kernel average with the
// solid's velocity (which smears the no-slip layer over the kernel width).
template <int Dim, class K>
void grid_to_particles(const GridShape<Dim>& g, std::vector<const StaggeredField<Dim>*> fields,
                       std::vector<Particle<Dim>>& particles,
                       const std::vector<const std::vector<int>*>& solid = {}) {
  const int nch = static_cast<int>(fields.size());
#pragma omp parallel for schedule(static)
  for (std::size_t pi = 0; pi < particles.size(); ++pi) {
    auto& p = particles[pi];
    for (int ch = 0; ch < nch; ++ch) {
      const StaggeredField<Dim>& q = *fields[ch];
      const std::vector<int>* inside = solid.empty() ? nullptr : solid[ch];
      Stencil<Dim, K> st(g, q.stagger, p.x);
      double value = 0, total = 0;
      std::array<double, Dim> c{}, m1{}, m2{}, qd{};
      st.for_each(g, q.dims, [&](std::size_t i, double wt, const std::array<double, Dim>& d,
                                 const std::array<double, Dim>& grad) {
        if (inside && (*inside)[i] >= 0) return;  // samples inside a solid: left out, as a wall
        const double qi = q.data[i];
        value += wt * qi;
        total += wt;
        for (int a = 0; a < Dim; ++a) {
          c[a] += K::affine_from_gradient ? grad[a] * qi : wt * qi * d[a] * K::inverse_d / (g.h * g.h);
          m1[a] += wt * d[a];
          m2[a] += wt * d[a] * d[a];
          qd[a] += wt * qi * d[a];
        }
      });
      if (total > 0 && total < 1.0 - 1e-12) {
        // Stencil cut by a wall: the APIC moments no longer hold, so the affine vector is
        // the weighted least-squares gradient about the kept nodes' centroid (the same
        // thing as B D^-1 when the stencil is whole). Per axis, as the weights are a tensor product.
        // The value is that fit at x_p (the kept nodes' weighted mean sits off x_p).
        value /= total;
        double at_particle = value;
        for (int a = 0; a < Dim; ++a) {
          const double mean = m1[a] / total, var = m2[a] / total - mean * mean;
          c[a] = var > 1e-6 * g.h * g.h ? (qd[a] / total - value * mean) / var : 0.0;
          at_particle -= c[a] * mean;
        }
        value = at_particle;
      }
      p.q[ch] = value;
      p.c[ch] = c;
    }
  }
}

// Linear interpolation of one staggered field at x (renormalised at walls): the grid
// velocity the particles are advected in, probes.
template <int Dim>
double sample_linear(const GridShape<Dim>& g, const StaggeredField<Dim>& q, const std::array<double, Dim>& x) {
  Stencil<Dim, LinearKernel> st(g, q.stagger, x);
  double value = 0, total = 0;
  st.for_each(g, q.dims, [&](std::size_t i, double wt, const auto&, const auto&) {
    value += wt * q.data[i];
    total += wt;
  });
  return total > 0 ? value / total : 0.0;
}

}  // namespace mpapic
