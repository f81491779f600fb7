// Vorticity operator and vortex counting on known flows.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "compare/vorticity.hpp"

using namespace mpapic::compare;
constexpr double pi = std::numbers::pi;

namespace {
SampleGrid grid2(int nx, int ny, double h, bool periodic) {
  SampleGrid g;
  g.dim = 2;
  g.n = {nx, ny, 1};
  g.h = h;
  g.origin = {0.5 * h, 0.5 * h, 0};
  g.periodic = {periodic, periodic, false};
  return g;
}
}  // namespace

// Physics: the vorticity of a linear shear u = (a y + b x, c x - b y) is c - a everywhere,
// also at walls and next to masked points (one-sided differences are exact for linear fields).
TEST(Vorticity, LinearFlowExactEverywhere) {
  SampleGrid g = grid2(20, 16, 0.1, false);
  std::vector<double> v(3 * g.size(), 0.0);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    v[3 * p] = 2.0 * x[1] + 0.5 * x[0];
    v[3 * p + 1] = -1.0 * x[0] - 0.5 * x[1];
  }
  for (int j = 6; j < 9; ++j)
    for (int i = 8; i < 12; ++i) valid[g.index(i, j, 0)] = 0, v[3 * g.index(i, j, 0)] = 99;  // a masked block
  auto w = vorticity(velocity_gradient(g, v, valid));
  for (std::size_t p = 0; p < g.size(); ++p)
    if (valid[p]) {
      EXPECT_NEAR(w[3 * p + 2], -3.0, 1e-12) << p;
    }
}

// Physics: N well-separated Lamb-Oseen vortices (Q > 0.2 sigma_Q, the Okubo-Weiss rule
// Q_ow < -0.2 sigma_Qow, marks their cores) are counted as N; merging two into one region
// is not.
TEST(Vorticity, CountsLambOseenVortices) {
  const int n = 256;
  SampleGrid g = grid2(n, n, 1.0 / n, false);  // open box: the 1/r far field has no periodic image
  struct V { double x, y, gamma; };
  std::vector<V> vs = {{0.2, 0.2, 1}, {0.7, 0.25, -1}, {0.5, 0.5, 0.8}, {0.2, 0.75, -1.2}, {0.75, 0.8, 1}};
  const double rc = 0.03;
  std::vector<double> v(3 * g.size(), 0.0);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    for (auto& o : vs) {
      double dx = x[0] - o.x, dy = x[1] - o.y;
      double r2 = dx * dx + dy * dy;
      double ut = r2 > 0 ? o.gamma / (2 * pi * r2) * (1 - std::exp(-r2 / (rc * rc))) : 0.0;  // u_theta / r
      v[3 * p] += -ut * dy;
      v[3 * p + 1] += ut * dx;
    }
  }
  auto grad = velocity_gradient(g, v, valid);
  auto q = q_criterion(g, grad);
  auto omega = vorticity(grad);
  EXPECT_EQ(count_vortices(g, q, omega, valid, VortexRule{8, 0.5}), 5);
  // Solid-body rotation has Q = omega^2 / 4 > 0 everywhere: one region.
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    v[3 * p] = -(x[1] - 0.5), v[3 * p + 1] = x[0] - 0.5;
  }
  SampleGrid gw = grid2(n, n, 1.0 / n, false);
  auto q2 = q_criterion(gw, velocity_gradient(gw, v, valid));
  EXPECT_NEAR(q2[gw.index(100, 100, 0)], 0.25 * 4.0, 1e-9);  // omega = 2
  EXPECT_EQ(count_regions_above(gw, q2, valid, 0.0, 8), 1);
}

namespace {
SampleGrid cube(int n, double h, bool periodic) {
  SampleGrid g;
  g.dim = 3;
  g.n = {n, n, n};
  g.h = h;
  g.origin = {0.5 * h, 0.5 * h, 0.5 * h};
  g.periodic = {periodic, periodic, periodic};
  return g;
}
// The ABC flow with A = B = C = 1 (a Beltrami field, curl v = v), or its mirror image
// x -> -x (curl v = -v).
std::vector<double> abc_flow(const SampleGrid& g, bool mirrored) {
  std::vector<double> v(3 * g.size());
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    const double s = mirrored ? -1.0 : 1.0, X = s * x[0], y = x[1], z = x[2];
    v[3 * p] = s * (std::sin(z) + std::cos(y));
    v[3 * p + 1] = std::sin(X) + std::cos(z);
    v[3 * p + 2] = std::sin(y) + std::cos(X);
  }
  return v;
}
}  // namespace

// Physics: the ABC flow is a Beltrami field (omega = v): relative helicity +1, its mirror
// image -1. On the grid the central difference of a unit mode is sin(h)/h times the exact
// derivative, so omega_h = (sin h / h) v exactly: helicity 3 sin(h)/h, enstrophy
// 3/2 (sin h / h)^2 (continuum 3 and 3/2). Each component sin a + cos b of two independent
// phases has skewness 0 and flatness <(s + c)^4> = 3/8 + 6/4 + 3/8 = 9/4.
TEST(Vorticity, AbcFlowHelicityEnstrophyAndMoments) {
  const int n = 24;
  const double h = 2 * pi / n, r = std::sin(h) / h;
  SampleGrid g = cube(n, h, true);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (bool mirrored : {false, true}) {
    auto v = abc_flow(g, mirrored);
    auto grad = velocity_gradient(g, v, valid);
    auto omega = vorticity(grad);
    auto st = field_statistics(g, v, omega, q_criterion(g, grad), {}, 2.0, valid, VortexRule{});
    const double sign = mirrored ? -1.0 : 1.0;
    ASSERT_TRUE(st.helicity && st.relative_helicity);
    EXPECT_NEAR(*st.relative_helicity, sign, 1e-12);
    EXPECT_NEAR(*st.helicity, sign * 3 * r, 1e-12);
    EXPECT_NEAR(st.enstrophy, 1.5 * r * r, 1e-12);
    EXPECT_NEAR(st.kinetic_energy, 1.5, 1e-12);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(*st.component_skewness[c], 0.0, 1e-12) << c;
      EXPECT_NEAR(*st.component_flatness[c], 2.25, 1e-12) << c;
    }
    EXPECT_NEAR(st.vorticity_flatness, 2.25, 1e-12);  // pooled components: the same
    ASSERT_TRUE(st.magnitude_skewness && st.magnitude_flatness);
  }
  // A field with no helicity: the planar Taylor-Green vortex (v in xy, omega along z).
  std::vector<double> tg(3 * g.size(), 0.0);
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    tg[3 * p] = std::sin(x[0]) * std::cos(x[1]), tg[3 * p + 1] = -std::cos(x[0]) * std::sin(x[1]);
  }
  auto grad = velocity_gradient(g, tg, valid);
  auto st = field_statistics(g, tg, vorticity(grad), q_criterion(g, grad), {}, 2.0, valid, VortexRule{});
  EXPECT_NEAR(*st.relative_helicity, 0.0, 1e-12);
}

// Physics: for a planar flow the 3D Q = 1/2 (|Omega|^2 - |S|^2) equals the 2D one,
// -Q_ow / 4 with Okubo-Weiss Q_ow = s_n^2 + s_s^2 - omega^2.
TEST(Vorticity, QCriterionIsOneQuantityIn2DAnd3D) {
  std::vector<double> grad2(9, 0.0);
  grad2[0] = 0.7, grad2[1] = -1.3, grad2[3] = 2.1, grad2[4] = -0.7;  // du/dx, du/dy, dv/dx, dv/dy
  SampleGrid g2, g3;
  g2.dim = 2, g3.dim = 3;
  const double sn = 1.4, ss = 0.8, om = 3.4;
  EXPECT_NEAR(q_criterion(g2, grad2)[0], -0.25 * (sn * sn + ss * ss - om * om), 1e-14);
  EXPECT_NEAR(q_criterion(g3, grad2)[0], q_criterion(g2, grad2)[0], 1e-14);
  // Pure strain: Q = -|S|^2 / 2 < 0; rigid rotation about z at rate 1 (omega = 2): |Omega|^2 = 2, Q = 1.
  std::vector<double> strain(9, 0.0), rotation(9, 0.0);
  strain[0] = 1, strain[4] = -0.4, strain[8] = -0.6;
  rotation[1] = -1, rotation[3] = 1;
  EXPECT_NEAR(q_criterion(g3, strain)[0], -0.5 * (1 + 0.16 + 0.36), 1e-14);
  EXPECT_NEAR(q_criterion(g3, rotation)[0], 1.0, 1e-14);
}

// Physics: separated Lamb-Oseen tubes along x, y and z (core radius rc, Q > 0 inside
// ~1.12 rc) are counted one region each by Q > <|Omega|^2> / 2, their number in total; a pure
// strain (Q < 0 everywhere) has none, and a tube cut by a masked slab counts twice.
TEST(Vorticity, CountsVortexTubesIn3D) {
  const int n = 64;
  SampleGrid g = cube(n, 1.0 / n, false);
  struct Tube { int axis; double a, b, gamma; };  // axis, the two other coordinates of its centre line
  // Skew tubes along axes a and b at least 0.3 apart (the distance of their centre lines).
  std::vector<Tube> tubes = {{2, 0.2, 0.2, 1.0}, {2, 0.8, 0.35, -0.8}, {0, 0.7, 0.8, 1.2}, {1, 0.25, 0.5, -1.0}};
  const double rc = 0.04;
  std::vector<double> v(3 * g.size(), 0.0);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    for (auto& t : tubes) {
      const int b = (t.axis + 1) % 3, c = (t.axis + 2) % 3;  // right-handed (b, c, axis)
      double db = x[b] - t.a, dc = x[c] - t.b, r2 = db * db + dc * dc;
      double ut = t.gamma / (2 * pi * r2) * (1 - std::exp(-r2 / (rc * rc)));
      v[3 * p + b] += -ut * dc;
      v[3 * p + c] += ut * db;
    }
  }
  auto grad = velocity_gradient(g, v, valid);
  auto q = q_criterion(g, grad);
  auto omega = vorticity(grad);
  EXPECT_EQ(count_vortices(g, q, omega, valid, VortexRule{8, 0.5}), 4);
  // [compare] q_threshold moves the cut: above every core's peak, nothing is counted.
  EXPECT_EQ(count_vortices(g, q, omega, valid, VortexRule{8, 1e4}), 0);
  // The threshold is <|Omega|^2> / 2 = <|omega|^2> / 4.
  double o2 = 0;
  for (std::size_t p = 0; p < g.size(); ++p) o2 += 0.5 * (omega[3 * p] * omega[3 * p] + omega[3 * p + 1] * omega[3 * p + 1] + omega[3 * p + 2] * omega[3 * p + 2]);
  EXPECT_NEAR(*vortex_threshold(g, q, omega, valid, VortexRule{8, 0.5}), 0.5 * o2 / g.size(), 1e-9 * o2 / g.size());
  // A masked slab z in [0.45, 0.55] cuts both z tubes in two: 6 regions.
  auto cut = valid;
  for (std::size_t p = 0; p < g.size(); ++p)
    if (std::abs(g.point(p)[2] - 0.5) < 0.05) cut[p] = 0;
  EXPECT_EQ(count_vortices(g, q, omega, cut, VortexRule{8, 0.5}), 6);
  // Pure strain u = (x, -y, 0): no vortex.
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    v[3 * p] = x[0], v[3 * p + 1] = -x[1], v[3 * p + 2] = 0.1 * x[1];
  }
  grad = velocity_gradient(g, v, valid);
  q = q_criterion(g, grad);
  EXPECT_EQ(count_regions_above(g, q, valid, 0.0, 1), 0);
}
