// APIC transfers (Jiang et al. 2015) on the MAC grid, both kernels.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/apic_transfer.hpp"
#include "solver/mimetic_curl.hpp"
#include "tests/support/unit_grid.hpp"

namespace mpapic {
namespace {

// Walls on every side.
template <int Dim>
GridShape<Dim> wall_box(int n) {
  return test_support::unit_grid<Dim>(n, 0.0, {});
}

template <int Dim>
std::vector<Particle<Dim>> scatter_particles(const GridShape<Dim>& g, int per_cell, std::uint64_t seed) {
  UniformStream rng(seed);
  std::vector<Particle<Dim>> ps;
  for (std::size_t l = 0; l < g.cell_count(); ++l) {
    const auto c = GridShape<Dim>::unlinear(g.n, l);
    for (const auto& o : jittered_offsets<Dim>(per_cell, rng)) {
      Particle<Dim> p;
      for (int a = 0; a < Dim; ++a) p.x[a] = g.origin[a] + (c[a] + o[a]) * g.h;
      ps.push_back(p);
    }
  }
  return ps;
}

template <int Dim>
struct Fields {
  FaceVelocity<Dim> v;
  Microrotation<Dim> w;
  explicit Fields(const GridShape<Dim>& g) : v(make_face_velocity<Dim>(g)), w(make_microrotation<Dim>(g)) {}
  std::vector<StaggeredField<Dim>*> channels() {
    std::vector<StaggeredField<Dim>*> ch;
    for (auto& f : v) ch.push_back(&f);
    for (auto& f : w) ch.push_back(&f);
    return ch;
  }
};

// A linear field q = a + g.x per channel survives P2G then G2P exactly, with the affine
// vector equal to its gradient (quadratic: also next to the walls). Fails for a sign error in C (APIC2D's reversed quadratic
// affine matrix), a wrong D (h^2/3 for quadratic) or a wrong stencil offset.
template <int Dim, class K>
void check_linear_field_survives() {
  const auto g = wall_box<Dim>(Dim == 2 ? 16 : 8);
  constexpr int NC = Particle<Dim>::channels;
  auto field = [](int ch, const std::array<double, Dim>& x) {
    double q = 0.3 - 0.7 * ch;
    for (int a = 0; a < Dim; ++a) q += (1.0 + ch - 2.5 * a + 0.3 * ch * a) * x[a];
    return q;
  };
  auto gradient = [](int ch, int a) { return 1.0 + ch - 2.5 * a + 0.3 * ch * a; };
  auto ps = scatter_particles<Dim>(g, Dim == 2 ? 4 : 8, 7);
  for (auto& p : ps)
    for (int ch = 0; ch < NC; ++ch) {
      p.q[ch] = field(ch, p.x);
      for (int a = 0; a < Dim; ++a) p.c[ch][a] = gradient(ch, a);
    }
  Fields<Dim> f(g);
  std::vector<StaggeredField<Dim>> mass;
  particles_to_grid<Dim, K>(g, ps, f.channels(), mass);
  // Every reached grid value is exact.
  for (int ch = 0; ch < NC; ++ch) {
    const auto& q = *f.channels()[ch];
    for (std::size_t l = 0; l < q.size(); ++l) {
      if (mass[ch].data[l] <= 0) continue;
      const auto x = g.position(q.stagger, GridShape<Dim>::unlinear(q.dims, l));
      ASSERT_NEAR(q.data[l], field(ch, x), 1e-12) << "channel " << ch;
    }
  }
  for (auto& p : ps) {
    p.q.fill(0);
    for (auto& c : p.c) c.fill(0);
  }
  std::vector<const StaggeredField<Dim>*> cf;
  for (auto* q : f.channels()) cf.push_back(q);
  grid_to_particles<Dim, K>(g, cf, ps);
  int checked = 0;
  for (const auto& p : ps) {
    // The quadratic kernel keeps at least two nodes per axis next to a wall, so its
    // least-squares affine vector is exact everywhere; the linear one only away from walls.
    bool interior = true;
    for (int a = 0; a < Dim; ++a) interior = interior && p.x[a] > 2 * g.h && p.x[a] < 1 - 2 * g.h;
    if (!interior && K::width == 2) continue;
    ++checked;
    for (int ch = 0; ch < NC; ++ch) {
      ASSERT_NEAR(p.q[ch], field(ch, p.x), 1e-10);
      for (int a = 0; a < Dim; ++a) ASSERT_NEAR(p.c[ch][a], gradient(ch, a), 1e-8) << "channel " << ch << " axis " << a;
    }
  }
  EXPECT_GT(checked, K::width == 3 ? static_cast<int>(ps.size()) - 1 : 100);
}

TEST(ApicTransfer, LinearFieldSurvivesQuadratic2D) { check_linear_field_survives<2, QuadraticKernel>(); }
TEST(ApicTransfer, LinearFieldSurvivesLinear2D) { check_linear_field_survives<2, LinearKernel>(); }
TEST(ApicTransfer, LinearFieldSurvivesQuadratic3D) { check_linear_field_survives<3, QuadraticKernel>(); }
TEST(ApicTransfer, LinearFieldSurvivesLinear3D) { check_linear_field_survives<3, LinearKernel>(); }

// Angular momentum L = sum m x cross v, with the particles' affine part
// sum_p (C_p D_p) : epsilon (Jiang et al. 2015, section 5.3), is conserved to round-off by
// P2G and by G2P (grid masses from the same positions). Fails if the affine term is left
// out of either transfer (PIC loses L), or if C and D do not match.
template <class K>
void check_angular_momentum() {
  const auto g = wall_box<2>(16);
  auto ps = scatter_particles<2>(g, 4, 3);
  std::vector<Particle<2>> inner;
  UniformStream rng(11);
  for (auto p : ps) {
    if (p.x[0] < 0.25 || p.x[0] > 0.75 || p.x[1] < 0.25 || p.x[1] > 0.75) continue;
    for (int ch = 0; ch < 3; ++ch) {
      p.q[ch] = rng.next() - 0.5;
      for (int a = 0; a < 2; ++a) p.c[ch][a] = 4 * (rng.next() - 0.5);
    }
    inner.push_back(p);
  }
  auto second_moment = [&](const Particle<2>& p, const Staggering<2>& s, int axis) {
    const KernelWeights<2, K> k(g, 1.0 / g.h, p.x);
    double d = 0;
    k.for_each_node(ChannelLayout<2>::of(StaggeredField<2>(g, s)),
                    [&](std::size_t, double w, const std::array<double, 2>& off, const auto&) {
                      d += w * off[axis] * off[axis];
                    });
    return d;
  };
  auto particle_l = [&](const std::vector<Particle<2>>& list) {
    double l = 0;
    for (const auto& p : list) {
      l += p.x[0] * p.q[1] - p.x[1] * p.q[0];
      l += p.c[1][0] * second_moment(p, GridShape<2>::face_staggering(1), 0) -
           p.c[0][1] * second_moment(p, GridShape<2>::face_staggering(0), 1);
    }
    return l;
  };
  Fields<2> f(g);
  std::vector<StaggeredField<2>> mass;
  particles_to_grid<2, K>(g, inner, f.channels(), mass);
  double grid_l = 0;
  for (int a = 0; a < 2; ++a)
    for (std::size_t l = 0; l < f.v[a].size(); ++l) {
      const auto x = g.position(f.v[a].stagger, GridShape<2>::unlinear(f.v[a].dims, l));
      grid_l += mass[a].data[l] * f.v[a].data[l] * (a == 0 ? -x[1] : x[0]);
    }
  const double before = particle_l(inner);
  EXPECT_NEAR(grid_l, before, 1e-12 * inner.size());
  // The affine part is far above the tolerance: dropping it (PIC) would fail the check.
  double plain = 0;
  for (const auto& p : inner) plain += p.x[0] * p.q[1] - p.x[1] * p.q[0];
  EXPECT_GT(std::abs(before - plain), 100 * 1e-12 * inner.size());
  std::vector<const StaggeredField<2>*> cf;
  for (auto* q : f.channels()) cf.push_back(q);
  grid_to_particles<2, K>(g, cf, inner);
  EXPECT_NEAR(particle_l(inner), grid_l, 1e-12 * inner.size());
}

TEST(ApicTransfer, AngularMomentumConservedQuadratic) { check_angular_momentum<QuadraticKernel>(); }
TEST(ApicTransfer, AngularMomentumConservedLinear) { check_angular_momentum<LinearKernel>(); }

}  // namespace
}  // namespace mpapic
