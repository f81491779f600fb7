// Pressure projection (MAC grid, face fractions, MGPCG): discrete incompressibility,
// exactness on known fields, second-order convergence, multigrid properties.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include "solver/pressure_projection.hpp"

namespace {

using namespace mpapic;

template <int Dim>
using FaceFields = std::array<StaggeredField<Dim>, Dim>;

enum class Walls { periodic, closed, outflow_x_max };

template <int Dim>
ProjectionSetup<Dim> box_setup(int n, Walls walls, PressurePreconditioner pc = PressurePreconditioner::multigrid) {
  ProjectionSetup<Dim> s;
  s.grid.n.fill(n);
  s.grid.h = 1.0 / n;
  s.grid.periodic.fill(walls == Walls::periodic);
  s.preconditioner = pc;
  for (int a = 0; a < Dim; ++a) {
    s.face_fraction[a] = StaggeredField<Dim>(s.grid, GridShape<Dim>::face_staggering(a), 1.0);
    if (walls == Walls::periodic) continue;
    for (std::size_t f = 0; f < s.face_fraction[a].size(); ++f) {
      const auto i = GridShape<Dim>::unlinear(s.face_fraction[a].dims, f);
      const bool outflow = walls == Walls::outflow_x_max && a == 0 && i[a] == n;
      if ((i[a] == 0 || i[a] == n) && !outflow) s.face_fraction[a].data[f] = 0;
    }
  }
  if (walls == Walls::outflow_x_max) s.dirichlet[0][1] = true;
  return s;
}

template <int Dim>
FaceFields<Dim> zero_faces(const GridShape<Dim>& g) {
  FaceFields<Dim> u;
  for (int a = 0; a < Dim; ++a) u[a] = StaggeredField<Dim>(g, GridShape<Dim>::face_staggering(a));
  return u;
}

template <int Dim>
FaceFields<Dim> random_faces(const GridShape<Dim>& g, unsigned seed) {
  FaceFields<Dim> u = zero_faces(g);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (auto& c : u)
    for (double& v : c.data) v = uniform(rng);
  return u;
}

template <class Faces>
double max_speed(const Faces& u) {
  double m = 0;
  for (const auto& c : u)
    for (double v : c.data) m = std::max(m, std::abs(v));
  return m;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Incompressibility: after projection the discrete divergence is at the level of the
// solver tolerance (the L2 relative residual), measured as max|div| h / max|v|.
template <int Dim>
void expect_divergence_free(ProjectionSetup<Dim> s, double tol) {
  PressureProjection<Dim> p(s);
  FaceFields<Dim> u = random_faces(s.grid, 7);
  const FaceFields<Dim> solid = zero_faces(s.grid);
  const ProjectionStats st = p.project(u, solid, tol, 200);
  EXPECT_TRUE(st.converged);
  EXPECT_LE(st.relative_residual, tol);
  EXPECT_GT(st.max_divergence_before * s.grid.h / max_speed(u), 0.1);  // the field was far from solenoidal
  const double rel = max_abs(p.divergence(u, solid).data) * s.grid.h / max_speed(u);
  EXPECT_LE(rel, 10 * tol) << "iterations " << st.iterations;
  EXPECT_NEAR(st.max_divergence_after * s.grid.h / max_speed(u), rel, 1e-14);
  EXPECT_LT(st.incompatible_divergence, 1e-9 * st.max_divergence_before);
}

TEST(PressureProjection, DivergenceFree2dPeriodic) { expect_divergence_free(box_setup<2>(64, Walls::periodic), 1e-9); }
TEST(PressureProjection, DivergenceFree2dWalls) { expect_divergence_free(box_setup<2>(64, Walls::closed), 1e-9); }
TEST(PressureProjection, DivergenceFree2dOutflow) { expect_divergence_free(box_setup<2>(64, Walls::outflow_x_max), 1e-9); }
TEST(PressureProjection, DivergenceFree3dPeriodic) { expect_divergence_free(box_setup<3>(16, Walls::periodic), 1e-9); }
TEST(PressureProjection, DivergenceFree3dWalls) { expect_divergence_free(box_setup<3>(16, Walls::closed), 1e-9); }
TEST(PressureProjection, DivergenceFree3dOutflow) { expect_divergence_free(box_setup<3>(16, Walls::outflow_x_max), 1e-9); }
TEST(PressureProjection, DivergenceFreeOddSizes) {
  expect_divergence_free(box_setup<2>(37, Walls::periodic), 1e-9);
  expect_divergence_free(box_setup<2>(45, Walls::closed), 1e-9);
}

}  // namespace

namespace {

// Open fraction of MAC faces around a disc (centre cx, cy, radius r): exact length of each
// face segment outside the disc, divided by h. Walls (non-periodic boundary faces) closed.
ProjectionSetup<2> disc_setup(int n, bool periodic, double cx, double cy, double r) {
  ProjectionSetup<2> s = box_setup<2>(n, periodic ? Walls::periodic : Walls::closed);
  const double h = s.grid.h;
  for (int a = 0; a < 2; ++a) {
    auto& frac = s.face_fraction[a];
    for (std::size_t f = 0; f < frac.size(); ++f) {
      const auto i = GridShape<2>::unlinear(frac.dims, f);
      const double across = i[a] * h - (a == 0 ? cx : cy);           // face plane offset
      const double lo = i[1 - a] * h - (a == 0 ? cy : cx), hi = lo + h;  // segment along it
      if (std::abs(across) >= r) continue;
      const double half = std::sqrt(r * r - across * across);
      const double covered = std::max(0.0, std::min(hi, half) - std::max(lo, -half));
      frac.data[f] = std::clamp(frac.data[f] * (1.0 - covered / h), 0.0, 1.0);
    }
  }
  return s;
}

// Rigid rotation about (cx, cy) with rate omega, sampled at the faces.
FaceFields<2> rotation_faces(const GridShape<2>& g, double cx, double cy, double omega) {
  FaceFields<2> u = zero_faces(g);
  for (int a = 0; a < 2; ++a)
    for (std::size_t f = 0; f < u[a].size(); ++f) {
      const auto x = g.position(GridShape<2>::face_staggering(a), GridShape<2>::unlinear(u[a].dims, f));
      u[a].data[f] = a == 0 ? -omega * (x[1] - cy) : omega * (x[0] - cx);
    }
  return u;
}

// Incompressibility with a solid given by fractional faces, static and rotating: the
// mixed flux frac u + (1 - frac) u_solid must be divergence-free afterwards, and a rigid
// rotation injects no volume (compatibility).
TEST(PressureProjection, DivergenceFreeAroundRotatingDisc) {
  for (bool periodic : {false, true}) {
    for (double omega : {0.0, 3.0}) {
      const ProjectionSetup<2> s = disc_setup(64, periodic, 0.43, 0.51, 0.2);
      PressureProjection<2> p(s);
      FaceFields<2> u = random_faces(s.grid, 11);
      FaceFields<2> solid = rotation_faces(s.grid, 0.43, 0.51, omega);
      for (int a = 0; a < 2; ++a)  // walls at rest
        for (std::size_t f = 0; f < u[a].size(); ++f) {
          const auto i = GridShape<2>::unlinear(u[a].dims, f);
          if (!periodic && (i[a] == 0 || i[a] == 64)) solid[a].data[f] = 0;
        }
      const double tol = 1e-9;
      const ProjectionStats st = p.project(u, solid, tol, 300);
      EXPECT_TRUE(st.converged) << "periodic " << periodic << " omega " << omega;
      EXPECT_LT(st.incompatible_divergence, 1e-10 * st.max_divergence_before);
      const double rel = max_abs(p.divergence(u, solid).data) * s.grid.h / max_speed(u);
      EXPECT_LE(rel, 10 * tol) << "periodic " << periodic << " omega " << omega << " iterations " << st.iterations;
    }
  }
}

// A discretely solenoidal field (curl of a node stream function, psi = 0 on walls) is a
// fixed point of the projection: unchanged to round-off.
TEST(PressureProjection, SolenoidalFieldUnchanged) {
  for (Walls walls : {Walls::periodic, Walls::closed}) {
    const ProjectionSetup<2> s = box_setup<2>(48, walls);
    const GridShape<2>& g = s.grid;
    StaggeredField<2> psi(g, GridShape<2>::node_staggering());
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> uniform(-1, 1);
    for (std::size_t l = 0; l < psi.size(); ++l) {
      const auto i = GridShape<2>::unlinear(psi.dims, l);
      const bool boundary = walls == Walls::closed && (i[0] == 0 || i[1] == 0 || i[0] == 48 || i[1] == 48);
      psi.data[l] = boundary ? 0.0 : uniform(rng);
    }
    auto node = [&](Index<2> i) {
      for (int a = 0; a < 2; ++a) if (g.periodic[a]) i[a] %= g.n[a];
      return psi(i);
    };
    FaceFields<2> u = zero_faces(g);
    for (int a = 0; a < 2; ++a)
      for (std::size_t f = 0; f < u[a].size(); ++f) {
        const auto i = GridShape<2>::unlinear(u[a].dims, f);
        Index<2> j = i;
        j[1 - a] += 1;  // u_x = d psi / dy, u_y = -d psi / dx
        u[a].data[f] = (a == 0 ? 1.0 : -1.0) * (node(j) - node(i)) / g.h;
      }
    const FaceFields<2> before = u;
    PressureProjection<2> p(s);
    p.project(u, zero_faces(g), 1e-10, 100);
    double change = 0;
    for (int a = 0; a < 2; ++a)
      for (std::size_t f = 0; f < u[a].size(); ++f) change = std::max(change, std::abs(u[a].data[f] - before[a].data[f]));
    EXPECT_LT(change, 1e-11 * max_speed(before));
  }
}

// A discrete gradient field is removed entirely, and phi recovers the potential.
template <int Dim>
void expect_gradient_removed(Walls walls, int n) {
  const ProjectionSetup<Dim> s = box_setup<Dim>(n, walls);
  const GridShape<Dim>& g = s.grid;
  StaggeredField<Dim> q(g, GridShape<Dim>::cell_staggering());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (double& v : q.data) v = uniform(rng);
  FaceFields<Dim> u = zero_faces(g);
  for (int a = 0; a < Dim; ++a)
    for (std::size_t f = 0; f < u[a].size(); ++f) {
      const auto i = GridShape<Dim>::unlinear(u[a].dims, f);
      if (s.face_fraction[a].data[f] == 0) continue;
      Index<Dim> lo = i, hi = i;
      lo[a] -= 1;
      if (lo[a] < 0) lo[a] += g.n[a];
      const double q_hi = hi[a] < g.n[a] ? q(hi) : 0.0;  // outflow ghost q = 0
      u[a].data[f] = (q_hi - q(lo)) / g.h;
    }
  const double speed = max_speed(u);
  PressureProjection<Dim> p(s);
  const ProjectionStats st = p.project(u, zero_faces(g), 1e-11, 200);
  EXPECT_TRUE(st.converged);
  EXPECT_LT(max_speed(u), 1e-8 * speed);
  // phi = q up to the constant of the null space (none with an outflow side).
  double mean = 0;
  for (std::size_t c = 0; c < q.size(); ++c) mean += q.data[c] - p.phi().data[c];
  mean = walls == Walls::outflow_x_max ? 0.0 : mean / q.size();
  for (std::size_t c = 0; c < q.size(); ++c) ASSERT_NEAR(p.phi().data[c], q.data[c] - mean, 1e-8);
}

TEST(PressureProjection, GradientRemoved) {
  expect_gradient_removed<2>(Walls::periodic, 40);
  expect_gradient_removed<2>(Walls::closed, 40);
  expect_gradient_removed<2>(Walls::outflow_x_max, 40);
  expect_gradient_removed<3>(Walls::closed, 12);
  expect_gradient_removed<3>(Walls::outflow_x_max, 12);
}

// Second-order convergence to an analytic Poisson solution: u = grad(cos x cos y) sampled
// at the faces of a periodic [0, 2 pi]^2; the recovered phi must approach cos x cos y at the
// cell centres with order 2.
TEST(PressureProjection, SecondOrderPoissonSolution) {
  std::vector<double> errors;
  for (int n : {16, 32, 64, 128}) {
    ProjectionSetup<2> s = box_setup<2>(n, Walls::periodic);
    s.grid.h = 2 * std::numbers::pi / n;
    FaceFields<2> u = zero_faces(s.grid);
    for (int a = 0; a < 2; ++a)
      for (std::size_t f = 0; f < u[a].size(); ++f) {
        const auto x = s.grid.position(GridShape<2>::face_staggering(a), GridShape<2>::unlinear(u[a].dims, f));
        u[a].data[f] = a == 0 ? -std::sin(x[0]) * std::cos(x[1]) : -std::cos(x[0]) * std::sin(x[1]);
      }
    PressureProjection<2> p(s);
    EXPECT_TRUE(p.project(u, zero_faces(s.grid), 1e-12, 200).converged);
    double err = 0;
    for (std::size_t c = 0; c < p.phi().size(); ++c) {
      const auto x = s.grid.position(GridShape<2>::cell_staggering(), GridShape<2>::unlinear(p.phi().dims, c));
      err = std::max(err, std::abs(p.phi().data[c] - std::cos(x[0]) * std::cos(x[1])));
    }
    errors.push_back(err);
  }
  for (std::size_t k = 1; k < errors.size(); ++k) {
    const double order = std::log2(errors[k - 1] / errors[k]);
    std::printf("Poisson cos x cos y: error %.3e, order %.3f\n", errors[k], order);
    EXPECT_GT(order, 1.9);
    EXPECT_LT(order, 2.2);
  }
  EXPECT_LT(errors.back(), 1e-3);
}

// Projection is a projection: applying it twice changes nothing beyond the tolerance, and
// on closed faces the result is exactly u_solid (the rest of u there is never read).
TEST(PressureProjection, IdempotentAndClosedFacesTakeSolidVelocity) {
  const ProjectionSetup<2> s = disc_setup(50, false, 0.5, 0.45, 0.17);
  PressureProjection<2> p(s);
  FaceFields<2> u = random_faces(s.grid, 21);
  // A rotating disc and walls at rest: no net inflow, so the problem is compatible.
  FaceFields<2> compatible_solid = rotation_faces(s.grid, 0.5, 0.45, -2.0);
  for (int a = 0; a < 2; ++a)
    for (std::size_t f = 0; f < u[a].size(); ++f) {
      const auto i = GridShape<2>::unlinear(u[a].dims, f);
      if (i[a] == 0 || i[a] == 50) compatible_solid[a].data[f] = 0;
    }
  p.project(u, compatible_solid, 1e-12, 300);
  for (int a = 0; a < 2; ++a)
    for (std::size_t f = 0; f < u[a].size(); ++f)
      if (s.face_fraction[a].data[f] < PressureProjection<2>::min_open_fraction) {
        ASSERT_EQ(u[a].data[f], compatible_solid[a].data[f]);
      }
  const FaceFields<2> once = u;
  const ProjectionStats second = p.project(u, compatible_solid, 1e-12, 300);
  double change = 0;
  for (int a = 0; a < 2; ++a)
    for (std::size_t f = 0; f < u[a].size(); ++f) change = std::max(change, std::abs(u[a].data[f] - once[a].data[f]));
  EXPECT_LT(change, 1e-8 * max_speed(once));
  EXPECT_TRUE(second.converged);
}

// The V-cycle must be a symmetric operator, or CG loses its guarantees: <M a, b> = <a, M b>.
template <int Dim>
void expect_symmetric_preconditioner(const ProjectionSetup<Dim>& s) {
  PressureProjection<Dim> p(s);
  const std::size_t n = s.grid.cell_count();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::vector<double> a(n), b(n), ma, mb;
  for (std::size_t c = 0; c < n; ++c) { a[c] = uniform(rng); b[c] = uniform(rng); }
  p.apply_preconditioner(a, ma);
  p.apply_preconditioner(b, mb);
  double mab = 0, amb = 0, scale = 0;
  for (std::size_t c = 0; c < n; ++c) {
    mab += ma[c] * b[c];
    amb += a[c] * mb[c];
    scale += std::abs(ma[c] * b[c]);
  }
  EXPECT_NEAR(mab, amb, 1e-12 * scale);
  EXPECT_GT(std::inner_product(a.begin(), a.end(), ma.begin(), 0.0), 0.0);  // positive
}

TEST(PressureProjection, PreconditionerIsSymmetric) {
  expect_symmetric_preconditioner(box_setup<2>(64, Walls::closed));
  expect_symmetric_preconditioner(box_setup<2>(37, Walls::periodic));  // odd periodic: Jacobi levels
  expect_symmetric_preconditioner(box_setup<2>(45, Walls::outflow_x_max));
  expect_symmetric_preconditioner(disc_setup(60, false, 0.5, 0.5, 0.23));
  expect_symmetric_preconditioner(box_setup<3>(20, Walls::outflow_x_max));
}

// MGPCG: iterations nearly independent of resolution (the point of multigrid), and far
// fewer than Jacobi-PCG's, whose count grows like n.
TEST(PressureProjection, MultigridIterationsFlatWithResolution) {
  std::vector<int> counts;
  for (int n : {64, 128, 256, 512}) {
    const ProjectionSetup<2> s = box_setup<2>(n, Walls::closed);
    PressureProjection<2> p(s);
    FaceFields<2> u = random_faces(s.grid, 13);
    const ProjectionStats st = p.project(u, zero_faces(s.grid), 1e-8, 200);
    EXPECT_TRUE(st.converged);
    std::printf("MGPCG all-walls %d^2: %d iterations (%d levels)\n", n, st.iterations, p.multigrid_levels());
    counts.push_back(st.iterations);
  }
  EXPECT_LE(*std::max_element(counts.begin(), counts.end()) - *std::min_element(counts.begin(), counts.end()), 4);
  const ProjectionSetup<2> s = box_setup<2>(512, Walls::closed, PressurePreconditioner::jacobi);
  PressureProjection<2> jacobi(s);
  FaceFields<2> u = random_faces(s.grid, 13);
  const int cap = 10 * counts.back();
  const ProjectionStats st = jacobi.project(u, zero_faces(s.grid), 1e-8, cap);
  std::printf("Jacobi-PCG 512^2: not converged after %d iterations (residual %.2e)\n", st.iterations, st.relative_residual);
  EXPECT_FALSE(st.converged);  // needs more than 10x the multigrid count
}

}  // namespace

namespace {

// The Schaefer-Turek channel layout: parabolic inflow through closed x_min faces (u_solid),
// no-slip walls, outflow (p = 0) at x_max, a cylinder by fractional faces; odd cell counts.
// Incompressibility must hold, and the multigrid must stay effective on these odd,
// elongated grids (iterations nearly flat over two resolutions).
TEST(PressureProjection, ChannelWithInflowCylinderAndOutflow) {
  std::vector<int> iterations;
  for (int ny : {41, 82}) {
    const double height = 0.41, h = height / ny;
    ProjectionSetup<2> s;
    s.grid.n = {static_cast<int>(std::lround(2.2 / h)), ny};
    s.grid.h = h;
    s.dirichlet[0][1] = true;
    FaceFields<2> u = random_faces(s.grid, 17);
    FaceFields<2> solid = zero_faces(s.grid);
    const double cx = 0.2, cy = 0.2, r = 0.05;
    for (int a = 0; a < 2; ++a) {
      s.face_fraction[a] = StaggeredField<2>(s.grid, GridShape<2>::face_staggering(a), 1.0);
      auto& frac = s.face_fraction[a];
      for (std::size_t f = 0; f < frac.size(); ++f) {
        const auto i = GridShape<2>::unlinear(frac.dims, f);
        const auto x = s.grid.position(GridShape<2>::face_staggering(a), i);
        if (a == 1 && (i[1] == 0 || i[1] == ny)) frac.data[f] = 0;  // walls
        if (a == 0 && i[0] == 0) {                                   // inflow
          frac.data[f] = 0;
          solid[0].data[f] = 6 * x[1] * (height - x[1]) / (height * height);
        }
        const double across = i[a] * h - (a == 0 ? cx : cy);
        const double lo = i[1 - a] * h - (a == 0 ? cy : cx), hi = lo + h;
        if (std::abs(across) < r) {
          const double half = std::sqrt(r * r - across * across);
          frac.data[f] *= 1 - std::max(0.0, std::min(hi, half) - std::max(lo, -half)) / h;
        }
      }
    }
    PressureProjection<2> p(s);
    const double tol = 1e-9;
    const ProjectionStats st = p.project(u, solid, tol, 200);
    EXPECT_TRUE(st.converged);
    EXPECT_EQ(st.incompatible_divergence, 0.0);  // the outflow pins the pressure
    EXPECT_LE(max_abs(p.divergence(u, solid).data) * h / max_speed(u), 10 * tol);
    // The inflow profile is imposed exactly.
    for (int j = 0; j < ny; ++j) ASSERT_EQ(u[0]({0, j}), solid[0]({0, j}));
    std::printf("channel %dx%d: %d iterations (%d levels)\n", s.grid.n[0], ny, st.iterations, p.multigrid_levels());
    iterations.push_back(st.iterations);
  }
  EXPECT_LE(iterations[1], iterations[0] + 3);
  EXPECT_LE(iterations[1], 20);
}

}  // namespace
