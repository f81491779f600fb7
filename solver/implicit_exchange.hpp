#pragma once
// The coupled implicit exchange (derivation, stability, energy, guidelines:
// solver/implicit_exchange.md). On the free grid entries u = (v, w), M = diag(I, Theta I):
//   M u' = K u:   v' = -nu_m (-lap) v + nu_t curl w,
//                 Theta w' = nu_t (curl v - 2 w) - gamma (-lap) w,
// nu_m the model's micropolar viscosity (eringen: nu_t; graphics: 0; the fluid's nu stays in
// the viscosity phase). K is symmetric (the two mimetic curls are adjoint). One step solves
//   (M - tau K) u1 = M u0 + (dt - tau) K u0,   tau = dt (backward Euler), dt / 2 (Crank-Nicolson).
// gamma = 0: w is eliminated pointwise and the Schur complement
//   S = I + tau nu_m (-lap) - (tau^2 nu_t^2 / D) curl curl,  D = Theta + 2 tau nu_t,
// is solved for v: CG where M - tau K is definite, MINRES where the graphics model's growing
// mode makes it indefinite. gamma > 0: the full symmetric system, CG or MINRES likewise.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/implicit_viscosity.hpp"
#include "solver/micropolar_exchange.hpp"
#include "solver/minres.hpp"

namespace mpapic {

inline bool coupled_scheme(ExchangeScheme s) {
  return s == ExchangeScheme::implicit_euler || s == ExchangeScheme::crank_nicolson;
}

// The implicit weight tau / dt: 1 backward Euler, 1/2 Crank-Nicolson.
inline double implicit_weight(ExchangeScheme s) { return s == ExchangeScheme::crank_nicolson ? 0.5 : 1.0; }

// The model's viscosity on v that a coupled exchange carries (eringen: nu_t, graphics: 0).
inline double micropolar_viscosity(const MicropolarSpec& mp) { return mp.nu_v(0.0); }

// Viscosity left to the viscosity phase: all of nu_v, or only the fluid's nu when the
// exchange on the grid is coupled and carries the micropolar part.
inline double viscosity_phase_nu(const MicropolarSpec& mp, double nu) {
  const bool carried = mp.nu_t > 0 && mp.exchange_on == ExchangeOn::grid && coupled_scheme(mp.scheme);
  return carried ? nu : mp.nu_v(nu);
}

// Fourier mode of the exchange with k^2 = (4/h^2) sum sin^2(k_d h/2) (periodic MAC grid):
// in energy-scaled amplitudes (|k| a, sqrt(Theta) b) the mode matrix of M^-1 K is symmetric,
//   L = [[-nu_m k^2, q], [q, -(2 nu_t + gamma k^2) / Theta]],  q = nu_t |k| / sqrt(Theta),
// with real eigenvalues; nu_m = gamma = 0 gives lambda = (nu_t/Theta)(-1 +- sqrt(1 + Theta k^2)).
struct ExchangeModeRates {
  double growing = 0, decaying = 0;  // the larger and the smaller eigenvalue
};
inline ExchangeModeRates exchange_mode_rates(const MicropolarSpec& mp, double k2) {
  const double nm = micropolar_viscosity(mp), a = -nm * k2, d = -(2 * mp.nu_t + mp.gamma * k2) / mp.theta;
  const double q2 = mp.nu_t * mp.nu_t * k2 / mp.theta;
  const double mean = 0.5 * (a + d), half = std::sqrt(0.25 * (a - d) * (a - d) + q2);
  return {mean + half, mean - half};
}

// Amplification of one step of the scheme on an eigenvalue lambda (z = dt lambda):
// backward Euler 1 / (1 - z), Crank-Nicolson (1 + z/2) / (1 - z/2).
inline double coupled_amplification(ExchangeScheme s, double z) {
  const double t = implicit_weight(s);
  return (1 + (1 - t) * z) / (1 - t * z);
}

// Whether M - tau K is positive definite on every mode k^2 in [0, k2_max]: per mode
// det = (1 + tau nu_m k^2)(D + tau gamma k^2) - tau^2 nu_t^2 k^2 > 0, D = Theta + 2 tau nu_t;
// convex in k^2, so the ends and the vertex decide. Eringen: always; graphics with
// gamma = 0: iff tau^2 nu_t^2 k2_max < Theta + 2 tau nu_t.
inline bool coupled_definite(const MicropolarSpec& mp, double tau, double k2_max) {
  const double nm = micropolar_viscosity(mp), D = mp.theta + 2 * tau * mp.nu_t;
  const double c2 = tau * tau * nm * mp.gamma, c1 = tau * nm * D + tau * mp.gamma - tau * tau * mp.nu_t * mp.nu_t;
  auto det = [&](double x) { return D + c1 * x + c2 * x * x; };
  double low = std::min(det(0.0), det(k2_max));
  if (c2 > 0) {
    const double vertex = -c1 / (2 * c2);
    if (vertex > 0 && vertex < k2_max) low = std::min(low, det(vertex));
  }
  return low > 0;
}

// One coupled step. v changes on free faces, w on free rotation entries; fixed values
// (walls, solids, the wall microrotation rule applied from v(n)) hold over the step.
// viscosity: the viscosity phase's operator, needed when nu_m > 0 (it carries the solid
// links); impulse_on_solids (optional) receives the momentum the micropolar viscosity gives
// each obstacle over the step.
template <int Dim>
ExchangeBudget coupled_exchange(const GridShape<Dim>& g, const GridConstraints<Dim>& k,
                                const std::vector<ObstacleSpec>& obstacles, const MicropolarSpec& mp,
                                const ImplicitViscosity<Dim>* viscosity, double dt, double tolerance,
                                FaceVelocity<Dim>& v, Microrotation<Dim>& w,
                                std::vector<Vec3d>* impulse_on_solids = nullptr) {
  constexpr int NW = MicropolarLayout<Dim>::rotation_components;
  const double nt = mp.nu_t, th = mp.theta, gm = mp.gamma, nm = micropolar_viscosity(mp);
  const double theta_w = implicit_weight(mp.scheme), tau = theta_w * dt;
  if (nm > 0 && !viscosity) throw std::invalid_argument("coupled_exchange: the eringen model needs the viscosity operator");
  const double hd = std::pow(g.h, Dim);
  ExchangeBudget budget;

  {
    Microrotation<Dim> cv = make_microrotation<Dim>(g);
    curl_of_velocity<Dim>(g, k.sides, v, cv);
    impose_wall_microrotation(k, obstacles, mp.wall, cv, w);
  }
  const FreeEntries<Dim, Dim> free_v(k.face_fixed);
  const FreeEntries<Dim, NW> free_w(k.rot_fixed);
  SideConditions<Dim> homogeneous = k.sides;
  for (auto& wv : homogeneous.wall_velocity) wv = {0, 0, 0};

  // K on full fields, restricted to the free entries. affine: the fixed values and the walls'
  // velocities enter (the operator of the equations); otherwise its linear part on fields
  // whose fixed entries are 0.
  FaceVelocity<Dim> f_face = make_face_velocity<Dim>(g), f_lap = make_face_velocity<Dim>(g);
  Microrotation<Dim> f_rot = make_microrotation<Dim>(g), f_rlap = make_microrotation<Dim>(g);
  auto curl_v = [&](const FaceVelocity<Dim>& vv, bool affine, std::vector<double>& out) {
    curl_of_velocity<Dim>(g, affine ? k.sides : homogeneous, vv, f_rot);
    free_w.gather(f_rot, out);
  };
  auto curl_w = [&](const Microrotation<Dim>& ww, std::vector<double>& out) {
    curl_of_microrotation<Dim>(g, ww, f_face);
    free_v.gather(f_face, out);
  };
  auto lap_v = [&](const FaceVelocity<Dim>& vv, bool affine, std::vector<double>& out) {  // -lap v
    viscosity->negative_laplacian(vv, affine, f_lap);
    free_v.gather(f_lap, out);
  };
  auto lap_w = [&](const Microrotation<Dim>& ww, std::vector<double>& out) {  // -lap w
    negative_laplacian(g, ww, f_rlap);
    free_w.gather(f_rlap, out);
  };
  std::vector<double> t1, t2;
  auto apply_k = [&](const FaceVelocity<Dim>& vv, const Microrotation<Dim>& ww, bool affine, std::vector<double>& kv,
                     std::vector<double>& kw) {
    curl_w(ww, kv);
    for (double& x : kv) x *= nt;
    if (nm > 0) {
      lap_v(vv, affine, t1);
      for (std::size_t e = 0; e < kv.size(); ++e) kv[e] -= nm * t1[e];
    }
    curl_v(vv, affine, kw);
    free_w.gather(ww, t2);
    for (std::size_t e = 0; e < kw.size(); ++e) kw[e] = nt * (kw[e] - 2 * t2[e]);
    if (gm > 0) {
      lap_w(ww, t1);
      for (std::size_t e = 0; e < kw.size(); ++e) kw[e] -= gm * t1[e];
    }
  };

  // rhs = M u0 + (dt - tau) K(u0) + tau K(fixed values only), on free entries.
  std::vector<double> v0, w0, rv, rw, kv, kw;
  free_v.gather(v, v0);
  free_w.gather(w, w0);
  rv = v0;
  rw = w0;
  for (double& x : rw) x *= th;
  if (dt - tau > 0) {
    apply_k(v, w, true, kv, kw);
    for (std::size_t e = 0; e < rv.size(); ++e) rv[e] += (dt - tau) * kv[e];
    for (std::size_t e = 0; e < rw.size(); ++e) rw[e] += (dt - tau) * kw[e];
  }
  FaceVelocity<Dim> v_fixed = v;
  Microrotation<Dim> w_fixed = w;
  free_v.scatter(std::vector<double>(free_v.size(), 0.0), v_fixed);
  free_w.scatter(std::vector<double>(free_w.size(), 0.0), w_fixed);
  apply_k(v_fixed, w_fixed, true, kv, kw);
  for (std::size_t e = 0; e < rv.size(); ++e) rv[e] += tau * kv[e];
  for (std::size_t e = 0; e < rw.size(); ++e) rw[e] += tau * kw[e];

  // Linear operators on free vectors: scatter into a scratch field (whose fixed entries stay
  // 0), apply, gather.
  FaceVelocity<Dim> s_face = make_face_velocity<Dim>(g);
  Microrotation<Dim> s_rot = make_microrotation<Dim>(g);
  auto on_free = [](const auto& free, auto& scratch, auto op) {
    return [&free, &scratch, op](const std::vector<double>& x, std::vector<double>& out) {
      free.scatter(x, scratch);
      op(scratch, out);
    };
  };
  const auto cv_lin = on_free(free_v, s_face, [&](const FaceVelocity<Dim>& f, std::vector<double>& o) { curl_v(f, false, o); });
  const auto cw_lin = on_free(free_w, s_rot, curl_w);
  const auto lv_lin = on_free(free_v, s_face, [&](const FaceVelocity<Dim>& f, std::vector<double>& o) { lap_v(f, false, o); });
  const auto lw_lin = on_free(free_w, s_rot, lap_w);

  const double k2_max = 4.0 * Dim / (g.h * g.h);
  const bool definite = coupled_definite(mp, tau, k2_max);
  const double D = th + 2 * tau * nt;
  const std::size_t nv = free_v.size(), nw = free_w.size();
  std::vector<double> a1, a2;
  auto identity = [](const std::vector<double>& in, std::vector<double>& out) { out = in; };
  auto solve = [&](auto&& apply, auto&& precondition, const std::vector<double>& b, std::vector<double>& x) {
    CgResult res;
    int used = 0;
    if (definite) {
      res = conjugate_gradient(apply, precondition, b, x, tolerance, 5000);
      used = res.iterations;
    }
    if (!res.converged) {  // indefinite (or CG broke down): MINRES from where CG stopped
      res = minres(apply, precondition, b, x, tolerance, 20000);
      res.iterations += used;
    }
    return res;
  };
  std::vector<double> v1 = v0, w1 = w0;
  CgResult res;
  if (gm == 0) {
    // w1 = (rw + tau nu_t curl v1) / D;  S v1 = rv + (tau nu_t / D) curl rw.
    const double c = tau * tau * nt * nt / D;
    auto apply_s = [&](const std::vector<double>& x, std::vector<double>& out) {
      cv_lin(x, a1);
      cw_lin(a1, out);
      for (std::size_t e = 0; e < nv; ++e) out[e] = x[e] - c * out[e];
      if (nm > 0) {
        lv_lin(x, a2);
        for (std::size_t e = 0; e < nv; ++e) out[e] += tau * nm * a2[e];
      }
    };
    std::vector<double> b;
    cw_lin(rw, b);
    for (std::size_t e = 0; e < nv; ++e) b[e] = rv[e] + tau * nt / D * b[e];
    res = solve(apply_s, identity, b, v1);
    cv_lin(v1, a1);
    for (std::size_t e = 0; e < nw; ++e) w1[e] = (rw[e] + tau * nt * a1[e]) / D;
  } else {
    // The full system [v; w], preconditioned by the inverse of its (constant) block diagonal.
    const double pv = 1 + tau * nm * 2 * Dim / (g.h * g.h), pw = D + tau * gm * 2 * Dim / (g.h * g.h);
    std::vector<double> x(nv + nw), b(nv + nw), xv(nv), xw(nw);
    auto split = [&](const std::vector<double>& in) {
      std::copy(in.begin(), in.begin() + nv, xv.begin());
      std::copy(in.begin() + nv, in.end(), xw.begin());
    };
    auto apply_a = [&](const std::vector<double>& in, std::vector<double>& out) {
      out.resize(nv + nw);
      split(in);
      cw_lin(xw, a1);
      for (std::size_t e = 0; e < nv; ++e) out[e] = xv[e] - tau * nt * a1[e];
      if (nm > 0) {
        lv_lin(xv, a2);
        for (std::size_t e = 0; e < nv; ++e) out[e] += tau * nm * a2[e];
      }
      cv_lin(xv, a1);
      lw_lin(xw, a2);
      for (std::size_t e = 0; e < nw; ++e) out[nv + e] = D * xw[e] + tau * gm * a2[e] - tau * nt * a1[e];
    };
    auto block_jacobi = [&](const std::vector<double>& in, std::vector<double>& out) {
      out.resize(in.size());
      for (std::size_t e = 0; e < in.size(); ++e) out[e] = in[e] / (e < nv ? pv : pw);
    };
    std::copy(v0.begin(), v0.end(), x.begin());
    std::copy(w0.begin(), w0.end(), x.begin() + nv);
    std::copy(rv.begin(), rv.end(), b.begin());
    std::copy(rw.begin(), rw.end(), b.begin() + nv);
    res = solve(apply_a, block_jacobi, b, x);
    std::copy(x.begin(), x.begin() + nv, v1.begin());
    std::copy(x.begin() + nv, x.end(), w1.begin());
  }
  budget.iterations = res.iterations;
  budget.relative_residual = res.relative_residual;
  budget.converged = res.converged;

  // Energy: E1 - E0 = dt <u_bar, K(u_bar)> - (theta - 1/2)|u1 - u0|_M^2 with
  // u_bar = theta u1 + (1 - theta) u0. injection = (nu_t/2)|curl v_bar|^2 dt; dissipation is
  // the rest of the equations' rate, so that injection - dissipation is the equations' own
  // change and the measured change falls short of it by numerical_damping.
  FaceVelocity<Dim> v_bar = v;
  Microrotation<Dim> w_bar = w;
  {
    std::vector<double> xv(nv), xw(nw);
    for (std::size_t e = 0; e < nv; ++e) xv[e] = theta_w * v1[e] + (1 - theta_w) * v0[e];
    for (std::size_t e = 0; e < nw; ++e) xw[e] = theta_w * w1[e] + (1 - theta_w) * w0[e];
    free_v.scatter(xv, v_bar);
    free_w.scatter(xw, w_bar);
    apply_k(v_bar, w_bar, true, kv, kw);
    double rate = 0;
    for (std::size_t e = 0; e < nv; ++e) rate += xv[e] * kv[e];
    for (std::size_t e = 0; e < nw; ++e) rate += xw[e] * kw[e];
    curl_v(v_bar, true, t1);
    double c2 = 0;
    for (double c : t1) c2 += c * c;
    budget.injection = 0.5 * nt * c2 * dt * hd;
    budget.dissipation = budget.injection - rate * dt * hd;
    double du = 0;
    for (std::size_t e = 0; e < nv; ++e) du += (v1[e] - v0[e]) * (v1[e] - v0[e]);
    for (std::size_t e = 0; e < nw; ++e) du += th * (w1[e] - w0[e]) * (w1[e] - w0[e]);
    budget.numerical_damping = (theta_w - 0.5) * du * hd;
  }
  if (nm > 0 && impulse_on_solids) viscosity->add_impulse_on_solids(nm * dt, v_bar, *impulse_on_solids);
  free_v.scatter(v1, v);
  free_w.scatter(w1, w);
  return budget;
}

// The exchange on the grid for any scheme: the coupled ones here, explicit and
// semi-implicit in micropolar_exchange.hpp.
template <int Dim>
ExchangeBudget grid_exchange(const GridShape<Dim>& g, const GridConstraints<Dim>& k,
                             const std::vector<ObstacleSpec>& obstacles, const MicropolarSpec& mp,
                             const ImplicitViscosity<Dim>* viscosity, double dt, double tolerance,
                             FaceVelocity<Dim>& v, Microrotation<Dim>& w,
                             std::vector<Vec3d>* impulse_on_solids = nullptr,
                             ExchangeWorkspace<Dim>* work = nullptr) {
  if (coupled_scheme(mp.scheme))
    return coupled_exchange<Dim>(g, k, obstacles, mp, viscosity, dt, tolerance, v, w, impulse_on_solids);
  return exchange_on_grid<Dim>(g, k, obstacles, mp, dt, tolerance, v, w, work);
}

}  // namespace mpapic
