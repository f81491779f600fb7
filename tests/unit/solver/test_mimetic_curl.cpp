// The mimetic curls of the MAC grid (solver/mimetic_curl.md).
#include <gtest/gtest.h>

#include <cmath>

#include "solver/mimetic_curl.hpp"

namespace mpapic {
namespace {

template <int Dim>
GridShape<Dim> box(const Index<Dim>& n, bool periodic) {
  GridShape<Dim> g;
  g.n = n;
  g.h = 0.1;
  g.origin.fill(-0.3);
  g.periodic.fill(periodic);
  return g;
}

template <class Fields>
void randomise(Fields& fields, UniformStream& rng) {
  for (auto& f : fields)
    for (double& x : f.data) x = rng.next() - 0.5;
}

template <int Dim>
double dot(const GridShape<Dim>& g, const std::array<StaggeredField<Dim>, Dim>& a,
           const std::array<StaggeredField<Dim>, Dim>& b) {
  double s = 0;
  for (int c = 0; c < Dim; ++c)
    for (std::size_t l = 0; l < a[c].size(); ++l) s += a[c].data[l] * b[c].data[l];
  return s * std::pow(g.h, Dim);
}
template <int Dim>
double dot(const GridShape<Dim>& g, const Microrotation<Dim>& a, const Microrotation<Dim>& b) {
  double s = 0;
  for (std::size_t c = 0; c < a.size(); ++c)
    for (std::size_t l = 0; l < a[c].size(); ++l) s += a[c].data[l] * b[c].data[l];
  return s * std::pow(g.h, Dim);
}

// div(curl w) = 0 to round-off for any w, periodic or walled (the micropolar force adds no
// divergence); fails for a curl w whose differences do not telescope.
template <int Dim>
void check_div_curl(bool periodic) {
  Index<Dim> n;
  for (int a = 0; a < Dim; ++a) n[a] = 7 + 2 * a;
  const auto g = box<Dim>(n, periodic);
  UniformStream rng(5);
  auto w = make_microrotation<Dim>(g);
  randomise(w, rng);
  auto cw = make_face_velocity<Dim>(g);
  curl_of_microrotation<Dim>(g, w, cw);
  double worst = 0, scale = 0;
  for (const auto& f : cw)
    for (double x : f.data) scale = std::max(scale, std::abs(x));
  for (std::size_t l = 0; l < g.cell_count(); ++l)
    worst = std::max(worst, std::abs(cell_divergence<Dim>(g, cw, GridShape<Dim>::unlinear(g.n, l))));
  EXPECT_GT(scale, 1.0);
  EXPECT_LT(worst * g.h, 1e-14 * scale);
}
TEST(MimeticCurl, DivCurlZeroPeriodic2D) { check_div_curl<2>(true); }
TEST(MimeticCurl, DivCurlZeroWalls2D) { check_div_curl<2>(false); }
TEST(MimeticCurl, DivCurlZeroPeriodic3D) { check_div_curl<3>(true); }
TEST(MimeticCurl, DivCurlZeroWalls3D) { check_div_curl<3>(false); }

// <curl v, w> = <v, curl w> with the grid inner products (sums times h^Dim), periodic:
// the exchange then moves energy between v and w without creating it.
template <int Dim>
void check_adjoint() {
  Index<Dim> n;
  for (int a = 0; a < Dim; ++a) n[a] = 6 + a;
  const auto g = box<Dim>(n, true);
  UniformStream rng(9);
  auto v = make_face_velocity<Dim>(g);
  auto w = make_microrotation<Dim>(g);
  randomise(v, rng);
  randomise(w, rng);
  auto cv = make_microrotation<Dim>(g);
  auto cw = make_face_velocity<Dim>(g);
  curl_of_velocity<Dim>(g, SideConditions<Dim>::periodic_box(), v, cv);
  curl_of_microrotation<Dim>(g, w, cw);
  const double lhs = dot<Dim>(g, cv, w), rhs = dot<Dim>(g, v, cw);
  EXPECT_GT(std::abs(lhs), 1e-3);
  EXPECT_NEAR(lhs, rhs, 1e-13 * std::abs(lhs) + 1e-15);
}
TEST(MimeticCurl, CurlsAreAdjoint2D) { check_adjoint<2>(); }
TEST(MimeticCurl, CurlsAreAdjoint3D) { check_adjoint<3>(); }

// Consistency and sign: the discrete curl of the Taylor-Green field
// (sin x cos y, -cos x sin y) approximates 2 sin x sin y (z) to second order. Adjointness
// and div-free alone would not see a global sign error.
TEST(MimeticCurl, CurlOfTaylorGreenIsSecondOrder) {
  double err[2];
  for (int k = 0; k < 2; ++k) {
    const int n = 32 << k;
    GridShape<2> g;
    g.n = {n, n};
    g.h = 2 * M_PI / n;
    g.periodic = {true, true};
    auto v = make_face_velocity<2>(g);
    for (int a = 0; a < 2; ++a)
      for (std::size_t l = 0; l < v[a].size(); ++l) {
        const auto x = g.position(v[a].stagger, GridShape<2>::unlinear(v[a].dims, l));
        v[a].data[l] = a == 0 ? std::sin(x[0]) * std::cos(x[1]) : -std::cos(x[0]) * std::sin(x[1]);
      }
    auto cv = make_microrotation<2>(g);
    curl_of_velocity<2>(g, SideConditions<2>::periodic_box(), v, cv);
    err[k] = 0;
    for (std::size_t l = 0; l < cv[0].size(); ++l) {
      const auto x = g.position(cv[0].stagger, GridShape<2>::unlinear(cv[0].dims, l));
      err[k] = std::max(err[k], std::abs(cv[0].data[l] - 2 * std::sin(x[0]) * std::sin(x[1])));
    }
  }
  EXPECT_LT(err[1], 2e-3);
  EXPECT_GT(std::log2(err[0] / err[1]), 1.9);
}

// Every sample of both curls is its stencil, the differences of the neighbouring samples with
// the side's ghost (no-slip 2 u_wall - u, inflow -u, slip u) or the periodic wrap where a
// neighbour lies beyond the array (curl_*_at, sample by sample). The curls' row loops take a
// faster path away from the sides; a wrong stride, offset or range there fails this.
template <int Dim>
void check_stencils(const std::array<bool, Dim>& periodic, const std::array<SideType, 2 * Dim>& types) {
  Index<Dim> n;
  for (int a = 0; a < Dim; ++a) n[a] = 6 + 3 * a;
  auto g = box<Dim>(n, false);
  g.periodic = periodic;
  SideConditions<Dim> sides;
  sides.type = types;
  for (int s = 0; s < 2 * Dim; ++s) {
    if (periodic[s / 2]) sides.type[s] = SideType::periodic;
    sides.wall_velocity[s] = {0.25 * s, -0.5, 0.75};
  }
  UniformStream rng(11);
  auto v = make_face_velocity<Dim>(g);
  auto w = make_microrotation<Dim>(g);
  randomise(v, rng);
  randomise(w, rng);
  auto cv = make_microrotation<Dim>(g);
  auto cw = make_face_velocity<Dim>(g);
  curl_of_velocity<Dim>(g, sides, v, cv);
  curl_of_microrotation<Dim>(g, w, cw);
  int checked = 0;
  for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r)
    for (std::size_t l = 0; l < cv[r].size(); ++l, ++checked)
      ASSERT_EQ(cv[r].data[l], curl_of_velocity_at<Dim>(g, sides, v, r, GridShape<Dim>::unlinear(cv[r].dims, l)))
          << "curl v component " << r << " sample " << l;
  for (int a = 0; a < Dim; ++a)
    for (std::size_t l = 0; l < cw[a].size(); ++l, ++checked)
      ASSERT_EQ(cw[a].data[l], curl_of_microrotation_at<Dim>(g, w, a, GridShape<Dim>::unlinear(cw[a].dims, l)))
          << "curl w component " << a << " sample " << l;
  EXPECT_GT(checked, 100);
}
TEST(MimeticCurl, EverySampleIsItsStencil2D) {
  using S = SideType;
  check_stencils<2>({true, false}, {S::periodic, S::periodic, S::no_slip, S::no_slip});
  check_stencils<2>({false, false}, {S::inflow, S::outflow, S::no_slip, S::free_slip});
  check_stencils<2>({true, true}, {S::periodic, S::periodic, S::periodic, S::periodic});
}
TEST(MimeticCurl, EverySampleIsItsStencil3D) {
  using S = SideType;
  check_stencils<3>({false, true, false}, {S::no_slip, S::no_slip, S::periodic, S::periodic, S::inflow, S::free_slip});
  check_stencils<3>({true, true, true}, {S::periodic, S::periodic, S::periodic, S::periodic, S::periodic, S::periodic});
  check_stencils<3>({false, false, true}, {S::inflow, S::outflow, S::no_slip, S::no_slip, S::periodic, S::periodic});
}

// 3D sign check: the curl of the ABC field is the field itself (Beltrami), on x-edges.
TEST(MimeticCurl, CurlOfAbcIsItself3D) {
  const int n = 32;
  GridShape<3> g;
  g.n = {n, n, n};
  g.h = 2 * M_PI / n;
  g.periodic = {true, true, true};
  auto abc = [](const std::array<double, 3>& x) {
    return std::array<double, 3>{std::sin(x[2]) + std::cos(x[1]), std::sin(x[0]) + std::cos(x[2]),
                                 std::sin(x[1]) + std::cos(x[0])};
  };
  auto v = make_face_velocity<3>(g);
  for (int a = 0; a < 3; ++a)
    for (std::size_t l = 0; l < v[a].size(); ++l)
      v[a].data[l] = abc(g.position(v[a].stagger, GridShape<3>::unlinear(v[a].dims, l)))[a];
  auto cv = make_microrotation<3>(g);
  curl_of_velocity<3>(g, SideConditions<3>::periodic_box(), v, cv);
  double err = 0;
  for (int r = 0; r < 3; ++r)
    for (std::size_t l = 0; l < cv[r].size(); ++l)
      err = std::max(err, std::abs(cv[r].data[l] - abc(g.position(cv[r].stagger, GridShape<3>::unlinear(cv[r].dims, l)))[r]));
  EXPECT_LT(err, 5e-3);
}

}  // namespace
}  // namespace mpapic
