#pragma once
// The two mimetic curls of the MAC grid (derivation: solver/mimetic_curl.md).
//   curl v: face velocities -> microrotation locations (2D nodes, 3D edges)
//   curl w: microrotation   -> faces
// With periodic axes <curl v, w>_rot = <v, curl w>_faces (sums times h^Dim) and
// div(curl w) = 0 exactly, so the micropolar force adds no divergence.
// Next to a non-periodic side, curl v needs the tangential velocity one half cell beyond
// the wall: the ghost of the side's condition (no-slip: 2 u_wall - u, slip: u).

#include <array>

#include "data_formats/case_file.hpp"
#include "solver/mac_grid.hpp"
#include "solver/particles.hpp"

namespace mpapic {

// Per-side conditions the grid operators need for ghost values.
template <int Dim>
struct SideConditions {
  std::array<SideType, 2 * Dim> type{};
  std::array<std::array<double, 3>, 2 * Dim> wall_velocity{};
  static SideConditions periodic_box() {
    SideConditions s;
    s.type.fill(SideType::periodic);
    return s;
  }
};

inline int levi_civita(int i, int j, int k) {
  if (i == j || j == k || i == k) return 0;
  return ((j - i + 3) % 3 == 1) ? 1 : -1;
}

// Axis (0..2) of rotation component r: 2D carries only z.
template <int Dim>
constexpr int rotation_axis(int r) { return Dim == 2 ? 2 : r; }

template <int Dim>
using FaceVelocity = std::array<StaggeredField<Dim>, Dim>;
template <int Dim>
using Microrotation = std::array<StaggeredField<Dim>, MicropolarLayout<Dim>::rotation_components>;

template <int Dim>
Microrotation<Dim> make_microrotation(const GridShape<Dim>& g, double value = 0.0) {
  Microrotation<Dim> w;
  // 2D: edge_staggering is the node staggering.
  for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r)
    w[r] = StaggeredField<Dim>(g, GridShape<Dim>::edge_staggering(r), value);
  return w;
}

template <int Dim>
FaceVelocity<Dim> make_face_velocity(const GridShape<Dim>& g, double value = 0.0) {
  FaceVelocity<Dim> v;
  for (int a = 0; a < Dim; ++a) v[a] = StaggeredField<Dim>(g, GridShape<Dim>::face_staggering(a), value);
  return v;
}

// Face value of component cc at index i that may lie one step outside along axis b
// (wrapped on periodic axes, the side's ghost otherwise).
template <int Dim>
double face_value_or_ghost(const GridShape<Dim>& g, const SideConditions<Dim>& sides,
                           const StaggeredField<Dim>& f, int cc, Index<Dim> i, int b) {
  if (g.periodic[b]) {
    if (i[b] < 0) i[b] += g.n[b];
    if (i[b] >= f.dims[b]) i[b] -= f.dims[b];
    return f(i);
  }
  bool max_side = i[b] >= f.dims[b];
  if (i[b] >= 0 && !max_side) return f(i);
  i[b] = max_side ? f.dims[b] - 1 : 0;
  const double inner = f(i);
  const int side = 2 * b + (max_side ? 1 : 0);
  switch (sides.type[side]) {
    case SideType::no_slip: return 2.0 * sides.wall_velocity[side][cc] - inner;
    case SideType::inflow: return -inner;  // inflow is normal: tangential 0 on the side
    default: return inner;                 // free-slip, outflow: zero normal gradient
  }
}

// (curl v) at every microrotation location.
template <int Dim>
void curl_of_velocity(const GridShape<Dim>& g, const SideConditions<Dim>& sides, const FaceVelocity<Dim>& v,
                      Microrotation<Dim>& out) {
  for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r) {
    const int ax = rotation_axis<Dim>(r);
    StaggeredField<Dim>& o = out[r];
    const long count = static_cast<long>(o.size());
#pragma omp parallel for schedule(static)
    for (long l = 0; l < count; ++l) {
      const Index<Dim> c = GridShape<Dim>::unlinear(o.dims, static_cast<std::size_t>(l));
      double sum = 0;
      for (int b = 0; b < Dim; ++b)
        for (int cc = 0; cc < Dim; ++cc) {
          const int e = levi_civita(ax, b, cc);
          if (e == 0) continue;
          Index<Dim> lo = c;
          lo[b] -= 1;
          sum += e * (face_value_or_ghost<Dim>(g, sides, v[cc], cc, c, b) - face_value_or_ghost<Dim>(g, sides, v[cc], cc, lo, b));
        }
      o.data[l] = sum / g.h;
    }
  }
}

// (curl w) at every face.
template <int Dim>
void curl_of_microrotation(const GridShape<Dim>& g, const Microrotation<Dim>& w, FaceVelocity<Dim>& out) {
  for (int a = 0; a < Dim; ++a) {
    StaggeredField<Dim>& o = out[a];
    const long count = static_cast<long>(o.size());
#pragma omp parallel for schedule(static)
    for (long l = 0; l < count; ++l) {
      const Index<Dim> c = GridShape<Dim>::unlinear(o.dims, static_cast<std::size_t>(l));
      double sum = 0;
      for (int b = 0; b < Dim; ++b)
        for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r) {
          const int e = levi_civita(a, b, rotation_axis<Dim>(r));
          if (e == 0) continue;
          Index<Dim> hi = c;
          hi[b] += 1;
          if (g.periodic[b] && hi[b] >= g.n[b]) hi[b] -= g.n[b];
          sum += e * (w[r](hi) - w[r](c));
        }
      o.data[l] = sum / g.h;
    }
  }
}

// Discrete divergence of face velocities at cell c.
template <int Dim>
double cell_divergence(const GridShape<Dim>& g, const FaceVelocity<Dim>& v, const Index<Dim>& c) {
  double d = 0;
  for (int a = 0; a < Dim; ++a) {
    Index<Dim> hi = c;
    hi[a] += 1;
    if (g.periodic[a] && hi[a] >= g.n[a]) hi[a] -= g.n[a];
    d += v[a](hi) - v[a](c);
  }
  return d / g.h;
}

}  // namespace mpapic
