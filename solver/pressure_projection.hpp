#pragma once
// Pressure projection on the MAC grid with solids by face fractions (Batty, Bertails &
// Bridson 2007): conjugate gradient on the cell Poisson problem, preconditioned by geometric
// multigrid (McAdams, Sifakis & Teran 2010). Derivation: pressure_projection.md.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/conjugate_gradient.hpp"
#include "solver/mac_grid.hpp"
#include "solver/poisson_multigrid.hpp"

namespace mpapic {

enum class PressurePreconditioner { multigrid, jacobi };

template <int Dim>
struct ProjectionSetup {
  GridShape<Dim> grid;  // from solver/mac_grid.hpp
  // Open fraction of each face in [0, 1] (StaggeredField with GridShape<Dim>::face_staggering(a)):
  // 1 = fluid on both sides, 0 = closed (solid, or a wall / inflow boundary face),
  // fractional = partly covered by a solid (Batty, Bertails & Bridson 2007 variational form).
  std::array<StaggeredField<Dim>, Dim> face_fraction;
  // Sides with p = 0 just outside (outflow): dirichlet[a][0] the min side of axis a, [a][1] the max side.
  std::array<std::array<bool, 2>, Dim> dirichlet{};
  // Jacobi only for comparisons: its iteration count grows like the grid size.
  PressurePreconditioner preconditioner = PressurePreconditioner::multigrid;
};

struct ProjectionStats {
  int iterations = 0;
  double relative_residual = 0;
  bool converged = false;
  double max_divergence_before = 0, max_divergence_after = 0;
  // Largest mean divergence of a fluid region with no Dirichlet side (same units as the
  // divergence): the flux through its closed faces that no pressure can remove. ~0 when the
  // solid velocities conserve volume.
  double incompatible_divergence = 0;
};

// One object per fluid domain; it keeps scratch vectors and the last phi, so calls on one
// object must not run concurrently (the loops inside are OpenMP-parallel already).
template <int Dim>
class PressureProjection {
 public:
  // Faces open by less than this count as closed: a sliver of fluid behind a nearly closed
  // face only decouples its cell (an eigenvalue ~ frac) and ruins the conditioning.
  static constexpr double min_open_fraction = 1e-3;

  explicit PressureProjection(const ProjectionSetup<Dim>& setup);  // builds the multigrid hierarchy once

  // Makes `velocity` (one face field per axis) discretely divergence-free:
  //   div_c = (1/h) sum_a [ F_a(c + e_a) - F_a(c) ],  F = frac * u + (1 - frac) * u_solid,
  // by u <- u - grad(phi) on faces with frac > 0 (phi per unit density, including dt: p = phi / dt),
  // and u <- u_solid on faces with frac == 0. `solid_velocity` holds the velocity of whatever closes
  // a face (a moving wall, an inflow profile, a rotating obstacle): it is read where frac < 1.
  // (frac < min_open_fraction counts as 0; an open boundary face that is not Dirichlet has no
  // pressure behind it and keeps its u.)
  ProjectionStats project(std::array<StaggeredField<Dim>, Dim>& velocity,
                          const std::array<StaggeredField<Dim>, Dim>& solid_velocity,
                          double relative_tolerance, int max_iterations);
  const StaggeredField<Dim>& phi() const { return phi_; }  // last solution on cells (cell staggering)
  // The next solve's warm start, restored from a checkpoint (solver/simulation_checkpoint.cpp).
  std::vector<double>& warm_start() { return phi_.data; }
  // Discrete divergence as defined above, on cells; cells with no open face get 0.
  void divergence_into(const std::array<StaggeredField<Dim>, Dim>& velocity,
                       const std::array<StaggeredField<Dim>, Dim>& solid_velocity, std::vector<double>& div) const;
  StaggeredField<Dim> divergence(const std::array<StaggeredField<Dim>, Dim>& velocity,
                                 const std::array<StaggeredField<Dim>, Dim>& solid_velocity) const {
    StaggeredField<Dim> div(grid_, GridShape<Dim>::cell_staggering());
    divergence_into(velocity, solid_velocity, div.data);
    return div;
  }

  // u <- u - grad(scale * potential) on faces with frac > 0 and u <- u_solid on closed ones:
  // the velocity update of `project`, for any cell potential (the incremental splitting's
  // predictor applies dt grad p of the previous step with it: scale dt, potential p).
  void subtract_gradient(std::array<StaggeredField<Dim>, Dim>& velocity,
                         const std::array<StaggeredField<Dim>, Dim>& solid_velocity,
                         const std::vector<double>& potential, double scale = 1.0) const;

  // The Poisson operator A and the preconditioner M^-1 on cell vectors (tests, benchmarks).
  void apply_operator(const std::vector<double>& x, std::vector<double>& out) const { level0().apply(x, out); }
  void apply_preconditioner(const std::vector<double>& r, std::vector<double>& z) const;
  // Removes the constant of every fluid region without a Dirichlet side (the null space of A).
  void remove_null_space(std::vector<double>& v) const;
  int multigrid_levels() const { return multigrid_ ? multigrid_->levels() : 1; }

 private:
  const PoissonLevel<Dim>& level0() const { return multigrid_ ? multigrid_->finest() : *level_; }
  void check_velocity(const std::array<StaggeredField<Dim>, Dim>& v, const char* what) const;
  void find_floating_regions();
  // The mean of v over each floating region, into region_mean_ (sized once: the null-space
  // removal calls this every CG iteration).
  const std::vector<double>& region_means(const std::vector<double>& v) const;
  // Face index of the face on the max side of cell i along axis a (wraps on periodic axes).
  Index<Dim> upper_face(Index<Dim> i, int a) const {
    i[a] += 1;
    if (grid_.periodic[a] && i[a] == grid_.n[a]) i[a] = 0;
    return i;
  }

  GridShape<Dim> grid_;
  std::array<StaggeredField<Dim>, Dim> fraction_;
  DirichletSides<Dim> dirichlet_{};
  PressurePreconditioner preconditioner_;
  std::unique_ptr<PoissonLevel<Dim>> level_;          // Jacobi: the single level
  std::unique_ptr<PoissonMultigrid<Dim>> multigrid_;  // multigrid: the hierarchy
  StaggeredField<Dim> phi_;
  // Scratch kept across calls: reallocating these every step costs page faults.
  mutable std::array<std::vector<double>, Dim> flux_;
  std::vector<double> b_, ax_;
  CgWorkspace cg_work_;
  std::vector<char> open_cell_;  // cells with at least one open face
  // Fluid regions that no Dirichlet side reaches: region id per cell (-1 elsewhere).
  std::vector<int> region_;
  std::vector<std::size_t> region_size_;
  mutable std::vector<double> region_mean_;
};

// ---------------------------------------------------------------------------------------

template <int Dim>
PressureProjection<Dim>::PressureProjection(const ProjectionSetup<Dim>& setup)
    : grid_(setup.grid), fraction_(setup.face_fraction), dirichlet_(setup.dirichlet),
      preconditioner_(setup.preconditioner), phi_(setup.grid, GridShape<Dim>::cell_staggering()) {
  std::array<double, Dim> h;
  for (int a = 0; a < Dim; ++a) {
    if (grid_.n[a] < 1) throw std::invalid_argument("PressureProjection: grid has no cells along axis " + std::to_string(a));
    if (grid_.periodic[a] && (dirichlet_[a][0] || dirichlet_[a][1]))
      throw std::invalid_argument("PressureProjection: axis " + std::to_string(a) +
                                  " is periodic and cannot have a Dirichlet (outflow) side");
    const auto expected = grid_.dims(GridShape<Dim>::face_staggering(a));
    if (fraction_[a].dims != expected || fraction_[a].size() != GridShape<Dim>::count(expected))
      throw std::invalid_argument("PressureProjection: face_fraction[" + std::to_string(a) +
                                  "] does not have the face dims of axis " + std::to_string(a));
    for (double& f : fraction_[a].data) {
      // Round-off in a geometric fraction is clamped; anything beyond is a caller's bug.
      if (!(f >= -1e-9 && f <= 1.0 + 1e-9))
        throw std::invalid_argument("PressureProjection: face_fraction[" + std::to_string(a) +
                                    "] has a value outside [0, 1]: " + std::to_string(f));
      f = f < min_open_fraction ? 0.0 : std::min(f, 1.0);
    }
    h[a] = grid_.h;
  }
  std::array<std::vector<double>, Dim> frac;
  for (int a = 0; a < Dim; ++a) frac[a] = fraction_[a].data;
  if (preconditioner_ == PressurePreconditioner::multigrid)
    multigrid_ = std::make_unique<PoissonMultigrid<Dim>>(
        PoissonLevel<Dim>(grid_.n, grid_.periodic, h, dirichlet_, std::move(frac)));
  else
    level_ = std::make_unique<PoissonLevel<Dim>>(grid_.n, grid_.periodic, h, dirichlet_, std::move(frac));
  open_cell_.assign(grid_.cell_count(), 0);
  for (std::size_t c = 0; c < open_cell_.size(); ++c) {
    const Index<Dim> i = GridShape<Dim>::unlinear(grid_.n, c);
    for (int a = 0; a < Dim; ++a)
      if (fraction_[a](i) > 0 || fraction_[a](upper_face(i, a)) > 0) open_cell_[c] = 1;
  }
  find_floating_regions();
}

template <int Dim>
void PressureProjection<Dim>::find_floating_regions() {
  // Flood fill over open faces; a region touching an open Dirichlet side is pinned.
  const PoissonLevel<Dim>& A = level0();
  const std::size_t cells = A.cells();
  std::vector<int> label(cells, -1);
  std::vector<std::size_t> stack;
  region_.assign(cells, -1);
  region_size_.clear();
  int regions = 0;
  for (std::size_t seed = 0; seed < cells; ++seed) {
    if (!A.active(seed) || label[seed] >= 0) continue;
    bool pinned = false;
    std::vector<std::size_t> members;
    stack.push_back(seed);
    label[seed] = regions;
    while (!stack.empty()) {
      const std::size_t c = stack.back();
      stack.pop_back();
      members.push_back(c);
      const Index<Dim> i = GridShape<Dim>::unlinear(grid_.n, c);
      for (int a = 0; a < Dim; ++a) {
        const auto& fd = fraction_[a];
        const Index<Dim> up = upper_face(i, a);
        for (int side = 0; side < 2; ++side) {
          const double f = fd(side == 0 ? i : up);
          if (f <= 0) continue;
          Index<Dim> nb = i;
          nb[a] += side == 0 ? -1 : 1;
          if (nb[a] < 0 || nb[a] >= grid_.n[a]) {
            if (!grid_.periodic[a]) {
              if (dirichlet_[a][side]) pinned = true;
              continue;
            }
            nb[a] = (nb[a] + grid_.n[a]) % grid_.n[a];
          }
          const std::size_t l = GridShape<Dim>::linear(grid_.n, nb);
          if (label[l] < 0) {
            label[l] = regions;
            stack.push_back(l);
          }
        }
      }
    }
    if (!pinned) {
      const int id = static_cast<int>(region_size_.size());
      for (std::size_t c : members) region_[c] = id;
      region_size_.push_back(members.size());
    }
    ++regions;
  }
}

// The mean of v over each floating region. One region (the common case: a periodic or
// closed box) sums in fixed blocks (cg_vector::blocked_sum: the bits do not depend on the
// thread count, and both threads read their own rows); cells outside it add 0.
template <int Dim>
const std::vector<double>& PressureProjection<Dim>::region_means(const std::vector<double>& v) const {
  std::vector<double>& mean = region_mean_;
  mean.assign(region_size_.size(), 0.0);
  if (region_size_.size() == 1) {
    const double* x = v.data();
    if (region_size_[0] == v.size()) {  // every cell
      mean[0] = cg_vector::blocked_sum(
          v.size(), [&](std::size_t c) MPAPIC_INLINE { return load_lanes(x + c); }, [&](std::size_t c) MPAPIC_INLINE { return x[c]; });
    } else {
      const int* region = region_.data();
      auto in = [&](std::size_t c) MPAPIC_INLINE { return region[c] == 0 ? x[c] : 0.0; };
      mean[0] = cg_vector::blocked_sum(
          v.size(), [&](std::size_t c) MPAPIC_INLINE { return Lanes4{in(c), in(c + 1), in(c + 2), in(c + 3)}; }, in);
    }
  } else {
    for (std::size_t c = 0; c < v.size(); ++c)
      if (region_[c] >= 0) mean[region_[c]] += v[c];
  }
  for (std::size_t r = 0; r < mean.size(); ++r) mean[r] /= static_cast<double>(region_size_[r]);
  return mean;
}

template <int Dim>
void PressureProjection<Dim>::remove_null_space(std::vector<double>& v) const {
  if (region_size_.empty()) return;
  const std::vector<double>& mean = region_means(v);
  const auto n = static_cast<std::ptrdiff_t>(v.size());
  if (region_size_.size() == 1) {
    const bool every_cell = region_size_[0] == v.size();
#pragma omp parallel for schedule(static) if (n > cg_vector::parallel_threshold)
    for (std::ptrdiff_t c = 0; c < n; ++c)
      if (every_cell || region_[c] == 0) v[c] -= mean[0];
    return;
  }
  for (std::ptrdiff_t c = 0; c < n; ++c)
    if (region_[c] >= 0) v[c] -= mean[region_[c]];
}

template <int Dim>
void PressureProjection<Dim>::apply_preconditioner(const std::vector<double>& r, std::vector<double>& z) const {
  if (multigrid_) multigrid_->apply(r, z);
  else level_->jacobi(r, z);
}

template <int Dim>
void PressureProjection<Dim>::check_velocity(const std::array<StaggeredField<Dim>, Dim>& v, const char* what) const {
  for (int a = 0; a < Dim; ++a)
    if (v[a].dims != grid_.dims(GridShape<Dim>::face_staggering(a)) ||
        v[a].size() != GridShape<Dim>::count(v[a].dims))
      throw std::invalid_argument(std::string("PressureProjection: ") + what + "[" + std::to_string(a) +
                                  "] does not have the face dims of axis " + std::to_string(a));
}

template <int Dim>
void PressureProjection<Dim>::divergence_into(const std::array<StaggeredField<Dim>, Dim>& velocity,
                                              const std::array<StaggeredField<Dim>, Dim>& solid_velocity,
                                              std::vector<double>& div) const {
  check_velocity(velocity, "velocity");
  check_velocity(solid_velocity, "solid_velocity");
  // Mixed flux through every face, then its difference across every cell.
  std::array<std::vector<double>, Dim>& flux = flux_;
  for (int a = 0; a < Dim; ++a) {
    const auto faces = static_cast<std::ptrdiff_t>(velocity[a].size());
    flux[a].resize(velocity[a].size());
    const double* f = fraction_[a].data.data();
    const double* u = velocity[a].data.data();
    const double* us = solid_velocity[a].data.data();
    double* F = flux[a].data();
#pragma omp parallel for schedule(static) if (faces > cg_vector::parallel_threshold)
    for (std::ptrdiff_t l = 0; l < faces; ++l) F[l] = f[l] * u[l] + (1.0 - f[l]) * us[l];
  }
  div.resize(grid_.cell_count());
  const double inv_h = 1.0 / grid_.h;
  const int n0 = grid_.n[0];
  const auto rows = static_cast<std::ptrdiff_t>(div.size() / static_cast<std::size_t>(n0));
#pragma omp parallel for schedule(static) if (static_cast<std::ptrdiff_t>(div.size()) > cg_vector::parallel_threshold)
  for (std::ptrdiff_t r = 0; r < rows; ++r) {
    Index<Dim> i = GridShape<Dim>::unlinear(grid_.n, static_cast<std::size_t>(r) * n0);
    double* d = div.data() + static_cast<std::size_t>(r) * n0;
    for (int x = 0; x < n0; ++x) d[x] = 0;
    for (int a = 0; a < Dim; ++a) {
      const Index<Dim> fd = velocity[a].dims;
      const double* F = flux[a].data();
      const std::size_t lo = GridShape<Dim>::linear(fd, i);
      if (a == 0) {
        for (int x = 0; x + 1 < n0; ++x) d[x] += F[lo + x + 1] - F[lo + x];
        d[n0 - 1] += F[lo + (grid_.periodic[0] ? 0 : n0)] - F[lo + n0 - 1];
      } else {
        const std::size_t up = GridShape<Dim>::linear(fd, upper_face(i, a));
        for (int x = 0; x < n0; ++x) d[x] += F[up + x] - F[lo + x];
      }
    }
    const char* open = open_cell_.data() + static_cast<std::size_t>(r) * n0;
    for (int x = 0; x < n0; ++x) d[x] = open[x] ? d[x] * inv_h : 0.0;
  }
}

template <int Dim>
void PressureProjection<Dim>::subtract_gradient(std::array<StaggeredField<Dim>, Dim>& velocity,
                                                const std::array<StaggeredField<Dim>, Dim>& solid_velocity,
                                                const std::vector<double>& potential, double scale) const {
  const double* pot = potential.data();
  auto x_phi = [pot, scale](std::size_t c) { return scale * pot[c]; };
  // u <- u - grad phi on open faces, u <- u_solid on closed ones. Boundary faces of a
  // non-periodic axis see the p = 0 ghost on Dirichlet sides and no gradient otherwise.
  const double inv_h = 1.0 / grid_.h;
  for (int a = 0; a < Dim; ++a) {
    StaggeredField<Dim>& u = velocity[a];
    const double* frac = fraction_[a].data.data();
    const double* us = solid_velocity[a].data.data();
    const Index<Dim> fd = u.dims;
    const int n0 = fd[0];
    const auto rows = static_cast<std::ptrdiff_t>(u.size() / static_cast<std::size_t>(n0));
    // Cell offsets: the face with index i sits between cells i - e_a (lo) and i (hi).
    std::size_t stride_a = 1;
    for (int b = 0; b < a; ++b) stride_a *= static_cast<std::size_t>(grid_.n[b]);
#pragma omp parallel for schedule(static) if (static_cast<std::ptrdiff_t>(u.size()) > cg_vector::parallel_threshold)
    for (std::ptrdiff_t r = 0; r < rows; ++r) {
      const Index<Dim> first = GridShape<Dim>::unlinear(fd, static_cast<std::size_t>(r) * n0);
      double* ur = u.data.data() + static_cast<std::size_t>(r) * n0;
      const std::size_t face0 = static_cast<std::size_t>(r) * n0;
      for (int x = 0; x < n0; ++x) {
        const std::size_t f = face0 + x;
        if (!(frac[f] > 0)) {
          ur[x] = us[f];
          continue;
        }
        Index<Dim> i = first;
        i[0] = x;
        const bool at_max = i[a] == grid_.n[a];  // max side of a non-periodic axis
        const bool at_min = i[a] == 0 && !grid_.periodic[a];
        if ((at_max && !dirichlet_[a][1]) || (at_min && !dirichlet_[a][0])) continue;  // no unknown behind
        double p_hi = 0, p_lo = 0;
        std::size_t hi = 0;
        if (!at_max) {
          hi = GridShape<Dim>::linear(grid_.n, i);
          p_hi = x_phi(hi);
        }
        if (!at_min) {
          if (i[a] == 0) {
            Index<Dim> lo = i;
            lo[a] = grid_.n[a] - 1;
            p_lo = x_phi(GridShape<Dim>::linear(grid_.n, lo));
          } else if (at_max) {
            Index<Dim> lo = i;
            lo[a] -= 1;
            p_lo = x_phi(GridShape<Dim>::linear(grid_.n, lo));
          } else {
            p_lo = x_phi(hi - stride_a);
          }
        }
        ur[x] -= (p_hi - p_lo) * inv_h;
      }
    }
  }
}

template <int Dim>
ProjectionStats PressureProjection<Dim>::project(std::array<StaggeredField<Dim>, Dim>& velocity,
                                                 const std::array<StaggeredField<Dim>, Dim>& solid_velocity,
                                                 double relative_tolerance, int max_iterations) {
  ProjectionStats stats;
  const PoissonLevel<Dim>& A = level0();
  std::vector<double>& b = b_;
  divergence_into(velocity, solid_velocity, b);
  {
    // Vector loops (omp simd): a maximum or a sum carried from entry to entry waits for
    // the one before it, about 4 cycles an entry.
    double* bd = b.data();
    const double* diag = A.diag().data();
    double max_before = 0;
    const auto n = static_cast<std::ptrdiff_t>(b.size());
#pragma omp parallel for simd schedule(static) reduction(max : max_before) if (n > cg_vector::parallel_threshold)
    for (std::ptrdiff_t c = 0; c < n; ++c) {
      max_before = std::max(max_before, std::abs(bd[c]));
      bd[c] = diag[c] > 0 ? -bd[c] : 0.0;  // A phi = -div; no unknown: nothing a pressure can do
    }
    stats.max_divergence_before = max_before;
  }
  for (double m : region_means(b)) stats.incompatible_divergence = std::max(stats.incompatible_divergence, std::abs(m));

  // Warm start from the previous solution (consecutive steps have similar pressures),
  // unless zero is the better guess (a field that is already nearly divergence-free).
  std::vector<double>& x = phi_.data;
  {
    std::vector<double>& ax = ax_;
    A.apply(x, ax);
    const double *bd = b.data(), *axd = ax.data();
    const double warm = cg_vector::blocked_sum(
        b.size(), [&](std::size_t c) MPAPIC_INLINE {
          const Lanes4 d = load_lanes(bd + c) - load_lanes(axd + c);
          return d * d;
        }, [&](std::size_t c) MPAPIC_INLINE { return (bd[c] - axd[c]) * (bd[c] - axd[c]); });
    const double cold = cg_vector::dot(b, b);
    if (!(warm < cold)) std::fill(x.begin(), x.end(), 0.0);
  }
  auto apply_a = [&](const std::vector<double>& in, std::vector<double>& out) { A.apply(in, out); };
  auto apply_m = [&](const std::vector<double>& in, std::vector<double>& out) { apply_preconditioner(in, out); };
  auto project_null = [&](std::vector<double>& v) { remove_null_space(v); };
  const CgResult cg = conjugate_gradient_projected(apply_a, apply_m, project_null, b, x,
                                                   relative_tolerance, max_iterations, cg_work_);
  stats.iterations = cg.iterations;
  stats.relative_residual = cg.relative_residual;
  stats.converged = cg.converged;

  subtract_gradient(velocity, solid_velocity, x);
  divergence_into(velocity, solid_velocity, ax_);
  double max_after = 0;
  const double* after = ax_.data();
#pragma omp simd reduction(max : max_after)
  for (std::size_t c = 0; c < ax_.size(); ++c) max_after = std::max(max_after, std::abs(after[c]));
  stats.max_divergence_after = max_after;
  return stats;
}

}  // namespace mpapic
