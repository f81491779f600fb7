#pragma once
// One Fourier mode of the micropolar exchange on the periodic 2D MAC grid, and the exact
// solution of its amplitude ODE (solver/implicit_exchange.md "Fourier modes").
// Stream function psi = sin(kx x) sin(ky y) on nodes; v = a curl_h psi on faces, w = b psi:
//   a' = -nu_v k^2 a + nu_t b,   Theta b' = nu_t k^2 a - (2 nu_t + gamma k^2) b,
// k^2 = (4/h^2)(sin^2(kx h/2) + sin^2(ky h/2)), exactly (the mode is a discrete eigenfunction
// of curl curl, of the face and of the node Laplacian).
#include <array>
#include <cmath>

#include "solver/mimetic_curl.hpp"

namespace mpapic::modes {

using Mat2 = std::array<std::array<double, 2>, 2>;

inline double modified_k2(double kx, double ky, double h) {
  return 4 / (h * h) * (std::pow(std::sin(kx * h / 2), 2) + std::pow(std::sin(ky * h / 2), 2));
}

// d/dt (a, b) = A (a, b).
inline Mat2 amplitude_matrix(double nu_v, double nu_t, double theta, double gamma, double k2) {
  return {{{-nu_v * k2, nu_t}, {nu_t * k2 / theta, -(2 * nu_t + gamma * k2) / theta}}};
}

// Eigenvalues (real: A is similar to a symmetric matrix), larger first.
inline std::array<double, 2> eigenvalues(const Mat2& A) {
  const double m = 0.5 * (A[0][0] + A[1][1]), d = std::sqrt(0.25 * (A[0][0] - A[1][1]) * (A[0][0] - A[1][1]) + A[0][1] * A[1][0]);
  return {m + d, m - d};
}

// Eigenvector (a, b) of eigenvalue l: A01 b = (l - A00) a.
inline std::array<double, 2> eigenvector(const Mat2& A, double l) { return {A[0][1], l - A[0][0]}; }

// exp(t A) x by Sylvester's formula with the two real eigenvalues.
inline std::array<double, 2> evolve(const Mat2& A, std::array<double, 2> x, double t) {
  const auto l = eigenvalues(A);
  const double e1 = std::exp(l[0] * t), e2 = std::exp(l[1] * t), dl = l[0] - l[1];
  std::array<double, 2> y{};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const double id = i == j ? 1.0 : 0.0;
      y[i] += (e1 * (A[i][j] - l[1] * id) - e2 * (A[i][j] - l[0] * id)) / dl * x[j];
    }
  return y;
}

// psi on the grid's nodes and its curl on faces; amplitudes of fields by least squares.
struct ModeShape {
  Microrotation<2> psi;
  FaceVelocity<2> curl_psi;
  ModeShape(const GridShape<2>& g, double kx, double ky) : psi(make_microrotation<2>(g)), curl_psi(make_face_velocity<2>(g)) {
    for (std::size_t l = 0; l < psi[0].size(); ++l) {
      const auto x = g.position(psi[0].stagger, GridShape<2>::unlinear(psi[0].dims, l));
      psi[0].data[l] = std::sin(kx * x[0]) * std::sin(ky * x[1]);
    }
    curl_of_microrotation<2>(g, psi, curl_psi);
  }
  void set(double a, double b, FaceVelocity<2>& v, Microrotation<2>& w) const {
    for (int d = 0; d < 2; ++d)
      for (std::size_t l = 0; l < v[d].size(); ++l) v[d].data[l] = a * curl_psi[d].data[l];
    for (std::size_t l = 0; l < w[0].size(); ++l) w[0].data[l] = b * psi[0].data[l];
  }
  std::array<double, 2> amplitudes(const FaceVelocity<2>& v, const Microrotation<2>& w) const {
    double va = 0, ss = 0, wb = 0, pp = 0;
    for (int d = 0; d < 2; ++d)
      for (std::size_t l = 0; l < v[d].size(); ++l) {
        va += v[d].data[l] * curl_psi[d].data[l];
        ss += curl_psi[d].data[l] * curl_psi[d].data[l];
      }
    for (std::size_t l = 0; l < w[0].size(); ++l) {
      wb += w[0].data[l] * psi[0].data[l];
      pp += psi[0].data[l] * psi[0].data[l];
    }
    return {va / ss, wb / pp};
  }
};

}  // namespace mpapic::modes
