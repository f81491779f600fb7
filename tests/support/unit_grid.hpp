#pragma once
// The MAC grid of the unit cube for transfer tests: n cells per axis, h = 1/n, corner at
// `origin` on every axis, each axis periodic or bounded as `periodic` says.
#include <array>

#include "solver/mac_grid.hpp"

namespace mpapic::test_support {

template <int Dim>
GridShape<Dim> unit_grid(int n, double origin, const std::array<bool, Dim>& periodic) {
  GridShape<Dim> g;
  g.n.fill(n);
  g.h = 1.0 / n;
  g.origin.fill(origin);
  g.periodic = periodic;
  return g;
}

}  // namespace mpapic::test_support
