#pragma once
// Backward Euler viscosity, one face component at a time: (I - dt nu lap) v* = v.
// Links to prescribed faces are Dirichlet; a tangential component beyond a wall uses the
// ghost at half a cell (no-slip and inflow: value 0 or the lid's; slip and outflow:
// zero gradient). Next to a solid the link length is the fraction theta h of the way to
// the surface (from the signed distances), which keeps the operator SPD and the wall
// shear second order. The momentum these links exchange is the viscous force on the solid.

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/conjugate_gradient.hpp"
#include "solver/grid_constraints.hpp"

namespace mpapic {

template <int Dim>
class ImplicitViscosity {
 public:
  ImplicitViscosity(const GridShape<Dim>& g, const GridConstraints<Dim>& k) : g_(g), ih2_(1.0 / (g.h * g.h)) {
    const double ih2 = ih2_;
    for (int a = 0; a < Dim; ++a) {
      auto& op = ops_[a];
      const auto& f = k.face_value[a];
      std::vector<long> number(f.size(), -1);
      for (std::size_t l = 0; l < f.size(); ++l)
        if (!k.face_fixed[a][l]) {
          number[l] = static_cast<long>(op.face.size());
          op.face.push_back(l);
        }
      op.diag.assign(op.face.size(), 0.0);
      op.absent.assign(op.face.size(), 0);
      for (std::size_t e = 0; e < op.face.size(); ++e) {
        const std::size_t links = op.neighbour.size();
        const Index<Dim> c = GridShape<Dim>::unlinear(f.dims, op.face[e]);
        for (int b = 0; b < Dim; ++b)
          for (int d = -1; d <= 1; d += 2) {
            Index<Dim> nb = c;
            nb[b] += d;
            if (g.periodic[b]) {
              nb[b] = (nb[b] + g.n[b]) % g.n[b];
            } else if (nb[b] < 0 || nb[b] >= f.dims[b]) {
              if (b == a) continue;  // beyond a free normal face (outflow): zero gradient
              const int side = 2 * b + (d > 0 ? 1 : 0);
              const SideType t = k.sides.type[side];
              if (t == SideType::no_slip || t == SideType::inflow) {
                const double value = t == SideType::no_slip ? k.sides.wall_velocity[side][a] : 0.0;
                op.dirichlet.push_back({e, 2 * ih2, value, -1});
                op.diag[e] += 2 * ih2;
              }
              continue;
            }
            const std::size_t ln = GridShape<Dim>::linear(f.dims, nb);
            if (number[ln] >= 0) {
              op.neighbour.push_back(static_cast<int>(number[ln]));
              op.diag[e] += ih2;
              continue;
            }
            double theta = 1.0;
            const int solid = k.face_solid[a][ln];
            if (solid >= 0) {
              const double df = k.face_distance[a].data[op.face[e]], dn = k.face_distance[a].data[ln];
              if (df > 0 && dn <= 0) theta = std::clamp(df / (df - dn), 0.05, 1.0);
            }
            op.dirichlet.push_back({e, ih2 / theta, k.face_value[a].data[ln], solid});
            op.diag[e] += ih2 / theta;
          }
        // Every row has 2 Dim links: the absent ones point at the face itself and are
        // cancelled through the diagonal (stencil_diagonal), so the product has no branch.
        op.absent[e] = static_cast<int>(links + 2 * Dim - op.neighbour.size());
        op.neighbour.resize(links + 2 * Dim, static_cast<int>(e));
      }
    }
  }

  struct Result {
    int iterations = 0;
    std::vector<Vec3d> impulse_on_solids;  // momentum given to each obstacle over the step
  };

  // v <- (I - s lap)^-1 v on free faces, s = nu dt. The matrix is a_e x_e - s/h^2 sum x_nb
  // with a_e = 1 + s diag_e, built once per solve (no division in the matrix loop); the
  // vectors live across solves. Jacobi-preconditioned CG.
  Result solve(double s, double tolerance, FaceVelocity<Dim>& v, std::size_t obstacles) const {
    Result res;
    res.impulse_on_solids.assign(obstacles, Vec3d{0, 0, 0});
    const double hd = std::pow(g_.h, Dim);
    const double off = s * ih2_;
    for (int a = 0; a < Dim; ++a) {
      const auto& op = ops_[a];
      Work& w = work_[a];
      const std::size_t n = op.face.size();
      const long nn = static_cast<long>(n);
      w.b.resize(n);
      w.x.resize(n);
      w.stencil_diagonal.resize(n);
      w.inv_a.resize(n);
      const double* va = v[a].data.data();
#pragma omp parallel for schedule(static) if (nn > cg_vector::parallel_threshold)
      for (long e = 0; e < nn; ++e) {
        w.b[e] = w.x[e] = va[op.face[e]];
        const double a_e = 1 + s * op.diag[e];
        w.stencil_diagonal[e] = a_e + off * op.absent[e];
        w.inv_a[e] = 1 / a_e;
      }
      for (const auto& dl : op.dirichlet) w.b[dl.row] += s * dl.coef * dl.value;
      const double* diag = w.stencil_diagonal.data();
      const int* nb = op.neighbour.data();
      auto apply = [&](const std::vector<double>& in, std::vector<double>& out) {
        out.resize(n);
        const double* x = in.data();
        double* y = out.data();
#pragma omp parallel for schedule(static) if (nn > cg_vector::parallel_threshold)
        for (long e = 0; e < nn; ++e) {
          const int* j = nb + 2 * Dim * e;
          double sum = 0;
          for (int k = 0; k < 2 * Dim; ++k) sum += x[j[k]];
          y[e] = diag[e] * x[e] - off * sum;
        }
      };
      auto jacobi = [&](const std::vector<double>& in, std::vector<double>& out) {
        out.resize(n);
#pragma omp parallel for schedule(static) if (nn > cg_vector::parallel_threshold)
        for (long e = 0; e < nn; ++e) out[e] = in[e] * w.inv_a[e];
      };
      auto no_null_space = [](std::vector<double>&) {};
      const CgResult r = conjugate_gradient_projected(apply, jacobi, no_null_space, w.b, w.x, tolerance, 1000, w.cg);
      res.iterations = std::max(res.iterations, r.iterations);
      for (std::size_t e = 0; e < n; ++e) v[a].data[op.face[e]] = w.x[e];
      for (const auto& dl : op.dirichlet)
        if (dl.solid >= 0) res.impulse_on_solids[dl.solid][a] -= s * dl.coef * (dl.value - w.x[dl.row]) * hd;
    }
    return res;
  }

  // The same operator for a coupled solve (solver/implicit_exchange.hpp): out = -lap v on free
  // faces, 0 on prescribed ones. with_prescribed: the prescribed neighbours enter with their
  // values (the full affine operator); otherwise as 0 (its linear part).
  void negative_laplacian(const FaceVelocity<Dim>& v, bool with_prescribed, FaceVelocity<Dim>& out) const {
    const double ih2 = 1.0 / (g_.h * g_.h);
    for (int a = 0; a < Dim; ++a) {
      const auto& op = ops_[a];
      std::fill(out[a].data.begin(), out[a].data.end(), 0.0);
      for (std::size_t e = 0; e < op.face.size(); ++e) {
        double sum = (op.diag[e] + ih2 * op.absent[e]) * v[a].data[op.face[e]];
        for (int k = 0; k < 2 * Dim; ++k) sum -= v[a].data[op.face[op.neighbour[2 * Dim * e + k]]] * ih2;
        out[a].data[op.face[e]] = sum;
      }
      if (with_prescribed)
        for (const auto& dl : op.dirichlet) out[a].data[op.face[dl.row]] -= dl.coef * dl.value;
    }
  }
  // Momentum given to each solid by the viscous term with coefficient s (nu dt) acting on v.
  void add_impulse_on_solids(double s, const FaceVelocity<Dim>& v, std::vector<Vec3d>& impulse) const {
    const double hd = std::pow(g_.h, Dim);
    for (int a = 0; a < Dim; ++a)
      for (const auto& dl : ops_[a].dirichlet)
        if (dl.solid >= 0) impulse[dl.solid][a] -= s * dl.coef * (dl.value - v[a].data[ops_[a].face[dl.row]]) * hd;
  }

 private:
  struct DirichletLink {
    std::size_t row;
    double coef, value;
    int solid;
  };
  struct ComponentOperator {
    std::vector<std::size_t> face;     // free face -> linear index
    std::vector<double> diag;          // sum of link coefficients
    std::vector<int> neighbour;        // 2 Dim per row: free neighbours, then the row itself
    std::vector<int> absent;           // links of the row that point at itself
    std::vector<DirichletLink> dirichlet;
  };
  struct Work {
    // right side, solution, the product's diagonal (absent links cancelled), 1 / diagonal
    std::vector<double> b, x, stencil_diagonal, inv_a;
    CgWorkspace cg;
  };
  GridShape<Dim> g_;
  double ih2_;
  std::array<ComponentOperator, Dim> ops_;
  mutable std::array<Work, Dim> work_;  // solve() is not reentrant
};

}  // namespace mpapic
