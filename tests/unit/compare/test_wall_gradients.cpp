// velocity_gradient at the domain's walls: mirror ghosts at free-slip sides, the one-sided
// stencil at no-slip sides (compare/vortex_statistics.md, "Walls").
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "compare/spectra.hpp"
#include "compare/vorticity.hpp"

using namespace mpapic;
using namespace mpapic::compare;
constexpr double pi = std::numbers::pi;

namespace {
// The case's grid (sample_grid, as compare builds it): n cells per axis of a box of the
// given size, sides as listed (x_min, x_max, y_min, ...).
SampleGrid case_grid(int dim, std::array<double, 3> size, std::array<int, 3> cells, std::array<SideType, 6> sides) {
  DomainSpec d;
  d.dim = dim;
  d.size = size;
  d.cells = cells;
  d.boundary = sides;
  return sample_grid(d);
}
constexpr SideType P = SideType::periodic, F = SideType::free_slip, N = SideType::no_slip;

// The Taylor-Green field u = sin x cos y cos z, v = -cos x sin y cos z, w = 0 on its
// symmetry cell [0, pi]^3, its gradient G_ij = du_i/dx_j and vorticity
// (-cos x sin y sin z, -sin x cos y sin z, 2 sin x sin y cos z).
struct TgCell {
  SampleGrid g;
  std::vector<double> v, grad, omega;
};
TgCell tg_cell(int n, SideType s) {
  TgCell t{case_grid(3, {pi, pi, pi}, {n, n, n}, {s, s, s, s, s, s}), {}, {}, {}};
  t.v.assign(3 * t.g.size(), 0.0), t.grad.assign(9 * t.g.size(), 0.0), t.omega.resize(3 * t.g.size());
  for (std::size_t p = 0; p < t.g.size(); ++p) {
    auto [x, y, z] = t.g.point(p);
    const double sx = std::sin(x), cx = std::cos(x), sy = std::sin(y), cy = std::cos(y), sz = std::sin(z), cz = std::cos(z);
    t.v[3 * p] = sx * cy * cz;
    t.v[3 * p + 1] = -cx * sy * cz;
    double* G = &t.grad[9 * p];
    G[0] = cx * cy * cz, G[1] = -sx * sy * cz, G[2] = -sx * cy * sz;
    G[3] = sx * sy * cz, G[4] = -cx * cy * cz, G[5] = cx * sy * sz;
    t.omega[3 * p] = -cx * sy * sz;
    t.omega[3 * p + 1] = -sx * cy * sz;
    t.omega[3 * p + 2] = 2 * sx * sy * cz;
  }
  return t;
}
struct Errors {
  double omega_max = 0;  // max |omega_h - omega|
  double cube_max = 0;   // max |G_h - (sin h / h) G| over all 9 components: the periodic cube's operator
  double enstrophy = 0;  // Z_h = 1/2 <|omega_h|^2>
};
Errors tg_errors(int n, SideType s) {
  TgCell t = tg_cell(n, s);
  std::vector<std::uint8_t> valid(t.g.size(), 1);
  auto grad = velocity_gradient(t.g, t.v, valid);
  auto w = vorticity(grad);
  const double r = std::sin(t.g.h) / t.g.h;
  Errors e;
  for (std::size_t i = 0; i < w.size(); ++i) e.omega_max = std::max(e.omega_max, std::abs(w[i] - t.omega[i]));
  for (std::size_t i = 0; i < grad.size(); ++i) e.cube_max = std::max(e.cube_max, std::abs(grad[i] - r * t.grad[i]));
  e.enstrophy = field_statistics(t.g, t.v, w, q_criterion(t.g, grad), {}, 2.0, valid, VortexRule{}).enstrophy;
  return e;
}
}  // namespace

// Physics: the planes x, y, z = 0, pi of the Taylor-Green vortex are mirror planes (free-slip
// walls), so the symmetry cell holds the periodic cube's field, and a wall-aware operator
// gives the cube's discrete gradient at every point, the planes included: the central
// difference of a unit mode is sin(h)/h times the exact derivative, so G_h = (sin h / h) G,
// omega_h = (sin h / h) omega and Z_h = 3/8 (sin h / h)^2 (continuum 3/8). Vorticity and
// enstrophy converge at second order (observed on 16^3 and 32^3). The one-sided stencil at
// the planes (the sides taken as open: the operator before the ghosts) is not the cube's:
// its normal strain du_a/dx_a there errs by -h^2/3 f''' against the cube's h^2/6 f'''.
TEST(WallGradients, TaylorGreenSymmetryCellIsThePeriodicCube) {
  double omega_err[2], z_err[2];
  for (int m = 0; m < 2; ++m) {
    const int n = 16 << m;
    const double h = pi / n, r = std::sin(h) / h;
    Errors e = tg_errors(n, F);
    EXPECT_LT(e.cube_max, 1e-13) << n;
    EXPECT_NEAR(e.enstrophy, 0.375 * r * r, 1e-13) << n;
    omega_err[m] = e.omega_max;
    z_err[m] = std::abs(e.enstrophy - 0.375);
    Errors open = tg_errors(n, SideType::outflow);
    EXPECT_GT(open.cube_max, 0.4 * h * h) << n;  // ~ h^2/2 |cos| at the planes
  }
  EXPECT_NEAR(std::log2(omega_err[0] / omega_err[1]), 2.0, 0.02);
  EXPECT_NEAR(std::log2(z_err[0] / z_err[1]), 2.0, 0.02);
}

// Physics: in a channel with free-slip walls at y = 0, 1 (periodic in x) the shear profile
// u = cos(pi y) has du/dy = 0 at the walls and v = sin(pi x) sin(pi y) vanishes there; both
// continue smoothly through the walls by their mirror images (u even, v odd). So every
// gradient component, at the wall rows too, is the interior stencil's: sin(k h)/(k h) times
// the exact one for each mode k. In the wall row du/dy (-pi sin(pi h/2)) is itself O(h), so
// its error is O(h^3) (observed order 3 on 16 and 32 rows); dv/dy's is O(h^2) there.
TEST(WallGradients, FreeSlipChannelShearThroughMirrorGhosts) {
  double wall_err[2];
  for (int m = 0; m < 2; ++m) {
    const int ny = 16 << m;
    SampleGrid g = case_grid(2, {2.0, 1.0, 1.0}, {2 * ny, ny, 1}, {P, P, F, F, P, P});
    const double h = g.h, r = std::sin(pi * h) / (pi * h);
    std::vector<double> v(3 * g.size(), 0.0);
    std::vector<std::uint8_t> valid(g.size(), 1);
    for (std::size_t p = 0; p < g.size(); ++p) {
      auto [x, y, z] = g.point(p);
      v[3 * p] = std::cos(pi * y);
      v[3 * p + 1] = std::sin(pi * x) * std::sin(pi * y);
    }
    auto grad = velocity_gradient(g, v, valid);
    auto w = vorticity(grad);
    wall_err[m] = 0;
    for (std::size_t p = 0; p < g.size(); ++p) {
      auto [x, y, z] = g.point(p);
      const double dudy = -pi * std::sin(pi * y), dvdx = pi * std::cos(pi * x) * std::sin(pi * y),
                   dvdy = pi * std::sin(pi * x) * std::cos(pi * y);
      EXPECT_NEAR(grad[9 * p + 1], r * dudy, 1e-12) << p;
      EXPECT_NEAR(grad[9 * p + 3], r * dvdx, 1e-12) << p;
      EXPECT_NEAR(grad[9 * p + 4], r * dvdy, 1e-12) << p;
      EXPECT_NEAR(w[3 * p + 2], r * (dvdx - dudy), 1e-12) << p;
      if (y < h) wall_err[m] = std::max(wall_err[m], std::abs(grad[9 * p + 1] - dudy));
    }
  }
  EXPECT_NEAR(std::log2(wall_err[0] / wall_err[1]), 3.0, 0.02);
}

// Physics: at a no-slip wall the velocity is the wall's (a moving lid here), not mirrored.
// With u_0, u_1 the samples at h/2 and 3h/2, the odd ghost 2 u_wall - u_0 half a cell beyond
// the wall makes the central difference at the wall row (u_1 + u_0 - 2 u_wall) / 2h =
// u' + 5h/8 u'' (derivatives at the wall) against u'(h/2) = u' + h/2 u'': an error h/8 u'',
// first order for a curved profile. The one-sided second-order stencil
// kept at no-slip sides is exact for Couette + Poiseuille (u quadratic) and second order
// (-h^2/3 u''') for a curved one: measured here, with the odd ghost's first order beside it.
TEST(WallGradients, NoSlipWallKeepsTheOneSidedStencil) {
  const double U = 1.0, G = 4.0;  // lid speed at y = 1, Poiseuille amplitude
  auto wall_row_errors = [&](int ny, const std::function<double(double)>& u, const std::function<double(double)>& du,
                             double u_wall_low) {
    SampleGrid g = case_grid(2, {1.0, 1.0, 1.0}, {ny, ny, 1}, {P, P, N, N, P, P});
    std::vector<double> v(3 * g.size(), 0.0);
    std::vector<std::uint8_t> valid(g.size(), 1);
    for (std::size_t p = 0; p < g.size(); ++p) v[3 * p] = u(g.point(p)[1]);
    auto grad = velocity_gradient(g, v, valid);
    const double h = g.h, y1 = 0.5 * h;
    const double kept = grad[9 * g.index(0, 0, 0) + 1] - du(y1);
    const double odd_ghost = (u(y1 + h) - (2 * u_wall_low - u(y1))) / (2 * h) - du(y1);
    return std::pair{kept, odd_ghost};
  };
  // Couette (lid U at y = 1) + Poiseuille: exact with the kept stencil at both walls.
  auto u = [&](double y) { return U * y + G * y * (1 - y); };
  auto du = [&](double y) { return U + G * (1 - 2 * y); };
  {
    const int ny = 16;
    SampleGrid g = case_grid(2, {1.0, 1.0, 1.0}, {ny, ny, 1}, {P, P, N, N, P, P});
    std::vector<double> v(3 * g.size(), 0.0);
    std::vector<std::uint8_t> valid(g.size(), 1);
    for (std::size_t p = 0; p < g.size(); ++p) v[3 * p] = u(g.point(p)[1]);
    auto w = vorticity(velocity_gradient(g, v, valid));
    for (std::size_t p = 0; p < g.size(); ++p) EXPECT_NEAR(w[3 * p + 2], -du(g.point(p)[1]), 1e-11) << p;
    auto [kept, odd] = wall_row_errors(ny, u, du, 0.0);
    EXPECT_NEAR(kept, 0.0, 1e-11);
    EXPECT_NEAR(odd, -2 * G * g.h / 8, 1e-11);  // h/8 u'', u'' = -2 G
  }
  // A curved profile u = e^y - 1 (u'' and u''' non-zero at the wall): the kept stencil's
  // wall-row error is second order and smaller than the odd ghost's first-order one.
  auto s = [](double y) { return std::exp(y) - 1; };
  auto ds = [](double y) { return std::exp(y); };
  auto [k16, o16] = wall_row_errors(16, s, ds, 0.0);
  auto [k32, o32] = wall_row_errors(32, s, ds, 0.0);
  EXPECT_NEAR(std::log2(k16 / k32), 2.0, 0.1);
  EXPECT_NEAR(std::log2(o16 / o32), 1.0, 0.1);
  EXPECT_LT(std::abs(k16), 0.2 * std::abs(o16));
}

// A window's cut edge is interior flow, not a wall: a shear u(y) differentiated inside a
// window that ends mid-channel must not be mirrored there (an even ghost at the cut halves
// du/dy there: error ~1.5 against the one-sided stencil's ~0.04), while a side the window
// reaches keeps its free-slip ghost.
TEST(WallGradients, AWindowKeepsOnlyTheWallsItReaches) {
  const SampleGrid g = case_grid(2, {1, 1, 1}, {16, 16, 1}, {P, P, F, F, P, P});
  const GridWindow w = grid_window(g, {0.0, 1.0, 0.0, 0.5});
  EXPECT_EQ(w.grid.side[2], SideType::free_slip);  // y_min reached
  EXPECT_EQ(w.grid.side[3], SideType::outflow);    // y = 0.5: a cut
  // u = cos(pi y): even about y = 0 (its free-slip mirror), du/dy = -pi sin(pi y).
  std::vector<double> v(3 * w.grid.size(), 0.0);
  std::vector<std::uint8_t> valid(w.grid.size(), 1);
  for (int j = 0; j < w.grid.n[1]; ++j)
    for (int i = 0; i < w.grid.n[0]; ++i) v[3 * w.grid.index(i, j, 0)] = std::cos(pi * w.grid.point(w.grid.index(i, j, 0))[1]);
  const auto grad = velocity_gradient(w.grid, v, valid);
  for (int j : {0, w.grid.n[1] - 1}) {
    const double y = w.grid.point(w.grid.index(0, j, 0))[1];
    EXPECT_NEAR(grad[9 * w.grid.index(3, j, 0) + 1], -pi * std::sin(pi * y), 0.1) << "row " << j;
  }
}
