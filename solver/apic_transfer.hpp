#pragma once
// APIC transfers (Jiang et al. 2015) between particles and the staggered grid, one scalar
// channel per staggered array (each velocity component on its faces, each microrotation
// component on its nodes / edges), for a B-spline kernel K (kernels.hpp).
//
// P2G: m_i q_i = sum_p w_ip (q_p + c_p . (x_i - x_p)),  m_i = sum_p w_ip.
// G2P: q_p = sum_i w_ip q_i,  c_p = D^-1 sum_i w_ip q_i (x_i - x_p)  (quadratic, D = h^2/4)
//                              c_p = sum_i grad w_ip q_i                 (linear).
// A linear field q = a + g.x survives P2G then G2P exactly with c = g (the sign: c is
// the gradient of q, as the x_i - x_p in both sums says).
// Stencil nodes outside a non-periodic axis are dropped; G2P renormalises by the weight
// it kept and takes the least-squares gradient there, so a linear field survives next to walls.
//
// Cost (apic_transfer.md "Fast paths"): the weights are a tensor product, and every
// channel's staggering is, per axis, one of two shifts (samples on cell boundaries or at
// cell centres). So the 1-D weights of both shifts are built once per particle
// (KernelWeights) and shared by all channels; G2P sums them axis by axis. Only particles
// whose stencil a wall or a solid cuts take the per-node path with the least-squares fit.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "solver/kernels.hpp"
#include "solver/mac_grid.hpp"
#include "solver/particles.hpp"

namespace mpapic {

// G2P's sums of one channel over a whole stencil, in the one order every caller uses, so
// that a particle alone and four particles in lanes get the same bits: per x row
// s_w = sum w_x q, s_g = sum g_x q; then value = sum_y w_y s_w, c_x = sum_y w_y s_g,
// c_y = sum_y g_y s_w, and the same again over z. T: double or Lanes4; w[a], g[a]: the
// weights and affine factors of axis a; node(ox, oy, oz): the sample at that stencil node.
template <int Dim, int W, class T, class Node>
MPAPIC_INLINE inline void stencil_gather(const std::array<const T*, Dim>& w, const std::array<const T*, Dim>& g,
                                         Node&& node, T& value, std::array<T, Dim>& c) {
  auto plane_sums = [&](int oz, T& tw, T& tg0, T& tg1) MPAPIC_INLINE {
    tw = tg0 = tg1 = T{};
    for (int oy = 0; oy < W; ++oy) {
      T sw{}, sg{};
      for (int ox = 0; ox < W; ++ox) {
        const T qi = node(ox, oy, oz);
        sw += w[0][ox] * qi;
        sg += g[0][ox] * qi;
      }
      tw += w[1][oy] * sw;
      tg0 += w[1][oy] * sg;
      tg1 += g[1][oy] * sw;
    }
  };
  if constexpr (Dim == 2) {
    T v, c0, c1;
    plane_sums(0, v, c0, c1);
    value = v;
    c = {c0, c1};
  } else {
    T v{}, c0{}, c1{}, c2{};
    for (int oz = 0; oz < W; ++oz) {
      T tw, tg0, tg1;
      plane_sums(oz, tw, tg0, tg1);
      v += w[2][oz] * tw;
      c0 += w[2][oz] * tg0;
      c1 += w[2][oz] * tg1;
      c2 += g[2][oz] * tw;
    }
    value = v;
    c = {c0, c1, c2};
  }
}

// The linear interpolation's sums of one component, in the one order of every caller:
// (1 - f_x) q_0 + f_x q_1 along x, the same along y over those row sums, then along z.
// f[a]: the fraction along axis a; node(dx, dy, dz) the sample at that corner (0 or 1).
template <int Dim, class T, class Node>
MPAPIC_INLINE inline T linear_sum(const T* f, Node&& node) {
  const T gx = 1.0 - f[0], gy = 1.0 - f[1];
  auto row_sum = [&](int dy, int dz) MPAPIC_INLINE {
    T sw{};
    sw += gx * node(0, dy, dz);
    sw += f[0] * node(1, dy, dz);
    return sw;
  };
  auto plane_sum = [&](int dz) MPAPIC_INLINE {
    T t{};
    t += gy * row_sum(0, dz);
    t += f[1] * row_sum(1, dz);
    return t;
  };
  if constexpr (Dim == 2) {
    return plane_sum(0);
  } else {
    T t{};
    t += (1.0 - f[2]) * plane_sum(0);
    t += f[2] * plane_sum(1);
    return t;
  }
}

// One staggered array as the transfers address it.
template <int Dim>
struct ChannelLayout {
  std::array<int, Dim> shift{};           // 1: samples at cell centres along the axis (1/2 cell shift)
  std::array<std::size_t, Dim> stride{};  // of each axis in the linear index (x fastest)
  static ChannelLayout of(const StaggeredField<Dim>& f) {
    ChannelLayout c;
    std::size_t s = 1;
    for (int a = 0; a < Dim; ++a) {
      c.shift[a] = f.stagger[a] ? 1 : 0;
      c.stride[a] = s;
      s *= static_cast<std::size_t>(f.dims[a]);
    }
    return c;
  }
};

// The kernel of one particle at x on both shifts of every axis, in grid units, shared by
// all channels. A channel's node (o_0, .., o_Dim-1) has weight prod_a w[a][s_a][o_a] and
// APIC affine weight along a: (prod_{b != a} w[b][s_b][o_b]) g[a][s_a][o_a], so that
// c_a = sum_i affine_a q_i for both kernels.
template <int Dim, class K, bool Affine = true>
struct KernelWeights {
  static constexpr int W = K::width;
  int index[Dim][2][W];   // sample index along the axis (wrapped on periodic axes), -1 beyond a wall
  double w[Dim][2][W];    // N(u - base - o)
  double g[Dim][2][W];    // affine factor along the axis (Affine only)
  double frac[Dim][2];    // u - base: the particle from the first node, grid units
  double h;
  int cell[Dim];          // the particle's cell (clamped into the grid)
  bool cut = false;       // some node of some shift beyond a non-periodic side

  KernelWeights(const GridShape<Dim>& grid, double inv_h, const std::array<double, Dim>& x) {
    h = grid.h;
    for (int a = 0; a < Dim; ++a) {
      const double u0 = (x[a] - grid.origin[a]) * inv_h;
      const int n = grid.n[a];
      cell[a] = std::clamp(floor_to_int(u0), 0, n - 1);
      for (int s = 0; s < 2; ++s) {
        const double u = s ? u0 - 0.5 : u0;
        double dw[W];
        const int base = K::stencil(u, w[a][s], dw);
        frac[a][s] = u - base;
        if constexpr (Affine)
          for (int o = 0; o < W; ++o)
            g[a][s][o] = K::affine_from_gradient ? dw[o] * inv_h : w[a][s][o] * (o - frac[a][s]) * (K::inverse_d * inv_h);
        const int dims = n + (s == 0 && !grid.periodic[a] ? 1 : 0);
        if (base >= 0 && base + W <= dims) {  // inside: no wrap, nothing dropped
          for (int o = 0; o < W; ++o) index[a][s][o] = base + o;
          continue;
        }
        for (int o = 0; o < W; ++o) {
          int i = base + o;
          if (grid.periodic[a]) {
            if (i < 0) i += n;
            else if (i >= n) i -= n;
            if (i < 0 || i >= n) i = ((i % n) + n) % n;  // a grid thinner than the stencil
          } else if (i < 0 || i >= dims) {
            i = -1;
            cut = true;
          }
          index[a][s][o] = i;
        }
      }
    }
  }

  // x_i - x_p along axis a of node o, shift s (length).
  double d(int a, int s, int o) const { return (o - frac[a][s]) * h; }

  // Calls visit(linear index, weight, offset x_i - x_p, affine weights) for each node of
  // the channel's stencil inside the array (the general path: walls, solids).
  template <class Visit>
  void for_each_node(const ChannelLayout<Dim>& ch, Visit&& visit) const {
    const int* i0 = index[0][ch.shift[0]];
    const double* w0 = w[0][ch.shift[0]];
    const double* g0 = g[0][ch.shift[0]];
    std::array<double, Dim> offset{}, affine{};
    if constexpr (Dim == 2) {
      const int s1 = ch.shift[1];
      for (int oy = 0; oy < W; ++oy) {
        if (index[1][s1][oy] < 0) continue;
        offset[1] = d(1, s1, oy);
        const std::size_t row = static_cast<std::size_t>(index[1][s1][oy]) * ch.stride[1];
        for (int ox = 0; ox < W; ++ox) {
          if (i0[ox] < 0) continue;
          offset[0] = d(0, ch.shift[0], ox);
          if constexpr (Affine) {
            affine[0] = g0[ox] * w[1][s1][oy];
            affine[1] = w0[ox] * g[1][s1][oy];
          }
          visit(row + i0[ox], w0[ox] * w[1][s1][oy], offset, affine);
        }
      }
    } else {
      const int s1 = ch.shift[1], s2 = ch.shift[2];
      for (int oz = 0; oz < W; ++oz) {
        if (index[2][s2][oz] < 0) continue;
        offset[2] = d(2, s2, oz);
        for (int oy = 0; oy < W; ++oy) {
          if (index[1][s1][oy] < 0) continue;
          offset[1] = d(1, s1, oy);
          const std::size_t row = static_cast<std::size_t>(index[2][s2][oz]) * ch.stride[2] +
                                  static_cast<std::size_t>(index[1][s1][oy]) * ch.stride[1];
          const double wyz = w[1][s1][oy] * w[2][s2][oz];
          for (int ox = 0; ox < W; ++ox) {
            if (i0[ox] < 0) continue;
            offset[0] = d(0, ch.shift[0], ox);
            if constexpr (Affine) {
              affine[0] = g0[ox] * wyz;
              affine[1] = w0[ox] * g[1][s1][oy] * w[2][s2][oz];
              affine[2] = w0[ox] * w[1][s1][oy] * g[2][s2][oz];
            }
            visit(row + i0[ox], w0[ox] * wyz, offset, affine);
          }
        }
      }
    }
  }

  // Value and APIC affine vector of a channel whose stencil is whole (no node dropped or
  // left out): sums along x first, then y (and z), with no per-node products of weights.
  void gather_whole(const ChannelLayout<Dim>& ch, const double* q, double& value, std::array<double, Dim>& c) const {
    std::array<const double*, Dim> wa, ga;
    std::array<const int*, Dim> ia;
    for (int a = 0; a < Dim; ++a) {
      wa[a] = w[a][ch.shift[a]];
      ga[a] = g[a][ch.shift[a]];
      ia[a] = index[a][ch.shift[a]];
    }
    stencil_gather<Dim, W>(wa, ga, [&](int ox, int oy, int oz) {
      std::size_t l = static_cast<std::size_t>(ia[0][ox]) + static_cast<std::size_t>(ia[1][oy]) * ch.stride[1];
      if constexpr (Dim == 3) l += static_cast<std::size_t>(ia[2][oz]) * ch.stride[2];
      (void)oz;
      return q[l];
    }, value, c);
  }

  // Value only, whole stencil (the advection's linear interpolation).
  double value_whole(const ChannelLayout<Dim>& ch, const double* q) const {
    const int* i0 = index[0][ch.shift[0]];
    const double* w0 = w[0][ch.shift[0]];
    const int s1 = ch.shift[1];
    auto row_sum = [&](const double* row) {
      double sw = 0;
      for (int ox = 0; ox < W; ++ox) sw += w0[ox] * row[i0[ox]];
      return sw;
    };
    double v = 0;
    if constexpr (Dim == 2) {
      for (int oy = 0; oy < W; ++oy) v += w[1][s1][oy] * row_sum(q + static_cast<std::size_t>(index[1][s1][oy]) * ch.stride[1]);
    } else {
      const int s2 = ch.shift[2];
      for (int oz = 0; oz < W; ++oz) {
        const double* plane = q + static_cast<std::size_t>(index[2][s2][oz]) * ch.stride[2];
        double t = 0;
        for (int oy = 0; oy < W; ++oy) t += w[1][s1][oy] * row_sum(plane + static_cast<std::size_t>(index[1][s1][oy]) * ch.stride[1]);
        v += w[2][s2][oz] * t;
      }
    }
    return v;
  }

  // P2G of one channel: m_i += w, f_i += w (q_p + c_p . (x_i - x_p)). Checked: skip nodes
  // beyond a wall. The x-axis tables are copied to locals: the stores into f and m could
  // otherwise alias them and force reloads at every node.
  template <bool Checked>
  void scatter(const ChannelLayout<Dim>& ch, double qp, const std::array<double, Dim>& cp, double* f,
               double* m) const {
    const int s0 = ch.shift[0], s1 = ch.shift[1];
    int ix[W];
    double wx[W], dx[W];
    for (int o = 0; o < W; ++o) {
      ix[o] = index[0][s0][o];
      wx[o] = w[0][s0][o];
      dx[o] = d(0, s0, o);
    }
    const double c0 = cp[0];
    auto row_of = [&](double* fr, double* mr, double wyz, double a) {
      for (int ox = 0; ox < W; ++ox) {
        if (Checked && ix[ox] < 0) continue;
        const double wt = wx[ox] * wyz;
        mr[ix[ox]] += wt;
        fr[ix[ox]] += wt * (a + c0 * dx[ox]);
      }
    };
    if constexpr (Dim == 2) {
      const double c1 = cp[1];
      double wy[W], ay[W];
      std::size_t ry[W];
      for (int oy = 0; oy < W; ++oy) {
        wy[oy] = w[1][s1][oy];
        ay[oy] = qp + c1 * d(1, s1, oy);
        ry[oy] = index[1][s1][oy] < 0 ? 0 : static_cast<std::size_t>(index[1][s1][oy]) * ch.stride[1];
      }
      for (int oy = 0; oy < W; ++oy) {
        if (Checked && index[1][s1][oy] < 0) continue;
        row_of(f + ry[oy], m + ry[oy], wy[oy], ay[oy]);
      }
    } else {
      const int s2 = ch.shift[2];
      const double c1 = cp[1], c2 = cp[2];
      for (int oz = 0; oz < W; ++oz) {
        if (Checked && index[2][s2][oz] < 0) continue;
        const std::size_t plane = static_cast<std::size_t>(index[2][s2][oz]) * ch.stride[2];
        const double az = qp + c2 * d(2, s2, oz), wz = w[2][s2][oz];
        for (int oy = 0; oy < W; ++oy) {
          if (Checked && index[1][s1][oy] < 0) continue;
          const std::size_t row = plane + static_cast<std::size_t>(index[1][s1][oy]) * ch.stride[1];
          row_of(f + row, m + row, w[1][s1][oy] * wz, az + c1 * d(1, s1, oy));
        }
      }
    }
  }
};

// u = (x_a - origin_a) / h - s / 2 of the 2 Dim stencils (axis a, shift s: lane k = 2a + s)
// in lanes, group gi holding k = 4 gi .. 4 gi + 3 (spare lanes: axis 0). Built in registers:
// lanes stored one by one and loaded as four would stall on the store forwarding.
template <int Dim>
MPAPIC_INLINE inline Lanes4 stencil_positions(const GridShape<Dim>& g, double inv_h, const std::array<double, Dim>& x, int gi) {
  const int a0 = 2 * gi < Dim ? 2 * gi : 0, a1 = 2 * gi + 1 < Dim ? 2 * gi + 1 : 0;
  const Lanes4 xl{x[a0], x[a0], x[a1], x[a1]};
  const Lanes4 ol{g.origin[a0], g.origin[a0], g.origin[a1], g.origin[a1]};
  return (xl - ol) * inv_h - Lanes4{0.0, 0.5, 0.0, 0.5};
}

// The kernel of a particle far enough from every side that no stencil (both kernels,
// both shifts, every axis) loses a node, and that the four samples from each stencil's
// first node on lie inside the array (`inside`: 1 <= c and c + 4 <= n along x and every
// other axis that is not periodic, c the particle's cell). A stencil row along x is then
// one 4-lane operation on the array, the lane past the stencil weighted 0. On a periodic
// y or z axis the rows of a particle on the seam (`wrapped`) have their indices wrapped
// (apic_transfer.md "Window rows").
// The 2 Dim stencils (axis a, shift s: k = 2a + s) are built side by side in lanes of
// four; the values are KernelWeights' to the bit.
template <int Dim, class K, bool Affine = true>
struct WindowWeights {
  static constexpr int W = K::width;
  static_assert(W <= 3, "a stencil and the lane past it must fit in 4 samples");
  static constexpr int groups = (2 * Dim + 3) / 4;
  // Node o of stencil k: weight w[o][k]; with Affine the affine factor t[o][k] (what G2P
  // reads), otherwise the offset x_i - x_p (length, what P2G reads).
  alignas(32) double w[W][4 * groups];
  alignas(32) double t[W][4 * groups];
  alignas(32) double wx[2][4], tx[2][4];  // the x stencils as rows: nodes 0 .. W-1, then 0
  int first[4 * groups];                  // first node of stencil k
  int node[W][4 * groups];                // `wrapped`: sample index of node o of stencil k (axes >= 1; x too with seam_x)
  int cell[Dim];
  bool inside = true;
  bool wrapped = false;                   // some row index wraps on a periodic y or z axis
  bool seam_x = false;                    // not inside only because the x stencils wrap (scatter_seam_x)

  WindowWeights(const GridShape<Dim>& grid, double inv_h, const std::array<double, Dim>& x) {
    alignas(32) double cells[4 * groups], firsts[4 * groups];
    for (int gi = 0; gi < groups; ++gi) {
      const Lanes4 ul = stencil_positions<Dim>(grid, inv_h, x, gi);
      const Lanes4 b = K::first(ul);
      const Lanes4 f = ul - b;
      store_lanes(cells + 4 * gi, floor_lanes(ul));
      store_lanes(firsts + 4 * gi, b);
      Lanes4 wk[W], dw[W], tk[W];
      K::weights(f, wk, dw);
      for (int o = 0; o < W; ++o) {
        if constexpr (Affine)
          tk[o] = K::affine_from_gradient ? dw[o] * inv_h : wk[o] * (static_cast<double>(o) - f) * (K::inverse_d * inv_h);
        else
          tk[o] = (static_cast<double>(o) - f) * grid.h;
        store_lanes(w[o] + 4 * gi, wk[o]);
        store_lanes(t[o] + 4 * gi, tk[o]);
      }
      if (gi > 0) continue;
      // The x stencils (lanes 0 and 1) as rows, transposed in registers: built from the
      // scalar copies in memory, their 4-lane loads would wait for the stores to retire.
      for (int s = 0; s < 2; ++s) {
        store_lanes(wx[s], row_of_lane(wk, s));
        store_lanes(tx[s], row_of_lane(tk, s));
      }
    }
    for (int k = 0; k < 4 * groups; ++k) first[k] = static_cast<int>(firsts[k]);
    for (int a = 0; a < Dim; ++a) {
      cell[a] = static_cast<int>(cells[2 * a]);
      if (cell[a] >= 1 && cell[a] + 4 <= grid.n[a]) continue;
      const bool wraps = grid.periodic[a] && grid.n[a] >= 4;  // nodes -1 .. n + 1: one wrap
      if (a > 0 && wraps) wrapped = true;
      else if (a == 0 && wraps) seam_x = true;
      else inside = false;
    }
    if (seam_x) {
      seam_x = inside;  // every other axis inside or wrapped
      inside = false;
    }
    if (!seam_x && (!inside || !wrapped)) return;
    for (int k = seam_x ? 0 : 2; k < 2 * Dim; ++k) {
      const int n = grid.n[k / 2];
      for (int o = 0; o < W; ++o) {
        const int i = first[k] + o;
        node[o][k] = i < 0 ? i + n : (i >= n ? i - n : i);
      }
    }
  }

  // Lane s of the W node values v[0 .. W-1] as one row: v[0][s] .. v[W-1][s], then 0.
  MPAPIC_INLINE static Lanes4 row_of_lane(const Lanes4* v, int s) {
    return Lanes4{v[0][s], v[1][s], W > 2 ? v[W - 1][s] : 0.0, 0.0};
  }

  // Index of the stencil's first node in the array of `ch` (Wrapped: along x only), and the
  // offset of node o along axis a >= 1 from there.
  template <bool Wrapped>
  std::size_t origin(const ChannelLayout<Dim>& ch) const {
    if constexpr (Wrapped) return static_cast<std::size_t>(first[ch.shift[0]]);
    std::size_t l = 0;
    for (int a = 0; a < Dim; ++a) l += static_cast<std::size_t>(first[2 * a + ch.shift[a]]) * ch.stride[a];
    return l;
  }
  template <bool Wrapped>
  std::size_t row(const ChannelLayout<Dim>& ch, int a, int o) const {
    return static_cast<std::size_t>(Wrapped ? node[o][2 * a + ch.shift[a]] : o) * ch.stride[a];
  }

  // P2G of one channel, as KernelWeights::scatter<false> (the same operations on every
  // node, in the same order; the lane past the stencil adds exactly 0 to m and f).
  template <bool Wrapped>
  void scatter(const ChannelLayout<Dim>& ch, double qp, const std::array<double, Dim>& cp, double* f,
               double* m) const {
    static_assert(!Affine, "scatter reads the offsets");
    const int k1 = 2 + ch.shift[1];
    const Lanes4 wxl = load_lanes(wx[ch.shift[0]]);
    const Lanes4 c0dx = cp[0] * load_lanes(tx[ch.shift[0]]);
    const std::size_t o = origin<Wrapped>(ch);
    auto row_of = [&](std::size_t r, double wyz, double a) {
      const Lanes4 wt = wxl * wyz;
      store_lanes(m + r, load_lanes(m + r) + wt);
      store_lanes(f + r, load_lanes(f + r) + wt * (a + c0dx));
    };
    if constexpr (Dim == 2) {
      for (int oy = 0; oy < W; ++oy) row_of(o + row<Wrapped>(ch, 1, oy), w[oy][k1], qp + cp[1] * t[oy][k1]);
    } else {
      const int k2 = 4 + ch.shift[2];
      for (int oz = 0; oz < W; ++oz) {
        const std::size_t plane = o + row<Wrapped>(ch, 2, oz);
        const double az = qp + cp[2] * t[oz][k2], wz = w[oz][k2];
        for (int oy = 0; oy < W; ++oy) row_of(plane + row<Wrapped>(ch, 1, oy), w[oy][k1] * wz, az + cp[1] * t[oy][k1]);
      }
    }
  }

  // scatter() where the x stencil wraps on a periodic x axis: each row's W nodes one by one at
  // their wrapped indices, with the lanes' arithmetic (so KernelWeights::scatter's bits).
  void scatter_seam_x(const ChannelLayout<Dim>& ch, double qp, const std::array<double, Dim>& cp, double* f,
                      double* m) const {
    static_assert(!Affine, "scatter reads the offsets");
    const int k0 = ch.shift[0], k1 = 2 + ch.shift[1];
    double wxo[W], c0dx[W];
    std::size_t xi[W];
    for (int o = 0; o < W; ++o) {
      wxo[o] = wx[k0][o];
      c0dx[o] = cp[0] * tx[k0][o];
      xi[o] = static_cast<std::size_t>(node[o][k0]);
    }
    auto row_of = [&](std::size_t r, double wyz, double a) {
      for (int o = 0; o < W; ++o) {
        const double wt = wxo[o] * wyz;
        m[r + xi[o]] += wt;
        f[r + xi[o]] += wt * (a + c0dx[o]);
      }
    };
    if constexpr (Dim == 2) {
      for (int oy = 0; oy < W; ++oy) row_of(row<true>(ch, 1, oy), w[oy][k1], qp + cp[1] * t[oy][k1]);
    } else {
      const int k2 = 4 + ch.shift[2];
      for (int oz = 0; oz < W; ++oz) {
        const std::size_t plane = row<true>(ch, 2, oz);
        const double az = qp + cp[2] * t[oz][k2], wz = w[oz][k2];
        for (int oy = 0; oy < W; ++oy) row_of(plane + row<true>(ch, 1, oy), w[oy][k1] * wz, az + cp[1] * t[oy][k1]);
      }
    }
  }

  // G2P of one channel (value and APIC affine vector): the rows of the stencil are summed
  // lane by lane with their y (and z) weights, then each lane sum is weighted along x and
  // the four lanes added. The formula of KernelWeights::gather_whole with the sums
  // regrouped (results move at round-off).
  template <bool Wrapped>
  void gather(const ChannelLayout<Dim>& ch, const double* q, double& value, std::array<double, Dim>& c) const {
    static_assert(Affine, "gather reads the affine factors");
    const int k1 = 2 + ch.shift[1];
    const double* window = q + origin<Wrapped>(ch);
    // Per lane: sw = sum_y w_y q, sg = sum_y g_y q over the stencil's rows of one x-y plane.
    auto plane_sums = [&](const double* plane, Lanes4& sw, Lanes4& sg) {
      const Lanes4 r0 = load_lanes(plane + row<Wrapped>(ch, 1, 0));
      sw = w[0][k1] * r0;
      sg = t[0][k1] * r0;
      for (int oy = 1; oy < W; ++oy) {
        const Lanes4 r = load_lanes(plane + row<Wrapped>(ch, 1, oy));
        sw += w[oy][k1] * r;
        sg += t[oy][k1] * r;
      }
    };
    const Lanes4 wxl = load_lanes(wx[ch.shift[0]]), gxl = load_lanes(tx[ch.shift[0]]);
    Lanes4 sw, sg;
    if constexpr (Dim == 2) {
      plane_sums(window, sw, sg);
      value = lane_sum(wxl * sw);
      c = {lane_sum(gxl * sw), lane_sum(wxl * sg)};
    } else {
      const int k2 = 4 + ch.shift[2];
      Lanes4 tw{}, ty{}, tz{};
      for (int oz = 0; oz < W; ++oz) {
        plane_sums(window + row<Wrapped>(ch, 2, oz), sw, sg);
        tw += w[oz][k2] * sw;
        ty += w[oz][k2] * sg;
        tz += t[oz][k2] * sw;
      }
      value = lane_sum(wxl * tw);
      c = {lane_sum(gxl * tw), lane_sum(wxl * ty), lane_sum(wxl * tz)};
    }
  }
};

// Four particles side by side, lane l holding particle l (apic_transfer.md "Four particles
// in lanes"): the kernel's 1-D tables of every axis and shift, each lane the bits of
// KernelWeights for its particle. `inside`: every particle's cell has 1 <= c and c + 4 <= n
// on every axis (WindowWeights' interior without its seam rows): no stencil node is
// dropped or wrapped, so G2P is gather_whole's sums and P2G WindowWeights' rows, lane by lane.
template <int Dim, class K, bool Affine = true>
struct FourWeights {
  static constexpr int W = K::width;
  Lanes4 w[Dim][2][W];  // N(u - first - o)
  Lanes4 t[Dim][2][W];  // Affine: the affine factor along the axis (G2P); else x_i - x_p (P2G)
  Lanes4 first[Dim][2];  // first stencil node (an exact integer)
  int cell[4][Dim];
  bool inside = true;

  FourWeights(const GridShape<Dim>& grid, double inv_h, const std::array<Lanes4, Dim>& x) {
    for (int a = 0; a < Dim; ++a) {
      const Lanes4 u0 = (x[a] - grid.origin[a]) * inv_h;
      const Lanes4 c = floor_lanes(u0);
      const auto ok = (c >= 1.0) & (c + 4.0 <= static_cast<double>(grid.n[a]));
      inside &= (ok[0] & ok[1] & ok[2] & ok[3]) != 0;
      for (int l = 0; l < 4; ++l) cell[l][a] = static_cast<int>(c[l]);
      for (int s = 0; s < 2; ++s) {
        const Lanes4 u = s ? u0 - 0.5 : u0;
        const Lanes4 b = K::first(u);
        const Lanes4 f = u - b;
        Lanes4 dw[W];
        K::weights(f, w[a][s], dw);
        for (int o = 0; o < W; ++o) {
          if constexpr (Affine)
            t[a][s][o] = K::affine_from_gradient ? dw[o] * inv_h : w[a][s][o] * (static_cast<double>(o) - f) * (K::inverse_d * inv_h);
          else
            t[a][s][o] = (static_cast<double>(o) - f) * grid.h;
        }
        first[a][s] = b;
      }
    }
  }

  // Index of each lane's first stencil node in the array of `ch`.
  void origins(const ChannelLayout<Dim>& ch, std::size_t (&o)[4]) const {
    Lanes4 l = first[0][ch.shift[0]];
    for (int a = 1; a < Dim; ++a) l += first[a][ch.shift[a]] * static_cast<double>(ch.stride[a]);
    for (int k = 0; k < 4; ++k) o[k] = index_of(l[k]);
  }

  // G2P of one channel (value and affine vector per lane), in KernelWeights::gather_whole's
  // order of sums: the same bits.
  void gather(const ChannelLayout<Dim>& ch, const double* q, Lanes4& value, std::array<Lanes4, Dim>& c) const {
    static_assert(Affine, "gather reads the affine factors");
    std::size_t o[4];
    origins(ch, o);
    std::array<const Lanes4*, Dim> wa, ta;
    for (int a = 0; a < Dim; ++a) {
      wa[a] = w[a][ch.shift[a]];
      ta[a] = t[a][ch.shift[a]];
    }
    stencil_gather<Dim, W>(wa, ta, [&](int ox, int oy, int oz) MPAPIC_INLINE {
      std::size_t n = static_cast<std::size_t>(ox) + static_cast<std::size_t>(oy) * ch.stride[1];
      if constexpr (Dim == 3) n += static_cast<std::size_t>(oz) * ch.stride[2];
      (void)oz;
      return lanes_of(q[o[0] + n], q[o[1] + n], q[o[2] + n], q[o[3] + n]);
    }, value, c);
  }

  // The x tables of shift s as one row per lane: nodes 0 .. W-1, then 0 (WindowWeights::wx / tx).
  void x_rows(int s, Lanes4 (&wx)[4], Lanes4 (&tx)[4]) const {
    transpose(w[0][s][0], w[0][s][1], W > 2 ? w[0][s][W - 1] : Lanes4{}, Lanes4{}, wx);
    transpose(t[0][s][0], t[0][s][1], W > 2 ? t[0][s][W - 1] : Lanes4{}, Lanes4{}, tx);
  }

  // P2G of one channel for the particle in lane l, WindowWeights::scatter<false>'s operations
  // on the same values (so KernelWeights::scatter's bits); wx, tx: x_rows of the channel's shift.
  void scatter(const ChannelLayout<Dim>& ch, int l, const Lanes4& wx, const Lanes4& tx, double qp,
               const std::array<double, Dim>& cp, double* f, double* m) const {
    static_assert(!Affine, "scatter reads the offsets");
    const Lanes4* w1 = w[1][ch.shift[1]];
    const Lanes4* t1 = t[1][ch.shift[1]];
    std::size_t o = index_of(first[0][ch.shift[0]][l]);
    for (int a = 1; a < Dim; ++a) o += index_of(first[a][ch.shift[a]][l]) * ch.stride[a];
    // Everything the rows read, in locals before the first store: a store through f or m
    // may alias any double, so the compiler would otherwise load each again per row.
    const Lanes4 c0dx = cp[0] * tx, wxl = wx;
    const std::size_t sy = ch.stride[1];
    double wy[W], ay[W];
    for (int oy = 0; oy < W; ++oy) {
      wy[oy] = w1[oy][l];
      ay[oy] = cp[1] * t1[oy][l];
    }
    auto row_of = [&](std::size_t r, double wyz, double a) MPAPIC_INLINE {
      const Lanes4 wt = wxl * wyz;
      store_lanes(m + r, load_lanes(m + r) + wt);
      store_lanes(f + r, load_lanes(f + r) + wt * (a + c0dx));
    };
    if constexpr (Dim == 2) {
      for (int oy = 0; oy < W; ++oy) row_of(o + static_cast<std::size_t>(oy) * sy, wy[oy], qp + ay[oy]);
    } else {
      const Lanes4* w2 = w[2][ch.shift[2]];
      const Lanes4* t2 = t[2][ch.shift[2]];
      const std::size_t sz = ch.stride[2];
      double wz[W], az[W];
      for (int oz = 0; oz < W; ++oz) {
        wz[oz] = w2[oz][l];
        az[oz] = qp + cp[2] * t2[oz][l];
      }
      for (int oz = 0; oz < W; ++oz) {
        const std::size_t plane = o + static_cast<std::size_t>(oz) * sz;
        for (int oy = 0; oy < W; ++oy) row_of(plane + static_cast<std::size_t>(oy) * sy, wy[oy] * wz[oz], az[oz] + ay[oy]);
      }
    }
  }

 private:
  // rows[l] = {a[l], b[l], c[l], d[l]}.
  static void transpose(const Lanes4& a, const Lanes4& b, const Lanes4& c, const Lanes4& d, Lanes4 (&rows)[4]) {
    const Lanes4 ab0 = __builtin_shuffle(a, b, MaskLanes4{0, 4, 2, 6}), ab1 = __builtin_shuffle(a, b, MaskLanes4{1, 5, 3, 7});
    const Lanes4 cd0 = __builtin_shuffle(c, d, MaskLanes4{0, 4, 2, 6}), cd1 = __builtin_shuffle(c, d, MaskLanes4{1, 5, 3, 7});
    rows[0] = __builtin_shuffle(ab0, cd0, MaskLanes4{0, 1, 4, 5});
    rows[1] = __builtin_shuffle(ab1, cd1, MaskLanes4{0, 1, 4, 5});
    rows[2] = __builtin_shuffle(ab0, cd0, MaskLanes4{2, 3, 6, 7});
    rows[3] = __builtin_shuffle(ab1, cd1, MaskLanes4{2, 3, 6, 7});
  }
};

// Cells whose particles may see a sample inside a solid in some channel's stencil: G2P
// takes the general path there. Built once per geometry (a superset: two cells of margin
// on every side, enough for both kernels and both shifts).
template <int Dim>
struct SolidReach {
  Index<Dim> n{};
  std::vector<std::uint8_t> near;  // per cell; empty: no solid anywhere

  SolidReach() = default;
  // solid[ch] (may be null): per sample of fields[ch], >= 0 inside a solid.
  template <class Fields>
  SolidReach(const GridShape<Dim>& g, const Fields& fields, const std::vector<const std::vector<int>*>& solid)
      : n(g.n) {
    for (std::size_t ch = 0; ch < solid.size(); ++ch) {
      if (!solid[ch]) continue;
      const StaggeredField<Dim>& f = *fields[ch];
      for (std::size_t l = 0; l < f.size(); ++l) {
        if ((*solid[ch])[l] < 0) continue;
        if (near.empty()) near.assign(g.cell_count(), 0);
        const Index<Dim> j = GridShape<Dim>::unlinear(f.dims, l);
        constexpr int span = 5;  // cells j - 2 .. j + 2 per axis
        int combos = 1;
        for (int a = 0; a < Dim; ++a) combos *= span;
        for (int m = 0; m < combos; ++m) {
          Index<Dim> c;
          bool inside = true;
          int rest = m;
          for (int a = 0; a < Dim; ++a) {
            c[a] = j[a] - 2 + rest % span;
            rest /= span;
            if (g.periodic[a]) c[a] = (c[a] + g.n[a]) % g.n[a];
            else if (c[a] < 0 || c[a] >= g.n[a]) inside = false;
          }
          if (inside) near[GridShape<Dim>::linear(g.n, c)] = 1;
        }
      }
    }
  }
  bool any() const { return !near.empty(); }
  bool at(const int* cell) const {
    if (near.empty()) return false;
    std::size_t l = 0;
    for (int a = Dim - 1; a >= 0; --a) l = l * static_cast<std::size_t>(n[a]) + static_cast<std::size_t>(cell[a]);
    return near[l] != 0;
  }
};

// The channels G2P reads: data, layout and (optional) solid flags per channel.
template <int Dim>
struct GridChannels {
  std::vector<const double*> data;
  std::vector<ChannelLayout<Dim>> layout;
  std::vector<const int*> solid;  // per channel, null: none
  template <class Fields>
  GridChannels(const Fields& fields, const std::vector<const std::vector<int>*>& solid_flags) {
    for (std::size_t ch = 0; ch < fields.size(); ++ch) {
      data.push_back(fields[ch]->data.data());
      layout.push_back(ChannelLayout<Dim>::of(*fields[ch]));
      solid.push_back(ch < solid_flags.size() && solid_flags[ch] ? solid_flags[ch]->data() : nullptr);
    }
  }
  int size() const { return static_cast<int>(data.size()); }
};

// G2P of every channel into one particle. `whole`: no node of any channel is dropped or
// inside a solid (the fast path).
template <int Dim, class K>
void grid_to_particle(const GridShape<Dim>& g, const KernelWeights<Dim, K>& k, bool whole,
                      const GridChannels<Dim>& ch, Particle<Dim>& p) {
  for (int c = 0; c < ch.size(); ++c) {
    if (whole) {
      k.gather_whole(ch.layout[c], ch.data[c], p.q[c], p.c[c]);
      continue;
    }
    const double* q = ch.data[c];
    const int* inside = ch.solid[c];
    double value = 0, total = 0;
    std::array<double, Dim> cv{}, m1{}, m2{}, qd{};
    k.for_each_node(ch.layout[c], [&](std::size_t i, double wt, const std::array<double, Dim>& d,
                                      const std::array<double, Dim>& affine) {
      if (inside && inside[i] >= 0) return;  // samples inside a solid: left out, as a wall
      const double qi = q[i];
      value += wt * qi;
      total += wt;
      for (int a = 0; a < Dim; ++a) {
        cv[a] += affine[a] * qi;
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
        cv[a] = var > 1e-6 * g.h * g.h ? (qd[a] / total - value * mean) / var : 0.0;
        at_particle -= cv[a] * mean;
      }
      value = at_particle;
    }
    p.q[c] = value;
    p.c[c] = cv;
  }
}

// Particle indices binned by slabs of cells along the last axis, for a race-free parallel
// P2G: a particle's quadratic stencil reaches one cell beyond its slab below and two
// above, so slabs of one colour (>= 4 cells thick, every other slab) never write the same
// node and run in parallel; the colours run one after the other. The order of the sums
// (colour, slab, particle) does not depend on the thread count.
class ParticleSlabs {
 public:
  // The slabs of grid g: max(4, n / 32) cells thick along the last axis.
  template <int Dim>
  void shape(const GridShape<Dim>& g) {
    constexpr int L = Dim - 1;
    const int thick = std::max(4, g.n[L] / 32);
    slabs_ = std::max(1, g.n[L] / thick);
    inv_ = 1.0 / (g.h * thick);
    origin_ = g.origin[L];
  }
  // A particle's slab from its last coordinate (after shape()).
  std::uint32_t slab_of(double x_last) const {
    return static_cast<std::uint32_t>(std::clamp(floor_to_int((x_last - origin_) * inv_), 0, slabs_ - 1));
  }
  // The keys bin sorts by, for a caller that has the particles in hand anyway (the
  // particle pass writes slab_of of each final position): bin(g, particles, known) takes
  // keys()[p] for p < known as they are and computes the rest.
  std::vector<std::uint32_t>& keys() { return slab_; }

  template <int Dim>
  void bin(const GridShape<Dim>& g, const std::vector<Particle<Dim>>& particles, std::size_t known = 0) {
    constexpr int L = Dim - 1;
    shape(g);
    slab_.resize(particles.size());
    // The missing keys in parallel (one pass over the particles' memory), then the counting sort.
    const auto count = static_cast<long>(particles.size());
#pragma omp parallel for schedule(static) if (count > 32768)
    for (long p = static_cast<long>(std::min(known, particles.size())); p < count; ++p) slab_[p] = slab_of(particles[p].x[L]);
    order_.resize(particles.size());
    const int slabs = slabs_;
    stable_counting_sort(particles.size(), slab_.data(), static_cast<std::size_t>(slabs), start_, counts_,
                         [&](std::size_t p, std::size_t position) { order_[position] = static_cast<std::uint32_t>(p); });
    // Colours: even / odd slabs; on a periodic axis with an odd count the last slab
    // touches slab 0 and gets a colour of its own.
    colours_.assign(slabs > 1 ? 2 : 1, {});
    for (int s = 0; s < slabs; ++s) {
      if (slabs > 1 && g.periodic[L] && slabs % 2 == 1 && s == slabs - 1) {
        colours_.push_back({s});
        continue;
      }
      colours_[s % colours_.size()].push_back(s);
    }
  }

  // Every binned particle, race-free for writes within its stencil: a slab's particles in
  // their order, four(indices of four) for each group of four, then one(index) for the rest.
  // A slab runs through for_each_in (kernels.hpp: AVX2 where the CPU has it); mark both
  // MPAPIC_INLINE so that they are compiled into both versions.
  template <class One, class Four>
  void for_each(One&& one, Four&& four) const {
    auto slab = [&](std::size_t s) MPAPIC_INLINE {
      std::size_t e = start_[s];
      const std::size_t end = start_[s + 1];
      for (; e + 4 <= end; e += 4) four(order_.data() + e);
      for (; e < end; ++e) one(static_cast<std::size_t>(order_[e]));
    };
#pragma omp parallel
    for (const auto& colour : colours_) {
      const auto count = static_cast<long>(colour.size());
#pragma omp for schedule(dynamic, 1)
      for (long k = 0; k < count; ++k) {
        const auto s = static_cast<std::size_t>(colour[k]);
        for_each_in(s, s + 1, slab);
      }
    }
  }

 private:
  int slabs_ = 1;
  double inv_ = 0, origin_ = 0;
  std::vector<std::uint32_t> slab_;
  std::vector<std::size_t> start_, counts_;
  std::vector<std::uint32_t> order_;
  std::vector<std::vector<int>> colours_;
};

// P2G of every channel in one pass over the particles: fields[ch] receives the
// mass-weighted APIC average, masses[ch] the kernel mass (0 where no particle reaches).
// `masses` and `slabs` are kept by the caller across steps (no reallocation); `known_keys`:
// the leading particles whose slab keys the caller has set (ParticleSlabs::keys).
template <int Dim, class K>
void particles_to_grid(const GridShape<Dim>& g, const std::vector<Particle<Dim>>& particles,
                       const std::vector<StaggeredField<Dim>*>& fields, std::vector<StaggeredField<Dim>>& masses,
                       ParticleSlabs* slabs = nullptr, std::size_t known_keys = 0) {
  const int nch = static_cast<int>(fields.size());
  masses.resize(nch);
  std::vector<ChannelLayout<Dim>> layout(nch);
  std::vector<double*> f(nch), m(nch);
  for (int ch = 0; ch < nch; ++ch) {
    if (masses[ch].dims != fields[ch]->dims || masses[ch].stagger != fields[ch]->stagger ||
        masses[ch].size() != fields[ch]->size())
      masses[ch] = StaggeredField<Dim>(g, fields[ch]->stagger, 0.0);
    layout[ch] = ChannelLayout<Dim>::of(*fields[ch]);
    f[ch] = fields[ch]->data.data();
    m[ch] = masses[ch].data.data();
    const auto size = static_cast<long>(fields[ch]->size());
    double* fc = f[ch];
    double* mc = m[ch];
#pragma omp parallel for schedule(static) if (size > 32768)
    for (long i = 0; i < size; ++i) fc[i] = mc[i] = 0.0;
  }
  ParticleSlabs local;
  ParticleSlabs& bins = slabs ? *slabs : local;
  bins.bin(g, particles, slabs ? known_keys : 0);
  const double inv_h = 1.0 / g.h;
  auto one = [&](std::size_t pi) MPAPIC_INLINE {
    const Particle<Dim>& p = particles[pi];
    const WindowWeights<Dim, K, false> window(g, inv_h, p.x);
    if (window.inside) {
      if (window.wrapped)
        for (int ch = 0; ch < nch; ++ch) window.template scatter<true>(layout[ch], p.q[ch], p.c[ch], f[ch], m[ch]);
      else
        for (int ch = 0; ch < nch; ++ch) window.template scatter<false>(layout[ch], p.q[ch], p.c[ch], f[ch], m[ch]);
      return;
    }
    if (window.seam_x) {
      for (int ch = 0; ch < nch; ++ch) window.scatter_seam_x(layout[ch], p.q[ch], p.c[ch], f[ch], m[ch]);
      return;
    }
    const KernelWeights<Dim, K, false> k(g, inv_h, p.x);
    for (int ch = 0; ch < nch; ++ch) {
      if (k.cut) k.template scatter<true>(layout[ch], p.q[ch], p.c[ch], f[ch], m[ch]);
      else k.template scatter<false>(layout[ch], p.q[ch], p.c[ch], f[ch], m[ch]);
    }
  };
  // Four particles' tables in lanes where all four are in the interior, then each one's rows
  // in its turn (the order of the sums is the particles': the same bits as `one`).
  auto four = [&](const std::uint32_t* e) MPAPIC_INLINE {
    const Particle<Dim>* p[4] = {&particles[e[0]], &particles[e[1]], &particles[e[2]], &particles[e[3]]};
    std::array<Lanes4, Dim> x;
    for (int a = 0; a < Dim; ++a) x[a] = lanes_of(p[0]->x[a], p[1]->x[a], p[2]->x[a], p[3]->x[a]);
    const FourWeights<Dim, K, false> k(g, inv_h, x);
    if (!k.inside) {
      for (int l = 0; l < 4; ++l) one(e[l]);
      return;
    }
    Lanes4 wx[2][4], tx[2][4];
    for (int s = 0; s < 2; ++s) k.x_rows(s, wx[s], tx[s]);
    // Channel by channel (each writes its own arrays, so every node still sums in the
    // particles' order): the channel's layout and arrays are loaded once for the four.
    for (int ch = 0; ch < nch; ++ch) {
      const ChannelLayout<Dim>& lay = layout[ch];
      double* const fc = f[ch];
      double* const mc = m[ch];
      const int s0 = lay.shift[0];
      for (int l = 0; l < 4; ++l) k.scatter(lay, l, wx[s0][l], tx[s0][l], p[l]->q[ch], p[l]->c[ch], fc, mc);
    }
  };
  bins.for_each(one, four);
  for (int ch = 0; ch < nch; ++ch) {
    const auto size = static_cast<long>(fields[ch]->size());
    double* fc = f[ch];
    const double* mc = m[ch];
#pragma omp parallel for schedule(static) if (size > 32768)
    for (long i = 0; i < size; ++i)
      if (mc[i] > 0) fc[i] /= mc[i];
  }
}

// G2P of every channel: value and affine vector of each particle. `solid[ch]` (optional)
// marks samples inside solids (>= 0): they are left out like samples beyond a wall, so a
// particle next to a solid gets the fluid's fit rather than a kernel average with the
// solid's velocity (which smears the no-slip layer over the kernel width). `reach`: the
// cells near solids, when the caller keeps it (otherwise built here from `solid`).
template <int Dim, class K>
void grid_to_particles(const GridShape<Dim>& g, const std::vector<const StaggeredField<Dim>*>& fields,
                       std::vector<Particle<Dim>>& particles,
                       const std::vector<const std::vector<int>*>& solid = {},
                       const SolidReach<Dim>* reach = nullptr) {
  const GridChannels<Dim> ch(fields, solid);
  SolidReach<Dim> local;
  if (!reach) {
    local = SolidReach<Dim>(g, fields, solid);
    reach = &local;
  }
  const double inv_h = 1.0 / g.h;
  const auto count = static_cast<long>(particles.size());
#pragma omp parallel for schedule(static)
  for (long pi = 0; pi < count; ++pi) {
    auto& p = particles[pi];
    const KernelWeights<Dim, K> k(g, inv_h, p.x);
    grid_to_particle<Dim, K>(g, k, !k.cut && !reach->at(k.cell), ch, p);
  }
}

// Linear interpolation of the Dim velocity components (renormalised at walls: the kept
// weight per axis), the velocity the particles are advected in. Built once per pass over
// the particles; at(x) per sample.
template <int Dim>
class VelocitySampler {
 public:
  VelocitySampler(const GridShape<Dim>& g, const std::array<const StaggeredField<Dim>*, Dim>& v)
      : g_(g), inv_h_(1.0 / g.h) {
    for (int k = 0; k < 4 * groups; ++k) {
      const int a = k / 2 < Dim ? k / 2 : 0;  // spare lanes: axis 0
      const int s = k % 2;
      // Both nodes of the stencil inside the array, without a wrap: 0 <= first <= dims - 2;
      // on a periodic axis (the seam path) -1 <= first <= n - 1, each node wrapped once.
      const int dims = g.n[a] + (s == 0 && !g.periodic[a] ? 1 : 0);
      const bool wraps = g.periodic[a] && g.n[a] >= 2;
      last_[k] = dims - 2;
      seam_first_[k] = wraps ? -1 : 0;
      seam_last_[k] = wraps ? dims - 1 : dims - 2;
      period_[k] = dims;
    }
    for (int c = 0; c < Dim; ++c) {
      data_[c] = v[c]->data.data();
      layout_[c] = ChannelLayout<Dim>::of(*v[c]);
    }
  }

  // Interior fast path (no wrap, nothing dropped on any axis and shift): the first node and
  // fraction of the 2 Dim stencils (axis a, shift s: lane 2a + s) side by side in lanes
  // (WindowWeights' floor per lane, so each lane holds the scalar's bits), then per
  // component one pointer and constant offsets, summed in KernelWeights::value_whole's order.
  MPAPIC_INLINE std::array<double, Dim> at(const std::array<double, Dim>& x) const {
    alignas(32) double frac[4 * groups];
    int first[4 * groups];
    bool inside = true;
    for (int gi = 0; gi < groups; ++gi) {
      const Lanes4 u = stencil_positions<Dim>(g_, inv_h_, x, gi);
      const Lanes4 b = floor_lanes(u);
      store_lanes(frac + 4 * gi, u - b);
      const auto ok = (b >= 0.0) & (b <= load_lanes(last_ + 4 * gi));
      inside &= (ok[0] & ok[1] & ok[2] & ok[3]) != 0;
      const IntLanes4 bi = __builtin_convertvector(b, IntLanes4);
      std::memcpy(first + 4 * gi, &bi, sizeof bi);
    }
    if (!inside) return at_seam(x);
    return sum<false>(first, first, frac);
  }

  // at() of four positions side by side (lane l: position l), each lane the bits of at();
  // false (u untouched) unless every lane is on the interior fast path.
  MPAPIC_INLINE bool at(const std::array<Lanes4, Dim>& x, std::array<Lanes4, Dim>& u) const {
    Lanes4 frac[2 * Dim], first[2 * Dim];
    for (int k = 0; k < 2 * Dim; ++k) {
      const int a = k / 2;
      const Lanes4 v = (x[a] - g_.origin[a]) * inv_h_ - (k % 2 ? 0.5 : 0.0);
      const Lanes4 b = floor_lanes(v);
      const auto ok = (b >= 0.0) & (b <= last_[k]);
      if ((ok[0] & ok[1] & ok[2] & ok[3]) == 0) return false;
      frac[k] = v - b;
      first[k] = b;
    }
    for (int c = 0; c < Dim; ++c) {
      const ChannelLayout<Dim>& l = layout_[c];
      const double* q = data_[c];
      Lanes4 origin = first[l.shift[0]];
      for (int a = 1; a < Dim; ++a) origin += first[2 * a + l.shift[a]] * static_cast<double>(l.stride[a]);
      std::size_t o[4];
      for (int k = 0; k < 4; ++k) o[k] = index_of(origin[k]);
      Lanes4 f[Dim];
      for (int a = 0; a < Dim; ++a) f[a] = frac[2 * a + l.shift[a]];
      u[c] = linear_sum<Dim>(f, [&](int dx, int dy, int dz) MPAPIC_INLINE {
        std::size_t n = static_cast<std::size_t>(dx) + static_cast<std::size_t>(dy) * l.stride[1];
        if constexpr (Dim == 3) n += static_cast<std::size_t>(dz) * l.stride[2];
        (void)dz;
        return lanes_of(q[o[0] + n], q[o[1] + n], q[o[2] + n], q[o[3] + n]);
      });
    }
    return true;
  }

 private:
  static constexpr int groups = (2 * Dim + 3) / 4;

  // The linear stencils' sums of each component from the nodes' indices (node0: first,
  // node1: second node of stencil k; !Wrapped: node1 is node0 + 1 and node0 = first).
  template <bool Wrapped>
  MPAPIC_INLINE std::array<double, Dim> sum(const int* node0, const int* node1, const double* frac) const {
    std::array<double, Dim> u;
    for (int c = 0; c < Dim; ++c) {
      const ChannelLayout<Dim>& l = layout_[c];
      const double* q = data_[c];
      if constexpr (!Wrapped)
        for (int a = 0; a < Dim; ++a) q += static_cast<std::size_t>(node0[2 * a + l.shift[a]]) * l.stride[a];
      // Offsets of node 0 and node 1 along axis a from q (along x with !Wrapped: 0 and 1).
      std::size_t off[Dim][2] = {};
      double f[Dim];
      for (int a = 0; a < Dim; ++a) {
        const int k = 2 * a + l.shift[a];
        f[a] = frac[k];
        off[a][0] = Wrapped ? static_cast<std::size_t>(node0[k]) * l.stride[a] : 0;
        off[a][1] = Wrapped ? static_cast<std::size_t>(node1[k]) * l.stride[a] : l.stride[a];
      }
      u[c] = linear_sum<Dim>(f, [&](int dx, int dy, int dz) MPAPIC_INLINE {
        std::size_t n = off[0][dx] + off[1][dy];
        if constexpr (Dim == 3) n += off[2][dz];
        (void)dz;
        return q[n];
      });
    }
    return u;
  }

  // On a periodic seam: the nodes wrapped, the same sums; else the general path.
  std::array<double, Dim> at_seam(const std::array<double, Dim>& x) const {
    alignas(32) double frac[4 * groups];
    int node0[4 * groups], node1[4 * groups];
    bool seam = true;
    for (int gi = 0; gi < groups; ++gi) {
      const Lanes4 u = stencil_positions<Dim>(g_, inv_h_, x, gi);
      const Lanes4 b = floor_lanes(u);
      store_lanes(frac + 4 * gi, u - b);
      const auto ok = (b >= load_lanes(seam_first_ + 4 * gi)) & (b <= load_lanes(seam_last_ + 4 * gi));
      seam &= (ok[0] & ok[1] & ok[2] & ok[3]) != 0;
      const Lanes4 period = load_lanes(period_ + 4 * gi), b1 = b + 1.0;
      const IntLanes4 i0 = __builtin_convertvector(b + (Lanes4)((b < 0.0) & (MaskLanes4)period), IntLanes4);
      const IntLanes4 i1 = __builtin_convertvector(b1 - (Lanes4)((b1 >= period) & (MaskLanes4)period), IntLanes4);
      std::memcpy(node0 + 4 * gi, &i0, sizeof i0);
      std::memcpy(node1 + 4 * gi, &i1, sizeof i1);
    }
    if (!seam) return at_general(x);
    return sum<true>(node0, node1, frac);
  }

  // Near a non-periodic side (walls: the kept nodes renormalised).
  std::array<double, Dim> at_general(const std::array<double, Dim>& x) const {
    const KernelWeights<Dim, LinearKernel, false> k(g_, inv_h_, x);
    std::array<double, Dim> u;
    for (int a = 0; a < Dim; ++a) {
      const double* q = data_[a];
      if (!k.cut) {
        u[a] = k.value_whole(layout_[a], q);
        continue;
      }
      double value = 0, total = 0;
      k.for_each_node(layout_[a], [&](std::size_t i, double wt, const auto&, const auto&) {
        value += wt * q[i];
        total += wt;
      });
      u[a] = total > 0 ? value / total : 0.0;
    }
    return u;
  }

  GridShape<Dim> g_;
  double inv_h_;
  alignas(32) double last_[4 * groups], seam_first_[4 * groups], seam_last_[4 * groups], period_[4 * groups];
  std::array<const double*, Dim> data_{};
  std::array<ChannelLayout<Dim>, Dim> layout_{};
};

// Linear interpolation of one staggered field at x (renormalised at walls): probes.
template <int Dim>
double sample_linear(const GridShape<Dim>& g, const StaggeredField<Dim>& q, const std::array<double, Dim>& x) {
  const KernelWeights<Dim, LinearKernel, false> k(g, 1.0 / g.h, x);
  double value = 0, total = 0;
  k.for_each_node(ChannelLayout<Dim>::of(q), [&](std::size_t i, double wt, const auto&, const auto&) {
    value += wt * q.data[i];
    total += wt;
  });
  return total > 0 ? value / total : 0.0;
}

}  // namespace mpapic
