#pragma once
// B-spline transfer kernels, in grid units (u = position / h relative to the staggered
// location's first sample). A kernel gives the first stencil index and, per offset o,
// the weight N(u - base - o) and its derivative dN/du.
//
// APIC (Jiang et al. 2015) reconstructs the affine part as C = B D^-1 with
// D = sum_i w_ip (x_i - x_p)(x_i - x_p)^T. For the quadratic B-spline D = h^2/4 I
// everywhere; for the linear one D varies with x_p and B D^-1 = sum_i grad w_ip v_i^T.

#include <cmath>

namespace mpapic {

// floor(u) as an int for |u| < 2^31, without the libm call std::floor is without SSE4.1.
inline int floor_to_int(double u) {
  const int i = static_cast<int>(u);  // truncation
  return i - (u < static_cast<double>(i) ? 1 : 0);
}

struct LinearKernel {
  static constexpr int width = 2;
  static constexpr bool affine_from_gradient = true;
  static constexpr double inverse_d = 0.0;  // unused
  static int stencil(double u, double* w, double* dw) {
    const int b = floor_to_int(u);
    const double f = u - b;  // in [0, 1)
    w[0] = 1.0 - f;
    w[1] = f;
    dw[0] = -1.0;
    dw[1] = 1.0;
    return b;
  }
};

struct QuadraticKernel {
  static constexpr int width = 3;
  static constexpr bool affine_from_gradient = false;
  static constexpr double inverse_d = 4.0;  // D = h^2 / 4, in grid units 1/4
  static int stencil(double u, double* w, double* dw) {
    const int b = floor_to_int(u - 0.5);
    const double f = u - b;  // in [0.5, 1.5): distance to the first stencil sample
    w[0] = 0.5 * (1.5 - f) * (1.5 - f);
    w[1] = 0.75 - (f - 1.0) * (f - 1.0);
    w[2] = 0.5 * (f - 0.5) * (f - 0.5);
    dw[0] = -(1.5 - f);
    dw[1] = -2.0 * (f - 1.0);
    dw[2] = f - 0.5;
    return b;
  }
};

}  // namespace mpapic
