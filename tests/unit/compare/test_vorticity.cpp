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
    if (valid[p]) EXPECT_NEAR(w[3 * p + 2], -3.0, 1e-12) << p;
}

// Physics: N well-separated Lamb-Oseen vortices (Okubo-Weiss Q < -0.2 sigma_Q marks
// their cores) are counted as N; merging two into one region is not.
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
  auto q = vortex_indicator(g, grad);
  EXPECT_EQ(count_vortices(g, q, valid, 8), 5);
  // Solid-body rotation has Q = -omega^2 < 0 everywhere: one region.
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    v[3 * p] = -(x[1] - 0.5), v[3 * p + 1] = x[0] - 0.5;
  }
  SampleGrid gw = grid2(n, n, 1.0 / n, false);
  auto q2 = vortex_indicator(gw, velocity_gradient(gw, v, valid));
  EXPECT_EQ(count_regions_below(gw, q2, valid, 0.0, 8), 1);
}
