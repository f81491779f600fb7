// Pressure projection (MAC grid, face fractions, MGPCG): discrete incompressibility,
// exactness on known fields, second-order convergence, multigrid properties.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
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
