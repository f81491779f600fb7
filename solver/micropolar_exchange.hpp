#pragma once
// The micropolar exchange (derivation and time schemes: solver/micropolar_exchange.md):
//   dv/dt = nu_t curl w,   Theta dw/dt = nu_t (curl v - 2 w) + gamma lap w
// on the grid with the mimetic curls, or on particles from C_p and G_p (the seed's form).

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "data_formats/case_file.hpp"
#include "solver/conjugate_gradient.hpp"
#include "solver/grid_constraints.hpp"
#include "solver/mimetic_curl.hpp"
#include "solver/particles.hpp"

namespace mpapic {

// Per-step terms of the energy budget (times h^Dim, integrated over the step):
// injection (nu_t/2)|curl v|^2 dt and dissipation (nu_t/2)|curl v - 2 w|^2 dt; the exchange
// changes E = 1/2|v|^2 + Theta/2|w|^2 by injection - dissipation in the continuum.
struct ExchangeBudget {
  double injection = 0;
  double dissipation = 0;
  int iterations = 0;  // linear solver iterations (gamma > 0 or a coupled scheme)
  // Coupled schemes (solver/implicit_exchange.hpp): the scheme's own energy loss
  // (theta - 1/2)|u1 - u0|_M^2 (0 for Crank-Nicolson), and whether the solve converged.
  double numerical_damping = 0;
  double relative_residual = 0;
  bool converged = true;
};

// Microrotation the wall condition prescribes at a fixed location.
inline double wall_microrotation(WallMicrorotation rule, double curl_v, const ObstacleSpec* solid, int axis) {
  switch (rule) {
    case WallMicrorotation::no_spin: return 0.0;
    case WallMicrorotation::half_vorticity: return 0.5 * curl_v;
    case WallMicrorotation::rigid: return solid ? solid->angular_velocity * solid->axis[axis] : 0.0;
  }
  return 0.0;
}

template <int Dim>
void impose_wall_microrotation(const GridConstraints<Dim>& k, const std::vector<ObstacleSpec>& obstacles,
                               WallMicrorotation rule, const Microrotation<Dim>& curl_v, Microrotation<Dim>& w) {
  for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r)
    for (std::size_t l = 0; l < w[r].size(); ++l)
      if (k.rot_fixed[r][l]) {
        const int s = k.rot_solid[r][l];
        w[r].data[l] = wall_microrotation(rule, curl_v[r].data[l], s >= 0 ? &obstacles[s] : nullptr, rotation_axis<Dim>(r));
      }
}

// Flattens the entries of a field set that no constraint fixes, and back (scatter writes the
// free entries only).
template <int Dim, std::size_t N>
struct FreeEntries {
  std::vector<std::pair<int, std::size_t>> entries;
  explicit FreeEntries(const std::array<std::vector<std::uint8_t>, N>& fixed) {
    for (int r = 0; r < static_cast<int>(N); ++r)
      for (std::size_t l = 0; l < fixed[r].size(); ++l)
        if (!fixed[r][l]) entries.push_back({r, l});
  }
  std::size_t size() const { return entries.size(); }
  void gather(const std::array<StaggeredField<Dim>, N>& f, std::vector<double>& x) const {
    x.resize(entries.size());
    for (std::size_t e = 0; e < entries.size(); ++e) x[e] = f[entries[e].first].data[entries[e].second];
  }
  void scatter(const std::vector<double>& x, std::array<StaggeredField<Dim>, N>& f) const {
    for (std::size_t e = 0; e < entries.size(); ++e) f[entries[e].first].data[entries[e].second] = x[e];
  }
};

// -lap w (times 1) at every rotation location: zero-gradient where the stencil leaves the
// array (fixed wall values enter through w itself).
template <int Dim>
void negative_laplacian(const GridShape<Dim>& g, const Microrotation<Dim>& w, Microrotation<Dim>& out) {
  for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r) {
    const auto& f = w[r];
    for (std::size_t l = 0; l < f.size(); ++l) {
      const Index<Dim> c = GridShape<Dim>::unlinear(f.dims, l);
      double s = 0;
      for (int b = 0; b < Dim; ++b)
        for (int d = -1; d <= 1; d += 2) {
          Index<Dim> nb = c;
          nb[b] += d;
          if (g.periodic[b]) nb[b] = (nb[b] + g.n[b]) % g.n[b];
          else if (nb[b] < 0 || nb[b] >= f.dims[b]) continue;
          s += f.data[l] - f(nb);
        }
      out[r].data[l] = s / (g.h * g.h);
    }
  }
}

template <int Dim>
double rotation_dot(const GridShape<Dim>& g, const Microrotation<Dim>& a, const Microrotation<Dim>& b,
                    const GridConstraints<Dim>* free_only = nullptr) {
  double s = 0;
  for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r)
    for (std::size_t l = 0; l < a[r].size(); ++l)
      if (!free_only || !free_only->rot_fixed[r][l]) s += a[r].data[l] * b[r].data[l];
  return s * std::pow(g.h, Dim);
}

// The arrays of one exchange on the grid, kept by a caller across steps: allocating them
// afresh every step (6-18 MB at 64^3) cost more in page faults than the exchange computes.
template <int Dim>
struct ExchangeWorkspace {
  Microrotation<Dim> curl_v, w_new;
  Microrotation<Dim> laplacian;  // -lap w of the explicit scheme; stays 0 while gamma = 0
  FaceVelocity<Dim> curl_w;
  void fit(const GridShape<Dim>& g) {
    if (curl_v[0].dims == g.dims(GridShape<Dim>::edge_staggering(0))) return;
    curl_v = make_microrotation<Dim>(g);
    w_new = make_microrotation<Dim>(g);
    laplacian = make_microrotation<Dim>(g);
    curl_w = make_face_velocity<Dim>(g);
  }
};

// One exchange step on the grid; v changes on free faces only. `work`: the caller's arrays
// (null: this call's own).
template <int Dim>
ExchangeBudget exchange_on_grid(const GridShape<Dim>& g, const GridConstraints<Dim>& k,
                                const std::vector<ObstacleSpec>& obstacles, const MicropolarSpec& mp,
                                double dt, double tolerance, FaceVelocity<Dim>& v, Microrotation<Dim>& w,
                                ExchangeWorkspace<Dim>* work = nullptr) {
  constexpr int NW = MicropolarLayout<Dim>::rotation_components;
  if (mp.scheme != ExchangeScheme::explicit_euler && mp.scheme != ExchangeScheme::semi_implicit)
    throw std::invalid_argument("exchange_on_grid: coupled schemes go through coupled_exchange (implicit_exchange.hpp)");
  ExchangeBudget budget;
  const double nt = mp.nu_t, th = mp.theta;
  ExchangeWorkspace<Dim> local;
  ExchangeWorkspace<Dim>& ws = work ? *work : local;
  ws.fit(g);
  Microrotation<Dim>& cv = ws.curl_v;
  curl_of_velocity<Dim>(g, k.sides, v, cv);
  impose_wall_microrotation(k, obstacles, mp.wall, cv, w);
  // Every entry of w_new is written below: fixed ones keep w's value.
  Microrotation<Dim>& w_new = ws.w_new;
  if (mp.scheme == ExchangeScheme::explicit_euler) {
    Microrotation<Dim>& lap = ws.laplacian;
    if (mp.gamma > 0) negative_laplacian(g, w, lap);
    for (int r = 0; r < NW; ++r) {
      const auto count = static_cast<long>(w[r].size());
#pragma omp parallel for schedule(static)
      for (long l = 0; l < count; ++l)
        w_new[r].data[l] = k.rot_fixed[r][l] ? w[r].data[l]
                           : w[r].data[l] + dt / th * (nt * (cv[r].data[l] - 2 * w[r].data[l]) - mp.gamma * lap[r].data[l]);
    }
  } else {
    const double diag = th + 2 * dt * nt;
    for (int r = 0; r < NW; ++r) {
      const auto count = static_cast<long>(w[r].size());
#pragma omp parallel for schedule(static)
      for (long l = 0; l < count; ++l)
        w_new[r].data[l] = k.rot_fixed[r][l] ? w[r].data[l] : (th * w[r].data[l] + dt * nt * cv[r].data[l]) / diag;
    }
    if (mp.gamma > 0) {
      // Free entries solve ((Theta + 2 dt nu_t) I + dt gamma (-lap)) w = Theta w(n) + dt nu_t curl v(n)
      // (SPD, CG); fixed values move to the rhs.
      FreeEntries<Dim, NW> free(k.rot_fixed);
      Microrotation<Dim> full = w_new, tmp = make_microrotation<Dim>(g);
      auto apply_full = [&](Microrotation<Dim>& x, Microrotation<Dim>& out) {
        negative_laplacian(g, x, tmp);
        for (int r = 0; r < NW; ++r)
          for (std::size_t l = 0; l < x[r].size(); ++l) out[r].data[l] = diag * x[r].data[l] + dt * mp.gamma * tmp[r].data[l];
      };
      auto apply_free = [&](const std::vector<double>& in, std::vector<double>& out) {
        Microrotation<Dim> x = make_microrotation<Dim>(g), y = make_microrotation<Dim>(g);
        free.scatter(in, x);
        apply_full(x, y);
        free.gather(y, out);
      };
      Microrotation<Dim> fixed_only = w, lifted = make_microrotation<Dim>(g);
      for (int r = 0; r < NW; ++r)
        for (std::size_t l = 0; l < w[r].size(); ++l)
          if (!k.rot_fixed[r][l]) fixed_only[r].data[l] = 0;
      apply_full(fixed_only, lifted);
      std::vector<double> rhs, lift, x;
      for (int r = 0; r < NW; ++r)
        for (std::size_t l = 0; l < w[r].size(); ++l) full[r].data[l] = th * w[r].data[l] + dt * nt * cv[r].data[l];
      free.gather(full, rhs);
      free.gather(lifted, lift);
      for (std::size_t e = 0; e < rhs.size(); ++e) rhs[e] -= lift[e];
      free.gather(w_new, x);
      auto identity = [](const std::vector<double>& in, std::vector<double>& out) { out = in; };
      const CgResult res = conjugate_gradient(apply_free, identity, rhs, x, tolerance, 2000);
      budget.iterations = res.iterations;
      free.scatter(x, w_new);
    }
  }
  // The force uses w(n) for forward Euler, w(n+1) otherwise.
  const Microrotation<Dim>& w_force = mp.scheme == ExchangeScheme::explicit_euler ? w : w_new;
  // Injection nu_t |curl v|^2 / 2 and dissipation nu_t |curl v - 2 w|^2 / 2 over the free
  // entries, as blocked sums (in parallel, the same bits on any thread count).
  double cc = 0, dd = 0;
  for (int r = 0; r < NW; ++r) {
    const double *c = cv[r].data.data(), *wf = w_force[r].data.data();
    const std::uint8_t* fixed = k.rot_fixed[r].data();
    auto c2 = [&](std::size_t i) MPAPIC_INLINE { return fixed[i] ? 0.0 : c[i] * c[i]; };
    auto d2 = [&](std::size_t i) MPAPIC_INLINE {
      const double d = c[i] - 2 * wf[i];
      return fixed[i] ? 0.0 : d * d;
    };
    auto c2_4 = [&](std::size_t i) MPAPIC_INLINE { return Lanes4{c2(i), c2(i + 1), c2(i + 2), c2(i + 3)}; };
    auto d2_4 = [&](std::size_t i) MPAPIC_INLINE { return Lanes4{d2(i), d2(i + 1), d2(i + 2), d2(i + 3)}; };
    cc += cg_vector::blocked_sum(cv[r].size(), c2_4, c2);
    dd += cg_vector::blocked_sum(cv[r].size(), d2_4, d2);
  }
  const double per_unit = 0.5 * nt * dt * std::pow(g.h, Dim);
  budget.injection = per_unit * cc;
  budget.dissipation = per_unit * dd;
  FaceVelocity<Dim>& cw = ws.curl_w;
  curl_of_microrotation<Dim>(g, w_force, cw);
  for (int a = 0; a < Dim; ++a) {
    const auto count = static_cast<long>(v[a].size());
#pragma omp parallel for schedule(static)
    for (long l = 0; l < count; ++l)
      if (!k.face_fixed[a][l]) v[a].data[l] += dt * nt * cw[a].data[l];
  }
  std::swap(w, w_new);  // the old w's arrays are the next call's w_new
  return budget;
}

// The seed's literal form on particles, before P2G: curl v from the APIC rows C_p, curl w
// from G_p. Velocity channels 0..Dim-1, microrotation channels Dim..Dim+NW-1.
template <int Dim>
void exchange_on_particles(const MicropolarSpec& mp, double dt, std::vector<Particle<Dim>>& particles) {
  constexpr int NW = MicropolarLayout<Dim>::rotation_components;
  const double nt = mp.nu_t, th = mp.theta;
#pragma omp parallel for schedule(static)
  for (std::size_t pi = 0; pi < particles.size(); ++pi) {
    auto& p = particles[pi];
    std::array<double, NW> cv{};
    for (int r = 0; r < NW; ++r)
      for (int b = 0; b < Dim; ++b)
        for (int cc = 0; cc < Dim; ++cc) cv[r] += levi_civita(rotation_axis<Dim>(r), b, cc) * p.c[cc][b];
    std::array<double, Dim> cw{};
    for (int a = 0; a < Dim; ++a)
      for (int b = 0; b < Dim; ++b)
        for (int r = 0; r < NW; ++r) cw[a] += levi_civita(a, b, rotation_axis<Dim>(r)) * p.c[Dim + r][b];
    for (int a = 0; a < Dim; ++a) p.q[a] += dt * nt * cw[a];
    for (int r = 0; r < NW; ++r) {
      double& wr = p.q[Dim + r];
      if (mp.scheme == ExchangeScheme::explicit_euler) wr += dt * nt / th * (cv[r] - 2 * wr);
      else wr = (th * wr + dt * nt * cv[r]) / (th + 2 * dt * nt);
    }
  }
}

}  // namespace mpapic
