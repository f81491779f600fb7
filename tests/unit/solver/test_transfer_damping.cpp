// Per-mode damping of one step's APIC transfers on the 3D MAC grid (G2P then P2G, no
// pressure, no advection): a single Fourier mode of every channel's grid values comes back
// multiplied by the factor derived in solver/apic_transfer.md "Damping per Fourier mode".
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "solver/apic_transfer.hpp"
#include "solver/mimetic_curl.hpp"

namespace mpapic {
namespace {

constexpr double pi = std::numbers::pi;

// The B-splines written out (not through kernels.hpp) and their derivatives, in grid units.
double spline(int width, double u) {
  u = std::abs(u);
  if (width == 2) return u < 1 ? 1 - u : 0.0;
  return u < 0.5 ? 0.75 - u * u : u < 1.5 ? 0.5 * (1.5 - u) * (1.5 - u) : 0.0;
}
double spline_slope(int width, double u) {
  const double a = std::abs(u), sign = u < 0 ? -1.0 : 1.0;
  if (width == 2) return a < 1 ? -sign : 0.0;
  return a < 0.5 ? -2 * u : a < 1.5 ? -sign * (1.5 - a) : 0.0;
}

// One axis of the transfer cycle, in grid units: a particle at x_node + s from the node
// it returns to, a node m further on that it was read from. G2P then P2G of the mode
// e^{i theta m} gives per axis P = sum N(s) N(m - s) e^{i theta m} (the PIC part) and the
// affine term Q = sum N(s) (-s) a(m - s) e^{i theta m}, with a(d) = 4 N(d) d (quadratic:
// c = B D^-1, D = h^2/4) or a(d) = -N'(d) (linear: c = grad of the interpolant).
struct AxisSymbol {
  double pic = 0, affine = 0, mass = 0;
};
AxisSymbol axis_symbol(int width, double theta, const std::vector<double>& offsets) {
  std::complex<double> p = 0, q = 0;
  double mass = 0;
  for (double s : offsets) {
    mass += spline(width, s);
    for (int m = -3; m <= 3; ++m) {
      const double d = m - s;
      const std::complex<double> e = std::polar(1.0, theta * m);
      const double a = width == 3 ? 4 * spline(3, d) * d : -spline_slope(2, d);
      p += spline(width, s) * spline(width, d) * e;
      q += spline(width, s) * (-s) * a * e;
    }
  }
  return {p.real(), q.real(), mass};
}
// The 3D factor of a channel: the weight is a product over axes and the affine term a sum
// of one axis each, so G = prod_a P_a + sum_a Q_a prod_{b != a} P_b (over the mass).
double mode_factor(const std::array<AxisSymbol, 3>& axis) {
  double pic = 1, mass = 1, affine = 0;
  for (int a = 0; a < 3; ++a) {
    pic *= axis[a].pic, mass *= axis[a].mass;
    affine += axis[a].affine * axis[(a + 1) % 3].pic * axis[(a + 2) % 3].pic;
  }
  return (pic + affine) / mass;
}

// The continuum limit (particles spread uniformly), derived in apic_transfer.md.
struct Continuum {
  static double pic(int width, double t) {
    return width == 3 ? 11.0 / 20 + 13.0 / 30 * std::cos(t) + std::cos(2 * t) / 60 : (2 + std::cos(t)) / 3;
  }
  static double affine(int width, double t) {
    return width == 3 ? 43.0 / 140 - 17.0 / 70 * std::cos(t) - 9.0 / 140 * std::cos(2 * t) : (1 - std::cos(t)) / 3;
  }
  static double factor(int width, const std::array<double, 3>& t) {
    std::array<AxisSymbol, 3> axis;
    for (int a = 0; a < 3; ++a) axis[a] = {pic(width, t[a]), affine(width, t[a]), 1.0};
    return mode_factor(axis);
  }
};

// The periodic 3D grid of n cells per axis (unequal, so axes cannot be confused), h = 1/16.
GridShape<3> periodic_grid(const std::array<int, 3>& n) {
  GridShape<3> g;
  g.n = n;
  g.h = 1.0 / 16;
  g.periodic = {true, true, true};
  return g;
}

// Particles on the lattice of k per axis in every cell, at (c + (j + 1/2) / k) h.
std::vector<Particle<3>> lattice_particles(const GridShape<3>& g, int k) {
  std::vector<Particle<3>> ps;
  for (std::size_t l = 0; l < g.cell_count(); ++l) {
    const auto c = GridShape<3>::unlinear(g.n, l);
    for (int e = 0; e < k * k * k; ++e) {
      Particle<3> p;
      for (int a = 0, r = e; a < 3; ++a, r /= k) p.x[a] = g.origin[a] + (c[a] + (r % k + 0.5) / k) * g.h;
      ps.push_back(p);
    }
  }
  return ps;
}

struct ModeResult {
  double factor, residual;  // projection on the mode; |rest| / |mode|
};

// Every channel (3 face velocities, 3 edge microrotations) set to cos(k.x + phase) with
// k_a = 2 pi m_a / L_a, then G2P and P2G; the result projected on each channel's mode.
template <class K>
std::vector<ModeResult> transfer_mode(const GridShape<3>& g, std::vector<Particle<3>>& ps, const std::array<int, 3>& m) {
  auto v = make_face_velocity<3>(g);
  auto w = make_microrotation<3>(g);
  std::vector<StaggeredField<3>*> channels;
  for (auto& f : v) channels.push_back(&f);
  for (auto& f : w) channels.push_back(&f);
  auto mode = [&](const StaggeredField<3>& f, std::size_t l, int ch) {
    const auto x = g.position(f.stagger, GridShape<3>::unlinear(f.dims, l));
    double phase = 0.4 + 0.9 * ch;
    for (int a = 0; a < 3; ++a) phase += 2 * pi * m[a] / (g.n[a] * g.h) * x[a];
    return std::cos(phase);
  };
  for (std::size_t ch = 0; ch < channels.size(); ++ch)
    for (std::size_t l = 0; l < channels[ch]->size(); ++l) channels[ch]->data[l] = mode(*channels[ch], l, int(ch));
  std::vector<const StaggeredField<3>*> source(channels.begin(), channels.end());
  grid_to_particles<3, K>(g, source, ps);
  auto v2 = make_face_velocity<3>(g);
  auto w2 = make_microrotation<3>(g);
  std::vector<StaggeredField<3>*> back;
  for (auto& f : v2) back.push_back(&f);
  for (auto& f : w2) back.push_back(&f);
  std::vector<StaggeredField<3>> mass;
  particles_to_grid<3, K>(g, ps, back, mass);
  std::vector<ModeResult> out;
  for (std::size_t ch = 0; ch < back.size(); ++ch) {
    double qm = 0, mm = 0, rest = 0;
    for (std::size_t l = 0; l < back[ch]->size(); ++l) {
      const double e = mode(*back[ch], l, int(ch));
      qm += back[ch]->data[l] * e, mm += e * e;
    }
    const double factor = qm / mm;
    for (std::size_t l = 0; l < back[ch]->size(); ++l)
      rest += std::pow(back[ch]->data[l] - factor * mode(*back[ch], l, int(ch)), 2);
    out.push_back({factor, std::sqrt(rest / mm)});
  }
  return out;
}

// The offsets s = (x_p - x_node) / h of a lattice of k per axis from a node at `node`
// (0: on cell boundaries, 0.5: at centres), all that reach it.
std::vector<double> lattice_offsets(int k, double node) {
  std::vector<double> s;
  for (int c = -3; c <= 3; ++c)
    for (int j = 0; j < k; ++j) s.push_back(c + (j + 0.5) / k - node);
  return s;
}

const std::vector<std::array<int, 3>> modes = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {4, 0, 0}, {8, 0, 0}, {0, 6, 0},
                                               {3, 2, 1}, {5, 4, 2}, {8, 6, 4}, {6, -3, 2}, {2, 5, -3}, {7, 1, 3}};

// On a particle lattice the transfers commute with shifts by h, so each mode is carried to
// itself (the rest is round-off) times the factor from the per-axis sums above, for every
// channel with its own staggering: faces and edges see the lattice from different offsets.
// Fails for a wrong affine sign or D (the quadratic factor would exceed 1 at high k), a
// dropped affine term (PIC's prod P: about 0.13 at the Nyquist mode along one axis
// instead of 0.62) or
// channels mixed up.
template <class K>
void check_lattice_factors(int per_axis) {
  const auto g = periodic_grid({16, 12, 8});
  auto ps = lattice_particles(g, per_axis);
  for (const auto& m : modes) {
    const auto result = transfer_mode<K>(g, ps, m);
    const auto v = make_face_velocity<3>(g);
    const auto w = make_microrotation<3>(g);
    for (int ch = 0; ch < 6; ++ch) {
      const auto& stagger = ch < 3 ? v[ch].stagger : w[ch - 3].stagger;
      std::array<AxisSymbol, 3> axis;
      for (int a = 0; a < 3; ++a)
        axis[a] = axis_symbol(K::width, 2 * pi * m[a] / g.n[a], lattice_offsets(per_axis, stagger[a] ? 0.5 : 0.0));
      const double predicted = mode_factor(axis);
      EXPECT_NEAR(result[ch].factor, predicted, 1e-12) << "mode " << m[0] << " " << m[1] << " " << m[2] << " channel " << ch;
      EXPECT_LT(result[ch].residual, 1e-12) << "mode " << m[0] << " " << m[1] << " " << m[2] << " channel " << ch;
      EXPECT_LE(result[ch].factor, 1.0 + 1e-12);
    }
  }
}

TEST(TransferDamping, LatticeModesQuadratic2PerAxis) { check_lattice_factors<QuadraticKernel>(2); }
TEST(TransferDamping, LatticeModesQuadratic3PerAxis) { check_lattice_factors<QuadraticKernel>(3); }
TEST(TransferDamping, LatticeModesLinear2PerAxis) { check_lattice_factors<LinearKernel>(2); }

// The per-axis lattice sums tend to the continuum factor of apic_transfer.md (the uniform
// spread of particles). They are midpoint sums of piecewise polynomials, whose 1 / k^2
// error term is the jump of the integrand's slope (Euler-Maclaurin): the linear kernel's
// products have kinks, so order 2; the quadratic B-spline is C^1, so its h^2 terms cancel
// and the order is 4. Fails if the closed form is wrong in any coefficient.
TEST(TransferDamping, LatticeSumsTendToTheContinuumFactor) {
  for (int width : {2, 3}) {
    const double order_ratio = width == 2 ? 4.0 : 16.0;  // error ratio per halving of 1 / k
    double previous = 0;
    for (int k : {4, 8, 16, 32}) {
      double worst = 0;
      for (double node : {0.0, 0.5})
        for (int i = 0; i <= 32; ++i) {
          const double t = pi * i / 32;
          const auto s = axis_symbol(width, t, lattice_offsets(k, node));
          worst = std::max({worst, std::abs(s.pic / s.mass - Continuum::pic(width, t)),
                            std::abs(s.affine / s.mass - Continuum::affine(width, t))});
        }
      if (previous > 0) {
        EXPECT_GT(previous / worst, 0.85 * order_ratio) << "width " << width << " k " << k;
        EXPECT_LT(previous / worst, 1.2 * order_ratio) << "width " << width << " k " << k;
      }
      previous = worst;
    }
    EXPECT_LT(previous, 1e-3);
  }
  // The solver's 2 per axis against the continuum: the gap the table in apic_transfer.md uses.
  double gap = 0;
  for (double node : {0.0, 0.5})
    for (int i = 0; i <= 32; ++i) {
      const double t = pi * i / 32;
      const auto s = axis_symbol(3, t, lattice_offsets(2, node));
      gap = std::max(gap, std::abs((s.pic + s.affine) / s.mass - (Continuum::pic(3, t) + Continuum::affine(3, t))));
    }
  std::printf("quadratic, 2 per axis: largest 1D gap to the continuum factor %.2e\n", gap);
  EXPECT_LT(gap, 1e-2);
}

// The continuum factor loses energy only at fourth order in the wavenumber (theta = k h):
//   quadratic: 1 - G = sum_a theta_a^4 / 42 + sum_{a<b} theta_a^2 theta_b^2 / 16 + O(theta^6),
//   linear:    1 - G = sum_{a<b} theta_a^2 theta_b^2 / 36 + O(theta^6) (nothing along an axis),
// checked at |theta| = 0.05 in four directions. Then the table of apic_transfer.md: the
// factor at the Taylor-Green octant's wavenumbers (h = pi / 64) along an axis, a face and a
// body diagonal, and its mean over the shell's directions.
TEST(TransferDamping, ContinuumFactorLosesAtFourthOrder) {
  for (const std::array<double, 3>& t : std::vector<std::array<double, 3>>{
           {0.05, 0, 0}, {0.05 / std::sqrt(2.0), 0.05 / std::sqrt(2.0), 0}, {0.05 / std::sqrt(3.0), 0.05 / std::sqrt(3.0), 0.05 / std::sqrt(3.0)},
           {0.02, 0.03, -0.0387}}) {
    double quartic = 0, cross = 0;
    for (int a = 0; a < 3; ++a) quartic += std::pow(t[a], 4), cross += t[a] * t[a] * t[(a + 1) % 3] * t[(a + 1) % 3];
    const double quadratic = quartic / 42 + cross / 16, linear = cross / 36;
    EXPECT_NEAR((1 - Continuum::factor(3, t)) / quadratic, 1.0, 3e-3) << t[0] << " " << t[1] << " " << t[2];
    if (linear > 0) EXPECT_NEAR((1 - Continuum::factor(2, t)) / linear, 1.0, 3e-3) << t[0] << " " << t[1] << " " << t[2];
    else EXPECT_NEAR(Continuum::factor(2, t), 1.0, 1e-15);
  }
  // Directions on the unit sphere (a Fibonacci lattice) for the shell means.
  std::vector<std::array<double, 3>> directions;
  const int count = 2000;
  for (int i = 0; i < count; ++i) {
    const double z = 1 - (i + 0.5) * 2 / count, r = std::sqrt(1 - z * z), phi = i * pi * (3 - std::sqrt(5.0));
    directions.push_back({r * std::cos(phi), r * std::sin(phi), z});
  }
  std::printf("   k  theta | quadratic: axis    face    body   shell | linear: axis   shell\n");
  for (int k : {1, 2, 4, 8, 12, 16, 20, 25, 32, 40, 45, 48, 56, 64}) {
    const double th = k * pi / 64, f = th / std::sqrt(2.0), b = th / std::sqrt(3.0);
    double shell[2] = {0, 0};
    for (const auto& d : directions)
      for (int w = 0; w < 2; ++w) shell[w] += Continuum::factor(w + 2, {th * d[0], th * d[1], th * d[2]}) / count;
    std::printf("  %2d  %5.3f |          %6.4f  %6.4f  %6.4f  %6.4f |       %6.4f  %6.4f\n", k, th, Continuum::factor(3, {th, 0, 0}),
                Continuum::factor(3, {f, f, 0}), Continuum::factor(3, {b, b, b}), shell[1], Continuum::factor(2, {th, 0, 0}), shell[0]);
  }
}

// The solver's seeding (8 jittered particles a cell, one in each octant) breaks the shift
// symmetry: a mode comes back as about the continuum factor (the seeding's average) plus
// energy scattered into other modes. Mean over 5 seeds within 5e-3 of it (2e-3 at the
// lowest mode), printed beside the scattered part.
template <class K>
void check_jittered(double low_mode_tolerance, double tolerance) {
  const auto g = periodic_grid({16, 12, 8});
  for (const auto& m : std::vector<std::array<int, 3>>{{1, 0, 0}, {4, 0, 0}, {8, 0, 0}, {3, 2, 1}, {8, 6, 4}}) {
    std::array<double, 3> t;
    for (int a = 0; a < 3; ++a) t[a] = 2 * pi * m[a] / g.n[a];
    const double continuum = Continuum::factor(K::width, t);
    double mean = 0, rest = 0;
    const int seeds = 5;
    for (int seed = 1; seed <= seeds; ++seed) {
      UniformStream rng(seed);
      std::vector<Particle<3>> ps;
      for (std::size_t l = 0; l < g.cell_count(); ++l) {
        const auto c = GridShape<3>::unlinear(g.n, l);
        for (const auto& o : jittered_offsets<3>(8, rng)) {
          Particle<3> p;
          for (int a = 0; a < 3; ++a) p.x[a] = g.origin[a] + (c[a] + o[a]) * g.h;
          ps.push_back(p);
        }
      }
      const auto r = transfer_mode<K>(g, ps, m)[0];
      mean += r.factor / seeds, rest += r.residual / seeds;
    }
    std::printf("%s mode %d %d %d: jittered factor %.4f, continuum %.4f, scattered |rest| / |mode| %.4f\n",
                K::width == 3 ? "quadratic" : "linear", m[0], m[1], m[2], mean, continuum, rest);
    const bool low = m == std::array<int, 3>{1, 0, 0};
    EXPECT_NEAR(mean, continuum, low ? low_mode_tolerance : tolerance) << m[0] << " " << m[1] << " " << m[2];
  }
}

TEST(TransferDamping, JitteredSeedingFollowsTheContinuumFactorQuadratic) { check_jittered<QuadraticKernel>(2e-3, 5e-3); }
TEST(TransferDamping, JitteredSeedingFollowsTheContinuumFactorLinear) { check_jittered<LinearKernel>(2e-3, 5e-3); }

}  // namespace
}  // namespace mpapic
