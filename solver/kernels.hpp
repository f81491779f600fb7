#pragma once
// B-spline transfer kernels, in grid units (u = position / h relative to the staggered
// location's first sample). A kernel gives the first stencil index and, per offset o,
// the weight N(u - base - o) and its derivative dN/du.
//
// APIC (Jiang et al. 2015) reconstructs the affine part as C = B D^-1 with
// D = sum_i w_ip (x_i - x_p)(x_i - x_p)^T. For the quadratic B-spline D = h^2/4 I
// everywhere; for the linear one D varies with x_p and B D^-1 = sum_i grad w_ip v_i^T.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace mpapic {

// Four doubles in one value (a GCC vector: one AVX register, or two SSE2 ones). No such
// value crosses a library boundary, so GCC's note that passing one without AVX changes the
// ABI is moot; it is silenced for the rest of every file that includes this one (template
// instantiations at the end of the file included), not only down to a pop.
#pragma GCC diagnostic ignored "-Wpsabi"
using Lanes4 = double __attribute__((vector_size(32)));
using IntLanes4 = int __attribute__((vector_size(16)));
using MaskLanes4 = long long __attribute__((vector_size(32)));  // what a Lanes4 comparison gives
inline Lanes4 load_lanes(const double* p) {
  Lanes4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store_lanes(double* p, const Lanes4& v) { std::memcpy(p, &v, sizeof v); }
inline double lane_sum(const Lanes4& v) { return (v[0] + v[1]) + (v[2] + v[3]); }

// The hot per-particle loops run through for_each_in: GCC compiles it twice, for AVX2 and
// for the baseline x86-64 (SSE2), and picks one when the program is loaded, by the CPU
// (function multiversioning). f is inlined into both (mark it MPAPIC_INLINE), so on an AVX2
// machine each Lanes4 operation is one 256-bit instruction, not two SSE2 halves. "avx2"
// does not enable FMA, so no product and sum is fused into one rounding: both versions
// compute the same bits (apic_transfer.md "Window rows").
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define MPAPIC_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#define MPAPIC_INLINE __attribute__((always_inline))
#else
#define MPAPIC_SIMD_CLONES
#define MPAPIC_INLINE
#endif
// Four values in lanes (a function: GCC 12 takes an array of Lanes4 filled lane list by lane
// list in a loop for maybe uninitialized).
MPAPIC_INLINE inline Lanes4 lanes_of(double a, double b, double c, double d) { return Lanes4{a, b, c, d}; }

template <class F>
MPAPIC_SIMD_CLONES void for_each_in(std::size_t begin, std::size_t end, F& f) {
  for (std::size_t i = begin; i < end; ++i) f(i);
}

// A node index held exactly in a double (>= 0, < 2^53) as a size_t, through the signed
// conversion: one instruction, where the unsigned one is a compare, a branch and two.
MPAPIC_INLINE inline std::size_t index_of(double exact) {
  return static_cast<std::size_t>(static_cast<std::int64_t>(exact));
}

// floor(u) as an int for |u| < 2^31, without the libm call std::floor is without SSE4.1.
inline int floor_to_int(double u) {
  const int i = static_cast<int>(u);  // truncation
  return i - (u < static_cast<double>(i) ? 1 : 0);
}
// The same per lane, as doubles (exact integers). The comparison's all-ones lanes select
// the bits of 1.0 (converting the 64-bit -1 to a double has no AVX2 instruction: four
// scalar conversions).
inline Lanes4 floor_lanes(const Lanes4& u) {
  const Lanes4 t = __builtin_convertvector(__builtin_convertvector(u, IntLanes4), Lanes4);  // truncation
  const Lanes4 one{1.0, 1.0, 1.0, 1.0};
  return t - (Lanes4)((u < t) & (MaskLanes4)one);
}

// Each kernel: first(u), the first stencil index (as a double for Lanes4), and
// weights(f, w, dw) at f = u - first; one expression for doubles and Lanes4, so a lane
// holds the bits of the scalar.
struct LinearKernel {
  static constexpr int width = 2;
  static constexpr bool affine_from_gradient = true;
  static constexpr double inverse_d = 0.0;  // unused
  static int first(double u) { return floor_to_int(u); }
  static Lanes4 first(const Lanes4& u) { return floor_lanes(u); }
  template <class T>
  static void weights(const T& f, T* w, T* dw) {  // f in [0, 1)
    w[0] = 1.0 - f;
    w[1] = f;
    dw[0] = T{} - 1.0;
    dw[1] = T{} + 1.0;
  }
  static int stencil(double u, double* w, double* dw) {
    const int b = first(u);
    weights(u - b, w, dw);
    return b;
  }
};

struct QuadraticKernel {
  static constexpr int width = 3;
  static constexpr bool affine_from_gradient = false;
  static constexpr double inverse_d = 4.0;  // D = h^2 / 4, in grid units 1/4
  static int first(double u) { return floor_to_int(u - 0.5); }
  static Lanes4 first(const Lanes4& u) { return floor_lanes(u - 0.5); }
  template <class T>
  static void weights(const T& f, T* w, T* dw) {  // f in [0.5, 1.5): distance to the first stencil sample
    w[0] = 0.5 * (1.5 - f) * (1.5 - f);
    w[1] = 0.75 - (f - 1.0) * (f - 1.0);
    w[2] = 0.5 * (f - 0.5) * (f - 0.5);
    dw[0] = -(1.5 - f);
    dw[1] = -2.0 * (f - 1.0);
    dw[2] = f - 0.5;
  }
  static int stencil(double u, double* w, double* dw) {
    const int b = first(u);
    weights(u - b, w, dw);
    return b;
  }
};

}  // namespace mpapic
