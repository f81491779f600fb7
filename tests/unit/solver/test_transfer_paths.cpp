// The transfers' fast paths against the per-node formulas they regroup
// (solver/apic_transfer.md "Window rows"): P2G through WindowWeights adds the same bits as
// KernelWeights, G2P agrees to round-off, and the advection's VelocitySampler gives the
// bits of KernelWeights::value_whole, also for particles on a periodic seam (rows wrapped
// along y and z, nodes wrapped along x) and next to a wall. Four particles in lanes
// (FourWeights, the sampler on lanes) give each particle the bits of the one-particle formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/apic_transfer.hpp"
#include "solver/mimetic_curl.hpp"
#include "tests/support/unit_grid.hpp"

namespace mpapic {
namespace {

// x bounded by walls, y (and z) periodic: both kinds of side, and the seams of y and z;
// periodic_x: every axis periodic (the x seam too).
template <int Dim>
GridShape<Dim> mixed_box(int n, bool periodic_x = false) {
  std::array<bool, Dim> periodic;
  periodic.fill(true);
  periodic[0] = periodic_x;
  return test_support::unit_grid<Dim>(n, -0.25, periodic);
}

// Particles in every cell, several of them on each seam cell (0, n - 2, n - 1).
template <int Dim>
std::vector<std::array<double, Dim>> positions(const GridShape<Dim>& g) {
  UniformStream rng(7);
  std::vector<std::array<double, Dim>> xs;
  for (std::size_t l = 0; l < g.cell_count(); ++l) {
    const auto c = GridShape<Dim>::unlinear(g.n, l);
    for (int k = 0; k < 3; ++k) {
      std::array<double, Dim> x;
      for (int a = 0; a < Dim; ++a) x[a] = g.origin[a] + (c[a] + rng.next()) * g.h;
      xs.push_back(x);
    }
  }
  return xs;
}

// A smooth periodic field with no symmetry a wrong row could hide behind.
template <int Dim>
void fill(StaggeredField<Dim>& f, double phase) {
  for (std::size_t l = 0; l < f.size(); ++l) {
    const auto i = GridShape<Dim>::unlinear(f.dims, l);
    double s = phase;
    for (int a = 0; a < Dim; ++a) s += (0.37 + 0.11 * a) * i[a] * (a + 1);
    f.data[l] = std::sin(s) + 0.01 * static_cast<double>(l % 7);
  }
}

template <int Dim>
std::vector<StaggeredField<Dim>> channel_fields(const GridShape<Dim>& g) {
  std::vector<StaggeredField<Dim>> fs;
  for (const auto& f : make_face_velocity<Dim>(g)) fs.push_back(f);
  for (const auto& f : make_microrotation<Dim>(g)) fs.push_back(f);
  for (std::size_t c = 0; c < fs.size(); ++c) fill(fs[c], 0.3 * c);
  return fs;
}

template <int Dim>
int seam_cell(const GridShape<Dim>& g, const int* cell) {
  int seams = 0;
  for (int a = 0; a < Dim; ++a) seams += g.periodic[a] && (cell[a] == 0 || cell[a] >= g.n[a] - 2);
  return seams;
}

// P2G: the window rows (wrapped on y, z; on x node by node, scatter_seam_x) add, node by
// node, what KernelWeights adds. Fails if a wrapped row lands on the wrong sample or a
// weight differs in a bit.
template <int Dim>
void check_scatter_bits(bool periodic_x = false) {
  const auto g = mixed_box<Dim>(Dim == 2 ? 12 : 8, periodic_x);
  auto fields = channel_fields<Dim>(g);
  const double inv_h = 1.0 / g.h;
  std::vector<StaggeredField<Dim>> f_fast, m_fast, f_node, m_node;
  for (const auto& f : fields) {
    f_fast.emplace_back(g, f.stagger, 0.0);
    m_fast.emplace_back(g, f.stagger, 0.0);
  }
  f_node = f_fast;
  m_node = m_fast;
  int seam_windows = 0, seam_x = 0;
  for (const auto& x : positions<Dim>(g)) {
    const WindowWeights<Dim, QuadraticKernel, false> window(g, inv_h, x);
    const KernelWeights<Dim, QuadraticKernel, false> k(g, inv_h, x);
    if (window.inside) seam_windows += window.wrapped;
    seam_x += window.seam_x;
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const auto layout = ChannelLayout<Dim>::of(fields[c]);
      const double q = 0.5 + 0.1 * c;
      std::array<double, Dim> cp;
      for (int a = 0; a < Dim; ++a) cp[a] = 0.3 - 0.2 * a + 0.05 * c;
      if (window.inside && window.wrapped) window.template scatter<true>(layout, q, cp, f_fast[c].data.data(), m_fast[c].data.data());
      else if (window.inside) window.template scatter<false>(layout, q, cp, f_fast[c].data.data(), m_fast[c].data.data());
      else if (window.seam_x) window.scatter_seam_x(layout, q, cp, f_fast[c].data.data(), m_fast[c].data.data());
      else if (k.cut) k.template scatter<true>(layout, q, cp, f_fast[c].data.data(), m_fast[c].data.data());
      else k.template scatter<false>(layout, q, cp, f_fast[c].data.data(), m_fast[c].data.data());
      if (k.cut) k.template scatter<true>(layout, q, cp, f_node[c].data.data(), m_node[c].data.data());
      else k.template scatter<false>(layout, q, cp, f_node[c].data.data(), m_node[c].data.data());
    }
  }
  EXPECT_GT(seam_windows, 0) << "no particle on a periodic seam took the window path";
  if (periodic_x) EXPECT_GT(seam_x, 0) << "no particle on the x seam took scatter_seam_x";
  for (std::size_t c = 0; c < fields.size(); ++c)
    for (std::size_t l = 0; l < fields[c].size(); ++l) {
      ASSERT_EQ(m_fast[c].data[l], m_node[c].data[l]) << "channel " << c << " sample " << l;
      ASSERT_EQ(f_fast[c].data[l], f_node[c].data[l]) << "channel " << c << " sample " << l;
    }
}

// G2P: the window's regrouped sums agree with gather_whole to round-off, seams included.
// A wrong row moves the value by O(1) on this field.
template <int Dim, class K>
void check_gather_round_off() {
  const auto g = mixed_box<Dim>(Dim == 2 ? 12 : 8);
  const auto fields = channel_fields<Dim>(g);
  const double inv_h = 1.0 / g.h;
  int seam_windows = 0;
  for (const auto& x : positions<Dim>(g)) {
    const WindowWeights<Dim, K> window(g, inv_h, x);
    if (!window.inside) continue;
    seam_windows += window.wrapped;
    const KernelWeights<Dim, K> k(g, inv_h, x);
    ASSERT_FALSE(k.cut);
    for (const auto& f : fields) {
      const auto layout = ChannelLayout<Dim>::of(f);
      double v_fast, v_node;
      std::array<double, Dim> c_fast, c_node;
      if (window.wrapped) window.template gather<true>(layout, f.data.data(), v_fast, c_fast);
      else window.template gather<false>(layout, f.data.data(), v_fast, c_fast);
      k.gather_whole(layout, f.data.data(), v_node, c_node);
      EXPECT_NEAR(v_fast, v_node, 1e-13);
      for (int a = 0; a < Dim; ++a) EXPECT_NEAR(c_fast[a], c_node[a], 1e-12 * inv_h);
    }
  }
  EXPECT_GT(seam_windows, 0);
}

// Advection's linear samples: the bits of value_whole, seams included (wrapped rows).
template <int Dim>
void check_velocity_sampler_bits(bool periodic_x = false) {
  const auto g = mixed_box<Dim>(Dim == 2 ? 12 : 8, periodic_x);
  auto v = make_face_velocity<Dim>(g);
  std::array<const StaggeredField<Dim>*, Dim> vp;
  for (int a = 0; a < Dim; ++a) {
    fill(v[a], 1.1 * a);
    vp[a] = &v[a];
  }
  const VelocitySampler<Dim> sampler(g, vp);
  int seam_samples = 0;
  for (const auto& x : positions<Dim>(g)) {
    const KernelWeights<Dim, LinearKernel, false> k(g, 1.0 / g.h, x);
    if (k.cut) continue;  // next to a wall: at() is the general path itself
    seam_samples += seam_cell(g, k.cell) > 0;
    const auto u = sampler.at(x);
    for (int a = 0; a < Dim; ++a)
      ASSERT_EQ(u[a], k.value_whole(ChannelLayout<Dim>::of(v[a]), v[a].data.data())) << "component " << a;
  }
  EXPECT_GT(seam_samples, 0);
}

// Four particles in lanes: each lane's G2P is the bits of gather_whole for its particle, its
// P2G the bits of KernelWeights::scatter, and the sampler on lanes the bits of at() (or refuses, when a lane leaves the interior). A
// lane reading another particle's node or a wrong axis fails the bitwise comparison.
template <int Dim, class K>
void check_four_lanes_bits() {
  const auto g = mixed_box<Dim>(12);  // 3D too: an interior big enough for four lanes
  const auto fields = channel_fields<Dim>(g);
  std::array<const StaggeredField<Dim>*, Dim> vp;
  for (int a = 0; a < Dim; ++a) vp[a] = &fields[a];
  const VelocitySampler<Dim> sampler(g, vp);
  const double inv_h = 1.0 / g.h;
  const auto xs = positions<Dim>(g);
  int interior = 0, sampled = 0;
  // Particles taken 4 apart so that one group mixes cells (and neighbours of sides).
  for (std::size_t i = 0; i + 12 <= xs.size(); i += 5) {
    const std::array<std::size_t, 4> pick{i, i + 4, i + 8, i + 12 - 1};
    std::array<Lanes4, Dim> x{};
    for (int a = 0; a < Dim; ++a) x[a] = Lanes4{xs[pick[0]][a], xs[pick[1]][a], xs[pick[2]][a], xs[pick[3]][a]};
    const FourWeights<Dim, K> four(g, inv_h, x);
    bool whole = true;
    for (int l = 0; l < 4; ++l) whole = whole && !KernelWeights<Dim, K>(g, inv_h, xs[pick[l]]).cut;
    if (four.inside) {
      ASSERT_TRUE(whole) << "lanes called interior where a stencil is cut";
      ++interior;
      for (const auto& f : fields) {
        const auto layout = ChannelLayout<Dim>::of(f);
        Lanes4 value;
        std::array<Lanes4, Dim> affine;
        four.gather(layout, f.data.data(), value, affine);
        for (int l = 0; l < 4; ++l) {
          const KernelWeights<Dim, K> k(g, inv_h, xs[pick[l]]);
          for (int a = 0; a < Dim; ++a) ASSERT_EQ(four.cell[l][a], k.cell[a]);
          double v;
          std::array<double, Dim> c;
          k.gather_whole(layout, f.data.data(), v, c);
          ASSERT_EQ(value[l], v) << "lane " << l;
          for (int a = 0; a < Dim; ++a) ASSERT_EQ(affine[a][l], c[a]) << "lane " << l << " axis " << a;
        }
      }
    }
    // P2G: each lane's rows add what KernelWeights adds for its particle, in the same order.
    const FourWeights<Dim, K, false> offsets(g, inv_h, x);
    if (offsets.inside) {
      Lanes4 wx[2][4], tx[2][4];
      for (int s = 0; s < 2; ++s) offsets.x_rows(s, wx[s], tx[s]);
      for (std::size_t c = 0; c < fields.size(); ++c) {
        const auto layout = ChannelLayout<Dim>::of(fields[c]);
        StaggeredField<Dim> f_four(g, fields[c].stagger, 0.0), m_four = f_four, f_node = f_four, m_node = f_four;
        for (int l = 0; l < 4; ++l) {
          const double q = 0.5 + 0.1 * l;
          std::array<double, Dim> cp;
          for (int a = 0; a < Dim; ++a) cp[a] = 0.3 - 0.2 * a + 0.05 * l;
          const int s0 = layout.shift[0];
          offsets.scatter(layout, l, wx[s0][l], tx[s0][l], q, cp, f_four.data.data(), m_four.data.data());
          KernelWeights<Dim, K, false>(g, inv_h, xs[pick[l]]).template scatter<false>(layout, q, cp, f_node.data.data(), m_node.data.data());
        }
        for (std::size_t n = 0; n < f_four.size(); ++n) {
          ASSERT_EQ(m_four.data[n], m_node.data[n]) << "channel " << c << " sample " << n;
          ASSERT_EQ(f_four.data[n], f_node.data[n]) << "channel " << c << " sample " << n;
        }
      }
    }
    std::array<Lanes4, Dim> u;
    if (!sampler.at(x, u)) continue;
    ++sampled;
    for (int l = 0; l < 4; ++l) {
      const auto ul = sampler.at(xs[pick[l]]);
      for (int a = 0; a < Dim; ++a) ASSERT_EQ(u[a][l], ul[a]) << "lane " << l << " component " << a;
    }
  }
  EXPECT_GT(interior, 10);
  EXPECT_GT(sampled, 10);
}

TEST(TransferPaths, WindowScatterAddsTheBitsOfKernelWeights2D) { check_scatter_bits<2>(); }
TEST(TransferPaths, WindowScatterAddsTheBitsOfKernelWeights3D) { check_scatter_bits<3>(); }
TEST(TransferPaths, WindowScatterAddsTheBitsOfKernelWeightsOnAnXSeam2D) { check_scatter_bits<2>(true); }
TEST(TransferPaths, WindowScatterAddsTheBitsOfKernelWeightsOnAnXSeam3D) { check_scatter_bits<3>(true); }
TEST(TransferPaths, WindowGatherMatchesGatherWholeQuadratic2D) { check_gather_round_off<2, QuadraticKernel>(); }
TEST(TransferPaths, WindowGatherMatchesGatherWholeLinear3D) { check_gather_round_off<3, LinearKernel>(); }
TEST(TransferPaths, WindowGatherMatchesGatherWholeQuadratic3D) { check_gather_round_off<3, QuadraticKernel>(); }
TEST(TransferPaths, VelocitySamplerGivesTheBitsOfTheLinearStencil2D) { check_velocity_sampler_bits<2>(); }
TEST(TransferPaths, VelocitySamplerGivesTheBitsOfTheLinearStencil3D) { check_velocity_sampler_bits<3>(); }
TEST(TransferPaths, VelocitySamplerGivesTheBitsOfTheLinearStencilOnAnXSeam2D) { check_velocity_sampler_bits<2>(true); }
TEST(TransferPaths, VelocitySamplerGivesTheBitsOfTheLinearStencilOnAnXSeam3D) { check_velocity_sampler_bits<3>(true); }
TEST(TransferPaths, FourLanesGiveEachParticleItsBitsQuadratic2D) { check_four_lanes_bits<2, QuadraticKernel>(); }
TEST(TransferPaths, FourLanesGiveEachParticleItsBitsLinear2D) { check_four_lanes_bits<2, LinearKernel>(); }
TEST(TransferPaths, FourLanesGiveEachParticleItsBitsQuadratic3D) { check_four_lanes_bits<3, QuadraticKernel>(); }

}  // namespace
}  // namespace mpapic
