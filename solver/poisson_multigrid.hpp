#pragma once
// The cell-centred variable-coefficient Poisson operator of the pressure projection,
//   (A phi)_c = sum over faces f of c  k_f (phi_c - phi_nb),   k_f = frac_f / h_a^2,
// and a geometric multigrid V-cycle used as a CG preconditioner (MGPCG, McAdams, Sifakis &
// Teran 2010). The derivation and the boundary rules are in pressure_projection.md.

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "solver/conjugate_gradient.hpp"
#include "solver/kernels.hpp"
#include "solver/mac_grid.hpp"

namespace mpapic {

// How a loop over rows runs: on the calling thread, in a parallel region of its own, or
// shared by the team of the enclosing region (every thread of the team calls it, and the
// loop ends at the team's barrier: a V-cycle runs in one region, not one per operation).
enum class RowThreads { one, fork, team };
inline RowThreads row_threads(bool large, bool team) {
  return team ? RowThreads::team : (large ? RowThreads::fork : RowThreads::one);
}

// f(i) for i = 0 .. n - 1, run as `threads` says.
template <class F>
void for_each_entry(std::size_t n, RowThreads threads, F&& f) {
  const auto count = static_cast<std::ptrdiff_t>(n);
  if (threads == RowThreads::team) {
#pragma omp for schedule(static)
    for (std::ptrdiff_t i = 0; i < count; ++i) f(static_cast<std::size_t>(i));
    return;
  }
#pragma omp parallel for schedule(static) if (threads == RowThreads::fork)
  for (std::ptrdiff_t i = 0; i < count; ++i) f(static_cast<std::size_t>(i));
}

// Rows r = 0 .. rows - 1, each through for_each_in (kernels.hpp: AVX2 where the CPU has it),
// so `one` and what it inlines are compiled into both versions.
template <class F>
void for_each_row(std::size_t rows, RowThreads threads, F& one) {
  for_each_entry(rows, threads, [&](std::size_t r) MPAPIC_INLINE { for_each_in(r, r + 1, one); });
}

// Per-side Dirichlet (p = 0 ghost) flags: [axis][0] min side, [axis][1] max side.
template <int Dim>
using DirichletSides = std::array<std::array<bool, 2>, Dim>;

template <int Dim>
class PoissonLevel {
 public:
  // Builds the operator from face fractions in MAC face layout (GridShape::dims of the
  // face staggering of axis a). h may differ per axis on semi-coarsened levels.
  PoissonLevel(const Index<Dim>& n, const std::array<bool, Dim>& periodic,
               const std::array<double, Dim>& h, const DirichletSides<Dim>& dirichlet,
               std::array<std::vector<double>, Dim> fraction)
      : n_(n), periodic_(periodic), h_(h), dirichlet_(dirichlet), fraction_(std::move(fraction)) {
    cells_ = 1;
    for (int a = 0; a < Dim; ++a) {
      stride_[a] = cells_;
      cells_ *= static_cast<std::size_t>(n_[a]);
    }
    rows_ = cells_ / static_cast<std::size_t>(n_[0]);
    diag_.assign(cells_, 0.0);
    for (int a = 0; a < Dim; ++a) {
      lower_[a].assign(cells_, 0.0);
      const Index<Dim> fd = face_dims(a);
      if (fraction_[a].size() != GridShape<Dim>::count(fd))
        throw std::invalid_argument("PoissonLevel: face fraction of axis " + std::to_string(a) +
                                    " has the wrong size");
      const double inv_h2 = 1.0 / (h_[a] * h_[a]);
      for (std::size_t c = 0; c < cells_; ++c) {
        const Index<Dim> i = GridShape<Dim>::unlinear(n_, c);
        Index<Dim> lo = i, hi = i;
        hi[a] += 1;
        if (periodic_[a] && hi[a] == n_[a]) hi[a] = 0;
        const double k_lo = fraction_[a][GridShape<Dim>::linear(fd, lo)] * inv_h2;
        const double k_hi = fraction_[a][GridShape<Dim>::linear(fd, hi)] * inv_h2;
        const bool interior_lo = periodic_[a] || i[a] > 0;
        const bool interior_hi = periodic_[a] || i[a] + 1 < n_[a];
        if (interior_lo) lower_[a][c] = k_lo;
        if (interior_lo || dirichlet_[a][0]) diag_[c] += k_lo;
        if (interior_hi || dirichlet_[a][1]) diag_[c] += k_hi;
      }
    }
    zeros_.assign(static_cast<std::size_t>(n_[0]), 0.0);
    inv_diag_.resize(cells_);
    for (std::size_t c = 0; c < cells_; ++c) inv_diag_[c] = diag_[c] > 0 ? 1.0 / diag_[c] : 0.0;
    // Red-black Gauss-Seidel updates one colour in parallel: valid only if no cell has a
    // neighbour of its own colour, which an odd periodic axis breaks.
    red_black_ = true;
    for (int a = 0; a < Dim; ++a)
      if (periodic_[a] && n_[a] % 2 == 1) red_black_ = false;
    find_uniform_rows();
  }

  const Index<Dim>& n() const { return n_; }
  const std::array<bool, Dim>& periodic() const { return periodic_; }
  const std::array<double, Dim>& h() const { return h_; }
  const DirichletSides<Dim>& dirichlet() const { return dirichlet_; }
  const std::array<std::vector<double>, Dim>& fraction() const { return fraction_; }
  std::size_t cells() const { return cells_; }
  const std::vector<double>& diag() const { return diag_; }
  bool active(std::size_t c) const { return diag_[c] > 0; }
  // Coupling coefficient of the face between c - e_a and c (0 at a non-periodic min side).
  double lower(int a, std::size_t c) const { return lower_[a][c]; }
  Index<Dim> face_dims(int a) const {
    Index<Dim> d = n_;
    if (!periodic_[a]) d[a] += 1;
    return d;
  }

  // out = A x
  void apply(const std::vector<double>& x, std::vector<double>& out) const {
    out.resize(cells_);
    const double* xc = x.data();
    double* o = out.data();
    for_rows([&](const Row& row) MPAPIC_INLINE {
      all_cells(row, xc, [&](std::size_t c, double nb, double d) MPAPIC_INLINE { o[c] = d * xc[c] - nb; },
                [&](std::size_t c, const Lanes4& nb, double d) MPAPIC_INLINE {
                  store_lanes(o + c, d * load_lanes(xc + c) - nb);
                });
    });
  }
  // r = b - A x, 0 on cells without unknown so that values there never reach coarser levels.
  // team: called by every thread of the enclosing parallel region (for_each_row), r sized.
  void residual(const std::vector<double>& b, const std::vector<double>& x, std::vector<double>& r,
                bool team = false) const {
    if (!team) r.resize(cells_);
    const double *xc = x.data(), *bc = b.data();
    double* rc = r.data();
    for_rows([&](const Row& row) MPAPIC_INLINE {
      all_cells(row, xc, [&](std::size_t c, double nb, double d) MPAPIC_INLINE {
        rc[c] = d > 0 ? bc[c] - d * xc[c] + nb : 0.0;
      }, [&](std::size_t c, const Lanes4& nb, double d) MPAPIC_INLINE {  // d > 0 on uniform rows
        store_lanes(rc + c, load_lanes(bc + c) - d * load_lanes(xc + c) + nb);
      });
    }, team);
  }
  // z = D^-1 r (0 on cells without unknown).
  void jacobi(const std::vector<double>& r, std::vector<double>& z) const {
    z.resize(cells_);
    const auto n = static_cast<std::ptrdiff_t>(cells_);
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
    for (std::ptrdiff_t c = 0; c < n; ++c) z[c] = inv_diag_[c] * r[c];
  }

  // One smoothing sweep of A x = b. forward = true: red then black; false: black then red
  // (the adjoint), so that a V-cycle with mirrored pre/post sweeps is symmetric.
  // Levels where red-black colouring is invalid use damped Jacobi (self-adjoint).
  void smooth(const std::vector<double>& b, std::vector<double>& x, bool forward,
              std::vector<double>& scratch, bool team = false) const {
    if (red_black_) {
      colour_sweep(b, x, forward ? 0 : 1, team);
      colour_sweep(b, x, forward ? 1 : 0, team);
      return;
    }
    constexpr double omega = 2.0 / 3.0;
    residual(b, x, scratch, team);
    for_each_entry(cells_, row_threads(static_cast<std::ptrdiff_t>(cells_) > parallel_threshold, team),
                   [&](std::size_t c) { x[c] += omega * inv_diag_[c] * scratch[c]; });
  }

  static constexpr std::ptrdiff_t parallel_threshold = cg_vector::parallel_threshold;

 private:
  // One row of cells along axis 0: base index and, for axes >= 1, the bases of the
  // neighbouring rows (the row itself where there is none, with coupling 0: the lower
  // coupling is 0 there, the upper one points at zeros_).
  struct Row {
    std::size_t base = 0;
    int parity = 0;
    std::array<std::size_t, Dim> lo{}, hi{};
    std::array<const double*, Dim> hi_k{};  // coupling to the upper row, indexed by i
  };

  Row row(std::size_t r) const {
    Row w;
    std::size_t rest = r;
    Index<Dim> j{};
    for (int a = 1; a < Dim; ++a) {
      j[a] = static_cast<int>(rest % static_cast<std::size_t>(n_[a]));
      rest /= static_cast<std::size_t>(n_[a]);
    }
    w.base = r * static_cast<std::size_t>(n_[0]);
    for (int a = 1; a < Dim; ++a) {
      w.parity += j[a];
      w.lo[a] = w.hi[a] = w.base;
      w.hi_k[a] = zeros_.data();
      if (j[a] > 0) w.lo[a] = w.base - stride_[a];
      else if (periodic_[a]) w.lo[a] = w.base + (n_[a] - 1) * stride_[a];
      if (j[a] + 1 < n_[a]) w.hi[a] = w.base + stride_[a];
      else if (periodic_[a]) w.hi[a] = w.base - (n_[a] - 1) * stride_[a];
      if (w.hi[a] != w.base || (periodic_[a] && n_[a] == 1)) w.hi_k[a] = lower_[a].data() + w.hi[a];
    }
    return w;
  }

  template <class F>
  void for_rows(F&& f, bool team = false) const {
    auto one = [&](std::size_t r) MPAPIC_INLINE { f(row(r)); };
    for_each_row(rows_, row_threads(static_cast<std::ptrdiff_t>(cells_) > parallel_threshold, team), one);
  }

  // Calls f(c, sum over the faces of c of k_f x_nb, diagonal, 1 / diagonal) for cells
  // i = first, first + step, ... of the row; the two end cells (wrap or wall along axis 0)
  // take the general path. Rows whose inner cells all see fully open faces use the constant
  // stencil and read no coefficients (half the memory traffic of the general path).
  template <class F>
  MPAPIC_INLINE void row_cells(const Row& row, const double* x, int first, int step, F&& f) const {
    const int n0 = n_[0];
    const double* k0 = lower_[0].data();
    std::array<const double*, Dim> lo_k{};
    for (int a = 1; a < Dim; ++a) lo_k[a] = lower_[a].data() + row.base;
    auto end_cell = [&](int i) {
      const std::size_t c = row.base + i;
      const std::size_t lo0 = i > 0 ? c - 1 : (periodic_[0] ? c + (n0 - 1) : c);
      double s = k0[c] * x[lo0];
      for (int a = 1; a < Dim; ++a) s += lo_k[a][i] * x[row.lo[a] + i] + row.hi_k[a][i] * x[row.hi[a] + i];
      if (i + 1 < n0) s += k0[c + 1] * x[c + 1];
      else if (periodic_[0]) s += k0[c + 1 - n0] * x[c + 1 - n0];
      f(c, s, diag_[c], inv_diag_[c]);
    };
    int i = first;
    if (i == 0) {
      end_cell(0);
      i += step;
    }
    if (uniform_row_[row.base / static_cast<std::size_t>(n0)]) {
      const double d = uniform_diag_, inv_d = 1.0 / uniform_diag_;
      const double kx = full_k_[0];
      for (; i < n0 - 1; i += step) {
        const std::size_t c = row.base + i;
        double s = kx * (x[c - 1] + x[c + 1]);
        for (int a = 1; a < Dim; ++a) s += full_k_[a] * (x[row.lo[a] + i] + x[row.hi[a] + i]);
        f(c, s, d, inv_d);
      }
    } else {
      for (; i < n0 - 1; i += step) {
        const std::size_t c = row.base + i;
        double s = k0[c] * x[c - 1] + k0[c + 1] * x[c + 1];
        for (int a = 1; a < Dim; ++a) s += lo_k[a][i] * x[row.lo[a] + i] + row.hi_k[a][i] * x[row.hi[a] + i];
        f(c, s, diag_[c], inv_diag_[c]);
      }
    }
    if (i == n0 - 1) end_cell(i);
  }

  // f(c, neighbour sum, diagonal) for every cell of the row; on uniform rows the inner cells
  // go four at a time through f4(c, the four sums in lanes, diagonal), each lane the bits of
  // row_cells' constant stencil.
  template <class F, class F4>
  MPAPIC_INLINE void all_cells(const Row& row, const double* x, F&& f, F4&& f4) const {
    const int n0 = n_[0];
    auto one = [&](std::size_t c, double nb, double d, double) MPAPIC_INLINE { f(c, nb, d); };
    if (!uniform_row_[row.base / static_cast<std::size_t>(n0)]) {
      row_cells(row, x, 0, 1, one);
      return;
    }
    const int last = 1 + (n0 - 2) / 4 * 4;  // inner cells 1 .. last - 1 in fours
    row_cells(row, x, 0, n0, one);  // cell 0
    for (int i = 1; i < last; i += 4) {
      const std::size_t c = row.base + static_cast<std::size_t>(i);
      Lanes4 s = full_k_[0] * (load_lanes(x + c - 1) + load_lanes(x + c + 1));
      for (int a = 1; a < Dim; ++a) s += full_k_[a] * (load_lanes(x + row.lo[a] + i) + load_lanes(x + row.hi[a] + i));
      f4(c, s, uniform_diag_);
    }
    row_cells(row, x, last, 1, one);  // the rest, the last cell included
  }

  // A row is uniform when every inner cell (1 .. n0 - 2) has all 2 Dim faces fully open
  // towards existing neighbours, so its stencil is the constant one.
  void find_uniform_rows() {
    uniform_diag_ = 0;
    for (int a = 0; a < Dim; ++a) {
      full_k_[a] = 1.0 / (h_[a] * h_[a]);
      uniform_diag_ += 2 * full_k_[a];
    }
    uniform_row_.assign(rows_, 0);
    for (std::size_t r = 0; r < rows_; ++r) {
      const Row w = row(r);
      bool uniform = n_[0] >= 3;
      for (int i = 1; uniform && i + 1 < n_[0]; ++i) {
        const std::size_t c = w.base + i;
        uniform = lower_[0][c] == full_k_[0] && lower_[0][c + 1] == full_k_[0] && diag_[c] == uniform_diag_;
        for (int a = 1; uniform && a < Dim; ++a)
          uniform = lower_[a][c] == full_k_[a] && w.hi_k[a][i] == full_k_[a];
      }
      uniform_row_[r] = uniform ? 1 : 0;
    }
  }

  void colour_sweep(const std::vector<double>& b, std::vector<double>& x, int colour, bool team) const {
    for_rows([&](const Row& row) MPAPIC_INLINE {
      double* xc = x.data();
      const double* bc = b.data();
      row_cells(row, xc, (colour + row.parity) % 2, 2,
                [&](std::size_t c, double nb, double, double inv_d) { xc[c] = inv_d * (bc[c] + nb); });
    }, team);
  }

  Index<Dim> n_;
  std::array<bool, Dim> periodic_;
  std::array<double, Dim> h_;
  DirichletSides<Dim> dirichlet_;
  std::array<std::vector<double>, Dim> fraction_;
  std::size_t cells_ = 0, rows_ = 0;
  std::array<std::size_t, Dim> stride_{};
  std::array<std::vector<double>, Dim> lower_;
  std::vector<double> diag_, inv_diag_, zeros_;
  std::vector<char> uniform_row_;
  std::array<double, Dim> full_k_{};
  double uniform_diag_ = 0;
  bool red_black_ = true;
};


// Linear interpolation from a coarse to a fine cell-centred axis: fine cell f = 2C + s takes
// 3/4 of its parent C and 1/4 of the coarse neighbour on its side (weight 1 on the parent
// where that neighbour is missing). An axis that is not coarsened copies (weight 1).
struct AxisTransfer {
  struct Tap { int cell = 0; double weight = 0; };
  std::vector<std::array<Tap, 2>> of_fine;    // interpolation taps of each fine cell
  std::vector<std::array<Tap, 4>> of_coarse;  // the transpose: fine cells reading a coarse one

  AxisTransfer(int n_fine, int n_coarse, bool periodic) : of_fine(n_fine), of_coarse(n_coarse) {
    std::vector<int> count(n_coarse, 0);
    for (int f = 0; f < n_fine; ++f) {
      if (n_coarse == n_fine) {
        of_fine[f] = {Tap{f, 1.0}, Tap{f, 0.0}};
      } else {
        const int c = f / 2;
        int nb = f % 2 == 0 ? c - 1 : c + 1;
        if (periodic) nb = (nb + n_coarse) % n_coarse;
        if (nb < 0 || nb >= n_coarse || nb == c) of_fine[f] = {Tap{c, 1.0}, Tap{c, 0.0}};
        else of_fine[f] = {Tap{c, 0.75}, Tap{nb, 0.25}};
      }
      for (const Tap& t : of_fine[f]) {
        if (t.weight == 0.0) continue;
        if (count[t.cell] == 4) throw std::logic_error("AxisTransfer: more than 4 fine taps");
        of_coarse[t.cell][count[t.cell]++] = Tap{f, t.weight};  // unused taps keep weight 0
      }
    }
    // The runs of cells whose taps are the interior ones, in the order the loops above
    // give them: there restriction and prolongation use these constants, same sums.
    std::tie(fine_lo, fine_hi) = run_of([&](int f) {
      const int c = f / 2, nb = f % 2 == 0 ? c - 1 : c + 1;
      return n_coarse != n_fine && of_fine[f][0].cell == c && of_fine[f][0].weight == 0.75 &&
             of_fine[f][1].cell == nb && of_fine[f][1].weight == 0.25;
    }, n_fine);
    std::tie(coarse_lo, coarse_hi) = run_of([&](int c) {
      bool interior = n_coarse != n_fine;
      for (int k = 0; k < 4 && interior; ++k)
        interior = of_coarse[c][k].cell == 2 * c - 1 + k && of_coarse[c][k].weight == (k == 0 || k == 3 ? 0.25 : 0.75);
      return interior;
    }, n_coarse);
  }
  // Fine cells f in [fine_lo, fine_hi): taps (f / 2, 3/4) then (f / 2 -+ 1, 1/4), - for even f.
  // Coarse cells C in [coarse_lo, coarse_hi): taps 2C - 1, 2C, 2C + 1, 2C + 2 with 1/4, 3/4, 3/4, 1/4.
  int fine_lo = 0, fine_hi = 0, coarse_lo = 0, coarse_hi = 0;

 private:
  // [first, last + 1) of the cells with `interior`, if they are contiguous; else empty.
  template <class Interior>
  static std::pair<int, int> run_of(Interior&& interior, int n) {
    int lo = 0;
    while (lo < n && !interior(lo)) ++lo;
    int hi = lo;
    while (hi < n && interior(hi)) ++hi;
    for (int i = hi; i < n; ++i)
      if (interior(i)) return {0, 0};
    return {lo, hi};
  }
};

// Geometric multigrid V-cycle on the cell grid, as a symmetric positive (semi-)definite
// preconditioner: red-black Gauss-Seidel pre-smoothing (red, black) mirrored by the
// post-smoothing (black, red), restriction = (interpolation)^T / 2^(coarsened axes), and an
// exact pseudo-inverse on the coarsest level.
template <int Dim>
class PoissonMultigrid {
 public:
  explicit PoissonMultigrid(PoissonLevel<Dim> finest, int smoothing_sweeps = 2)
      : sweeps_(smoothing_sweeps) {
    levels_.push_back(std::move(finest));
    while (true) {
      const PoissonLevel<Dim>& fine = levels_.back();
      Index<Dim> nc = fine.n();
      bool coarsened = false;
      std::array<double, Dim> hc = fine.h();
      // All axes together while every one can be halved; after that only as long as the
      // level is too big for the dense coarse solve (semi-coarsening makes the levels
      // anisotropic, which point smoothers handle poorly).
      bool all = true;
      for (int a = 0; a < Dim; ++a) all = all && fine.n()[a] >= 4;
      if (!all && fine.cells() <= max_coarsest_cells) break;
      for (int a = 0; a < Dim; ++a)
        if (fine.n()[a] >= 4) {
          nc[a] = (fine.n()[a] + 1) / 2;
          hc[a] *= 2;
          coarsened = true;
        }
      if (!coarsened) break;
      std::array<AxisTransfer, Dim> transfer = make_transfers(fine.n(), nc, fine.periodic());
      std::array<std::vector<double>, Dim> frac = coarse_fractions(fine, nc);
      PoissonLevel<Dim> coarse(nc, fine.periodic(), hc, fine.dirichlet(), std::move(frac));
      transfers_.push_back(std::move(transfer));
      levels_.push_back(std::move(coarse));
    }
    build_coarsest();
    work_.resize(levels_.size());
    for (std::size_t l = 0; l < levels_.size(); ++l) {
      work_[l].b.assign(levels_[l].cells(), 0.0);
      work_[l].x.assign(levels_[l].cells(), 0.0);
      work_[l].r.assign(levels_[l].cells(), 0.0);
    }
  }

  // Largest coarsest level solved densely (its pseudo-inverse costs cells^3 once).
  static constexpr std::size_t max_coarsest_cells = 512;

  const PoissonLevel<Dim>& finest() const { return levels_.front(); }
  const PoissonLevel<Dim>& level(int l) const { return levels_[l]; }
  int levels() const { return static_cast<int>(levels_.size()); }

  // Levels above this many cells run their operations shared by one team; below it the rest
  // of the V-cycle runs on one thread of it (a barrier per operation costs more than the
  // operation there).
  static constexpr std::size_t team_cells = 2048;

  // z = M^-1 r: one V-cycle from a zero guess, in one parallel region on a large grid.
  void apply(const std::vector<double>& r, std::vector<double>& z) const {
    z.resize(levels_[0].cells());
    if (static_cast<std::ptrdiff_t>(levels_[0].cells()) <= PoissonLevel<Dim>::parallel_threshold || levels_.size() < 2) {
      vcycle(0, r, z, false);
      return;
    }
#pragma omp parallel
    vcycle(0, r, z, true);
  }

 private:
  struct Work { std::vector<double> b, x, r; };

  static std::array<AxisTransfer, Dim> make_transfers(const Index<Dim>& nf, const Index<Dim>& nc,
                                                      const std::array<bool, Dim>& periodic) {
    return make_transfers_impl(nf, nc, periodic, std::make_integer_sequence<int, Dim>{});
  }
  template <int... A>
  static std::array<AxisTransfer, Dim> make_transfers_impl(const Index<Dim>& nf, const Index<Dim>& nc,
                                                           const std::array<bool, Dim>& periodic,
                                                           std::integer_sequence<int, A...>) {
    return {AxisTransfer(nf[A], nc[A], periodic[A])...};
  }

  // A coarse face's fraction is the mean of the fine faces it covers (same plane, the
  // 2^(Dim-1) fine faces or fewer at an odd end).
  static std::array<std::vector<double>, Dim> coarse_fractions(const PoissonLevel<Dim>& fine, const Index<Dim>& nc) {
    std::array<std::vector<double>, Dim> out;
    for (int a = 0; a < Dim; ++a) {
      Index<Dim> cd = nc;
      if (!fine.periodic()[a]) cd[a] += 1;
      const Index<Dim> fd = fine.face_dims(a);
      const bool coarsened_a = nc[a] != fine.n()[a];
      out[a].assign(GridShape<Dim>::count(cd), 0.0);
      for (std::size_t l = 0; l < out[a].size(); ++l) {
        const Index<Dim> F = GridShape<Dim>::unlinear(cd, l);
        Index<Dim> base;
        std::array<int, Dim> span;
        for (int b = 0; b < Dim; ++b) {
          if (b == a) {
            base[b] = coarsened_a ? std::min(2 * F[b], fine.n()[b]) : F[b];
            if (fine.periodic()[b] && base[b] == fine.n()[b]) base[b] = 0;
            span[b] = 1;
          } else if (nc[b] != fine.n()[b]) {
            base[b] = 2 * F[b];
            span[b] = 2 * F[b] + 1 < fine.n()[b] ? 2 : 1;
          } else {
            base[b] = F[b];
            span[b] = 1;
          }
        }
        double sum = 0;
        int count = 0;
        const int combos = 1 << Dim;
        for (int m = 0; m < combos; ++m) {
          Index<Dim> i = base;
          bool ok = true;
          for (int b = 0; b < Dim; ++b) {
            const int bit = (m >> b) & 1;
            if (bit >= span[b]) { ok = false; break; }
            i[b] += bit;
          }
          if (!ok) continue;
          sum += fine.fraction()[a][GridShape<Dim>::linear(fd, i)];
          ++count;
        }
        out[a][l] = sum / count;
      }
    }
    return out;
  }

  // Coarsest level: A^+ (Moore-Penrose) on its active cells, exact and symmetric also when
  // the level is singular (periodic or all-Neumann).
  void build_coarsest() {
    const PoissonLevel<Dim>& L = levels_.back();
    active_.clear();
    for (std::size_t c = 0; c < L.cells(); ++c)
      if (L.active(c)) active_.push_back(c);
    const auto m = static_cast<Eigen::Index>(active_.size());
    Eigen::MatrixXd dense(m, m);
    std::vector<double> e(L.cells(), 0.0), col;
    for (Eigen::Index j = 0; j < m; ++j) {
      e[active_[j]] = 1.0;
      L.apply(e, col);
      e[active_[j]] = 0.0;
      for (Eigen::Index i = 0; i < m; ++i) dense(i, j) = col[active_[i]];
    }
    coarse_inverse_ = Eigen::MatrixXd::Zero(m, m);
    if (m == 0) return;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (dense + dense.transpose()));
    const double cutoff = 1e-10 * eig.eigenvalues().cwiseAbs().maxCoeff();
    for (Eigen::Index k = 0; k < m; ++k) {
      const double lambda = eig.eigenvalues()(k);
      if (lambda > cutoff)
        coarse_inverse_ += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose() / lambda;
    }
  }

  // x = V-cycle applied to b on level l (levels below l use their own work vectors). team:
  // called by every thread of a parallel region, which shares each operation's rows.
  void vcycle(std::size_t l, const std::vector<double>& b, std::vector<double>& x, bool team) const {
    const PoissonLevel<Dim>& L = levels_[l];
    Work& w = work_[l];
    if (team && (L.cells() <= team_cells || l + 1 == levels_.size())) {
#pragma omp single
      vcycle(l, b, x, false);
      return;
    }
    if (l + 1 == levels_.size()) {
      const auto m = static_cast<Eigen::Index>(active_.size());
      Eigen::VectorXd rhs(m);
      for (Eigen::Index i = 0; i < m; ++i) rhs(i) = b[active_[i]];
      const Eigen::VectorXd sol = coarse_inverse_ * rhs;
      std::fill(x.begin(), x.end(), 0.0);
      for (Eigen::Index i = 0; i < m; ++i) x[active_[i]] = sol(i);
      return;
    }
    double* xd = x.data();
    for_each_entry(x.size(), row_threads(static_cast<std::ptrdiff_t>(L.cells()) > PoissonLevel<Dim>::parallel_threshold, team),
                   [xd](std::size_t i) { xd[i] = 0.0; });
    for (int s = 0; s < sweeps_; ++s) L.smooth(b, x, true, w.r, team);
    L.residual(b, x, w.r, team);
    Work& coarse = work_[l + 1];
    restrict_to(l, w.r, coarse.b, team);
    vcycle(l + 1, coarse.b, coarse.x, team);
    prolong_add(l, coarse.x, x, team);
    for (int s = 0; s < sweeps_; ++s) L.smooth(b, x, false, w.r, team);
  }

  // The fine rows (and their y / z weight) that one coarse or fine row reads, in the order
  // of the tap loops: y outer, z inner.
  struct RowTap {
    const double* row;
    double weight;
  };
  // The RowTaps of the y taps `ys` (and in 3D the z taps `zs`) into `data` with row strides
  // y and z; returns their count.
  template <class YTaps, class ZTaps>
  static int row_taps(const YTaps& ys, const ZTaps& zs, const double* data, std::size_t stride_y, std::size_t stride_z,
                      RowTap* out) {
    int count = 0;
    for (const auto& ty : ys) {
      if constexpr (Dim == 2) {
        out[count++] = {data + static_cast<std::size_t>(ty.cell) * stride_y, ty.weight};
      } else {
        for (const auto& tz : zs)
          out[count++] = {data + static_cast<std::size_t>(tz.cell) * stride_z + static_cast<std::size_t>(ty.cell) * stride_y,
                          ty.weight * tz.weight};
      }
    }
    (void)zs;
    (void)stride_z;
    return count;
  }

  // coarse = s P^T fine, s = 2^-(coarsened axes). Per coarse cell: sum over its y (z) taps
  // of weight times the x taps' sum; interior x taps with their constant weights.
  void restrict_to(std::size_t l, const std::vector<double>& fine, std::vector<double>& coarse, bool team = false) const {
    const PoissonLevel<Dim>& F = levels_[l];
    const PoissonLevel<Dim>& C = levels_[l + 1];
    const auto& T = transfers_[l];
    double scale = 1.0;
    for (int a = 0; a < Dim; ++a)
      if (C.n()[a] != F.n()[a]) scale *= 0.5;
    const std::size_t fx = static_cast<std::size_t>(F.n()[0]);
    const std::size_t fxy = fx * static_cast<std::size_t>(F.n()[1]);
    const int nx = C.n()[0], ny = C.n()[1], nz = Dim == 3 ? C.n()[Dim - 1] : 1;
    const int lo = T[0].coarse_lo, hi = T[0].coarse_hi;
    const double* diag = C.diag().data();
    auto one = [&](std::size_t r) MPAPIC_INLINE {
      const int K = static_cast<int>(r / static_cast<std::size_t>(ny)), J = static_cast<int>(r % static_cast<std::size_t>(ny));
      const std::size_t row = r * static_cast<std::size_t>(nx);
      constexpr int count = Dim == 2 ? 4 : 16;  // 4 taps per coarsened axis (unused ones weigh 0)
      RowTap taps[count];
      row_taps(T[1].of_coarse[J], T[Dim - 1].of_coarse[K], fine.data(), fx, fxy, taps);
      auto general = [&](int I) {
        double sum = 0;
        for (int t = 0; t < count; ++t) {
          double sx = 0;
          for (const auto& tx : T[0].of_coarse[I]) sx += tx.weight * taps[t].row[tx.cell];
          sum += taps[t].weight * sx;
        }
        coarse[row + I] = C.active(row + I) ? scale * sum : 0.0;
      };
      for (int I = 0; I < lo; ++I) general(I);
      int I = lo;
      // Four coarse cells I .. I + 3 from the fine 2I - 1 .. 2I + 8: the four x taps of each
      // in lanes (even / odd lanes of two loads), per lane the sum below.
      for (; I + 4 <= hi; I += 4) {
        Lanes4 sum{};
        for (int t = 0; t < count; ++t) {
          const double* f = taps[t].row + (2 * I - 1);
          const Lanes4 f0 = load_lanes(f), f4 = load_lanes(f + 4), f2 = load_lanes(f + 2), f6 = load_lanes(f + 6);
          Lanes4 sx{};
          sx += 0.25 * __builtin_shuffle(f0, f4, MaskLanes4{0, 2, 4, 6});
          sx += 0.75 * __builtin_shuffle(f0, f4, MaskLanes4{1, 3, 5, 7});
          sx += 0.75 * __builtin_shuffle(f2, f6, MaskLanes4{0, 2, 4, 6});
          sx += 0.25 * __builtin_shuffle(f2, f6, MaskLanes4{1, 3, 5, 7});
          sum += taps[t].weight * sx;
        }
        const Lanes4 zero{};
        store_lanes(coarse.data() + row + I, load_lanes(diag + row + I) > 0.0 ? scale * sum : zero);
      }
      for (; I < hi; ++I) {
        double sum = 0;
        for (int t = 0; t < count; ++t) {
          const double* f = taps[t].row + (2 * I - 1);
          double sx = 0;
          sx += 0.25 * f[0];
          sx += 0.75 * f[1];
          sx += 0.75 * f[2];
          sx += 0.25 * f[3];
          sum += taps[t].weight * sx;
        }
        coarse[row + I] = C.active(row + I) ? scale * sum : 0.0;
      }
      for (int I = hi; I < nx; ++I) general(I);
    };
    for_each_row(static_cast<std::size_t>(nz) * static_cast<std::size_t>(ny),
                 row_threads(static_cast<std::ptrdiff_t>(C.cells()) > PoissonLevel<Dim>::parallel_threshold / 4, team), one);
  }

  // fine += P coarse, kept 0 on cells without unknown. Interior x taps with their constant
  // weights, the same sums.
  void prolong_add(std::size_t l, const std::vector<double>& coarse, std::vector<double>& fine, bool team = false) const {
    const PoissonLevel<Dim>& F = levels_[l];
    const PoissonLevel<Dim>& C = levels_[l + 1];
    const auto& T = transfers_[l];
    const std::size_t cx = static_cast<std::size_t>(C.n()[0]);
    const std::size_t cxy = cx * static_cast<std::size_t>(C.n()[1]);
    const int nx = F.n()[0], ny = F.n()[1], nz = Dim == 3 ? F.n()[Dim - 1] : 1;
    const int lo = T[0].fine_lo, hi = T[0].fine_hi;
    const double* diag = F.diag().data();
    auto one = [&](std::size_t r) MPAPIC_INLINE {
      const int k = static_cast<int>(r / static_cast<std::size_t>(ny)), j = static_cast<int>(r % static_cast<std::size_t>(ny));
      const std::size_t row = r * static_cast<std::size_t>(nx);
      constexpr int count = Dim == 2 ? 2 : 4;  // 2 taps per axis (an unused one weighs 0)
      RowTap taps[count];
      row_taps(T[1].of_fine[j], T[Dim - 1].of_fine[k], coarse.data(), cx, cxy, taps);
      auto general = [&](int i) {
        if (!F.active(row + i)) return;
        const auto& tx = T[0].of_fine[i];
        double sum = 0;
        for (int t = 0; t < count; ++t)
          sum += taps[t].weight * (tx[0].weight * taps[t].row[tx[0].cell] + tx[1].weight * taps[t].row[tx[1].cell]);
        fine[row + i] += sum;
      };
      for (int i = 0; i < lo; ++i) general(i);
      auto interior = [&](int i) MPAPIC_INLINE {
        if (!F.active(row + i)) return;
        const int parent = i >> 1, side = parent - 1 + ((i & 1) << 1);  // i >= 0
        double sum = 0;
        for (int t = 0; t < count; ++t) sum += taps[t].weight * (0.75 * taps[t].row[parent] + 0.25 * taps[t].row[side]);
        fine[row + i] += sum;
      };
      int i = lo;
      if (i < hi && (i & 1)) interior(i++);
      // Eight fine cells 2P .. 2P + 7 from the coarse P - 1 .. P + 4, evens and odds in
      // lanes, then interleaved: per lane the sums above.
      for (; i + 8 <= hi; i += 8) {
        const int parent = i >> 1;
        Lanes4 even{}, odd{};
        for (int t = 0; t < count; ++t) {
          const double* c = taps[t].row + parent;
          const Lanes4 mid = 0.75 * load_lanes(c);
          even += taps[t].weight * (mid + 0.25 * load_lanes(c - 1));
          odd += taps[t].weight * (mid + 0.25 * load_lanes(c + 1));
        }
        const Lanes4 sums[2] = {__builtin_shuffle(even, odd, MaskLanes4{0, 4, 1, 5}),
                                __builtin_shuffle(even, odd, MaskLanes4{2, 6, 3, 7})};
        for (int half = 0; half < 2; ++half) {
          double* f = fine.data() + row + i + 4 * half;
          const Lanes4 old = load_lanes(f);
          store_lanes(f, load_lanes(diag + row + i + 4 * half) > 0.0 ? old + sums[half] : old);
        }
      }
      for (; i < hi; ++i) interior(i);
      for (int i = hi; i < nx; ++i) general(i);
    };
    for_each_row(static_cast<std::size_t>(nz) * static_cast<std::size_t>(ny),
                 row_threads(static_cast<std::ptrdiff_t>(F.cells()) > PoissonLevel<Dim>::parallel_threshold, team), one);
  }

  int sweeps_;
  std::vector<PoissonLevel<Dim>> levels_;
  std::vector<std::array<AxisTransfer, Dim>> transfers_;
  std::vector<std::size_t> active_;
  Eigen::MatrixXd coarse_inverse_;
  mutable std::vector<Work> work_;  // V-cycle scratch; apply() is not reentrant
};

}  // namespace mpapic
