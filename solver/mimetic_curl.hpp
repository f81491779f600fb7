#pragma once
// The two mimetic curls of the MAC grid (derivation: solver/mimetic_curl.md).
//   curl v: face velocities -> microrotation locations (2D nodes, 3D edges)
//   curl w: microrotation   -> faces
// With periodic axes <curl v, w>_rot = <v, curl w>_faces (sums times h^Dim) and
// div(curl w) = 0 exactly, so the micropolar force adds no divergence.
// Next to a non-periodic side, curl v needs the tangential velocity one half cell beyond
// the wall: the ghost of the side's condition (no-slip: 2 u_wall - u, slip: u).

#include <algorithm>
#include <array>
#include <cstddef>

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

// Component r of curl v at sample c of its array: the side's ghost or the periodic wrap
// where a neighbour lies beyond the array (the general path of curl_of_velocity).
template <int Dim>
double curl_of_velocity_at(const GridShape<Dim>& g, const SideConditions<Dim>& sides, const FaceVelocity<Dim>& v,
                           int r, const Index<Dim>& c) {
  const int ax = rotation_axis<Dim>(r);
  double sum = 0;
  for (int b = 0; b < Dim; ++b)
    for (int cc = 0; cc < Dim; ++cc) {
      const int e = levi_civita(ax, b, cc);
      if (e == 0) continue;
      Index<Dim> lo = c;
      lo[b] -= 1;
      sum += e * (face_value_or_ghost<Dim>(g, sides, v[cc], cc, c, b) - face_value_or_ghost<Dim>(g, sides, v[cc], cc, lo, b));
    }
  return sum / g.h;
}

// Component a of curl w at face c, wrapped on periodic axes (the general path of
// curl_of_microrotation).
template <int Dim>
double curl_of_microrotation_at(const GridShape<Dim>& g, const Microrotation<Dim>& w, int a, const Index<Dim>& c) {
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
  return sum / g.h;
}

// The samples of `dims` row by row along x, rows in parallel: row(c, first) with c the row's
// first sample (c[0] = 0) and first its linear index.
template <int Dim, class Row>
void for_each_sample_row(const Index<Dim>& dims, Row&& row) {
  const auto n0 = static_cast<std::size_t>(dims[0]);
  const auto rows = static_cast<long>(GridShape<Dim>::count(dims) / n0);
#pragma omp parallel for schedule(static)
  for (long r = 0; r < rows; ++r) {
    const std::size_t first = static_cast<std::size_t>(r) * n0;
    row(GridShape<Dim>::unlinear(dims, first), first);
  }
}

// One component of a discrete curl: one or two differences e_k (q_k(upper) - q_k(lower)) of
// arrays q_k along axes b_k, in the order of the sums; upper and lower are c and c - e_b (curl v,
// hi = 0) or c + e_b and c (curl w, hi = 1). Where every difference reads inside its array
// without a ghost or a wrap, the fast loop computes the general path's arithmetic to the bit;
// a row runs the general path only on the x samples where it must.
template <int Dim>
struct CurlRow {
  const StaggeredField<Dim>* q[2]{};
  int b[2]{};
  double e[2]{};
  int terms = 0;
  int hi = 0;

  void add(const StaggeredField<Dim>* f, int axis, int sign) {
    q[terms] = f;
    b[terms] = axis;
    e[terms] = sign;
    ++terms;
  }

  // The range [x0, x1) of row c where every difference is interior, and each array's index
  // of the row's sample 0.
  void range(const Index<Dim>& c, int n0, int& x0, int& x1, std::size_t (&base)[2]) const {
    x0 = 0;
    x1 = n0;
    for (int k = 0; k < terms; ++k) {
      const StaggeredField<Dim>& f = *q[k];
      if (b[k] == 0) {
        if (hi) x1 = std::min(x1, f.dims[0] - 1);
        else x0 = std::max(x0, 1);
      }
      x1 = std::min(x1, f.dims[0]);
      base[k] = 0;
      std::size_t stride = static_cast<std::size_t>(f.dims[0]);
      for (int a = 1; a < Dim; ++a) {
        const bool inside = c[a] < f.dims[a] && (a != b[k] || (hi ? c[a] + 1 < f.dims[a] : c[a] >= 1));
        if (!inside) x1 = 0;
        base[k] += static_cast<std::size_t>(c[a]) * stride;
        stride *= static_cast<std::size_t>(f.dims[a]);
      }
    }
  }
  std::size_t stride(int k) const {
    std::size_t s = 1;
    for (int a = 0; a < b[k]; ++a) s *= static_cast<std::size_t>(q[k]->dims[a]);
    return s;
  }
};

// One curl component into o: the fast loop on each row's interior, general(c) elsewhere.
template <int Dim, class General>
void curl_component(const CurlRow<Dim>& t, double h, StaggeredField<Dim>& o, General&& general) {
  const int last = t.terms - 1;  // a single difference reads its array twice
  const std::size_t s[2] = {t.stride(0), t.stride(last)};
  const double* d[2] = {t.q[0]->data.data(), t.q[last]->data.data()};
  for_each_sample_row<Dim>(o.dims, [&](Index<Dim> c, std::size_t first) {
    int x0, x1;
    std::size_t base[2] = {0, 0};
    t.range(c, o.dims[0], x0, x1, base);
    if (x1 <= x0) x0 = x1 = o.dims[0];
    double* out = o.data.data() + first;
    for (int i = 0; i < x0; ++i) {
      c[0] = i;
      out[i] = general(c);
    }
    // The difference's upper sample l + up, lower l - down.
    const std::size_t up[2] = {t.hi ? s[0] : 0, t.hi ? s[1] : 0}, down[2] = {t.hi ? 0 : s[0], t.hi ? 0 : s[1]};
    if (t.terms == 2) {
      for (int i = x0; i < x1; ++i) {
        const std::size_t l0 = base[0] + static_cast<std::size_t>(i), l1 = base[1] + static_cast<std::size_t>(i);
        double sum = 0;
        sum += t.e[0] * (d[0][l0 + up[0]] - d[0][l0 - down[0]]);
        sum += t.e[1] * (d[1][l1 + up[1]] - d[1][l1 - down[1]]);
        out[i] = sum / h;
      }
    } else {
      for (int i = x0; i < x1; ++i) {
        const std::size_t l0 = base[0] + static_cast<std::size_t>(i);
        double sum = 0;
        sum += t.e[0] * (d[0][l0 + up[0]] - d[0][l0 - down[0]]);
        out[i] = sum / h;
      }
    }
    for (int i = x1; i < o.dims[0]; ++i) {
      c[0] = i;
      out[i] = general(c);
    }
  });
}

// (curl v) at every microrotation location.
template <int Dim>
void curl_of_velocity(const GridShape<Dim>& g, const SideConditions<Dim>& sides, const FaceVelocity<Dim>& v,
                      Microrotation<Dim>& out) {
  for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r) {
    const int ax = rotation_axis<Dim>(r);
    CurlRow<Dim> t;
    t.hi = 0;
    for (int b = 0; b < Dim; ++b)
      for (int cc = 0; cc < Dim; ++cc)
        if (const int e = levi_civita(ax, b, cc); e != 0) t.add(&v[cc], b, e);
    curl_component<Dim>(t, g.h, out[r], [&](const Index<Dim>& c) { return curl_of_velocity_at<Dim>(g, sides, v, r, c); });
  }
}

// (curl w) at every face.
template <int Dim>
void curl_of_microrotation(const GridShape<Dim>& g, const Microrotation<Dim>& w, FaceVelocity<Dim>& out) {
  for (int a = 0; a < Dim; ++a) {
    CurlRow<Dim> t;
    t.hi = 1;
    for (int b = 0; b < Dim; ++b)
      for (int r = 0; r < MicropolarLayout<Dim>::rotation_components; ++r)
        if (const int e = levi_civita(a, b, rotation_axis<Dim>(r)); e != 0) t.add(&w[r], b, e);
    curl_component<Dim>(t, g.h, out[a], [&](const Index<Dim>& c) { return curl_of_microrotation_at<Dim>(g, w, a, c); });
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
