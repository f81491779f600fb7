#pragma once
// Index arithmetic of the MAC grid, for Dim = 2 and 3.
//
// Cells are h-cubes; cell c has its centre at origin + (c + 1/2) h.
// Face values of velocity component a live at origin + (c + 1/2 - e_a/2) h: face index c
// along axis a lies between cells c - e_a and c. Non-periodic axes carry n[a] + 1 faces,
// periodic axes n[a] (face n[a] is face 0).
// Microrotation lives where the discrete curl of face velocities lives: on nodes in 2D
// (origin + c h), on edges in 3D (w_a on a-edges at origin + (c + e_a/2) h). The dims of
// those staggered arrays follow the same rule: +1 on each non-periodic axis the location
// is not centred along.

#include <array>
#include <cassert>
#include <cstddef>
#include <vector>

namespace mpapic {

template <int Dim>
using Index = std::array<int, Dim>;

// Staggering of a location: centred[a] is true where the location sits at cell centres
// along axis a (coordinate c + 1/2), false where it sits on cell boundaries (coordinate c).
template <int Dim>
using Staggering = std::array<bool, Dim>;

template <int Dim>
struct GridShape {
  Index<Dim> n{};                  // cells per axis
  double h = 1.0;                  // cell size
  std::array<double, Dim> origin{};
  std::array<bool, Dim> periodic{};

  static Staggering<Dim> cell_staggering() { Staggering<Dim> s; s.fill(true); return s; }
  static Staggering<Dim> face_staggering(int axis) { auto s = cell_staggering(); s[axis] = false; return s; }
  static Staggering<Dim> node_staggering() { Staggering<Dim> s; s.fill(false); return s; }
  // 3D: a-edges are centred along a only; in 2D the "edge" of the z-axis is the node.
  static Staggering<Dim> edge_staggering(int axis) {
    Staggering<Dim> s;
    s.fill(false);
    if constexpr (Dim == 3) s[axis] = true;
    (void)axis;
    return s;
  }

  Index<Dim> dims(const Staggering<Dim>& s) const {
    Index<Dim> d = n;
    for (int a = 0; a < Dim; ++a)
      if (!s[a] && !periodic[a]) d[a] += 1;
    return d;
  }
  std::size_t cell_count() const { return count(dims(cell_staggering())); }

  static std::size_t count(const Index<Dim>& d) {
    std::size_t c = 1;
    for (int a = 0; a < Dim; ++a) c *= static_cast<std::size_t>(d[a]);
    return c;
  }
  // Linear index, x fastest.
  static std::size_t linear(const Index<Dim>& d, const Index<Dim>& i) {
    std::size_t l = 0;
    for (int a = Dim - 1; a >= 0; --a) {
      assert(i[a] >= 0 && i[a] < d[a]);
      l = l * static_cast<std::size_t>(d[a]) + static_cast<std::size_t>(i[a]);
    }
    return l;
  }
  static Index<Dim> unlinear(const Index<Dim>& d, std::size_t l) {
    Index<Dim> i;
    for (int a = 0; a < Dim; ++a) {
      i[a] = static_cast<int>(l % static_cast<std::size_t>(d[a]));
      l /= static_cast<std::size_t>(d[a]);
    }
    return i;
  }
  // Position of staggered index i.
  std::array<double, Dim> position(const Staggering<Dim>& s, const Index<Dim>& i) const {
    std::array<double, Dim> x;
    for (int a = 0; a < Dim; ++a) x[a] = origin[a] + (i[a] + (s[a] ? 0.5 : 0.0)) * h;
    return x;
  }
};

// A scalar array on one staggered location of the grid.
template <int Dim>
struct StaggeredField {
  Staggering<Dim> stagger{};
  Index<Dim> dims{};
  std::vector<double> data;

  StaggeredField() = default;
  StaggeredField(const GridShape<Dim>& g, const Staggering<Dim>& s, double value = 0.0)
      : stagger(s), dims(g.dims(s)), data(GridShape<Dim>::count(dims), value) {}
  double& operator()(const Index<Dim>& i) { return data[GridShape<Dim>::linear(dims, i)]; }
  double operator()(const Index<Dim>& i) const { return data[GridShape<Dim>::linear(dims, i)]; }
  std::size_t size() const { return data.size(); }
};

}  // namespace mpapic
