#pragma once
// The comparison grid (the case grid's cell centres) and one run's fields sampled on it.
// Every run, APIC or OpenFOAM, becomes a SampledFrame before anything is measured.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "data_formats/case_file.hpp"

namespace mpapic::compare {

struct SampleGrid {
  int dim = 2;
  std::array<int, 3> n{1, 1, 1};           // points per axis (unused axes 1)
  std::array<double, 3> origin{0, 0, 0};   // first cell centre
  double h = 1.0;
  std::array<bool, 3> periodic{false, false, false};
  // The case's side types (index 2 axis + max, data_formats/case_file.hpp's order): a
  // free-slip side lies h/2 beyond the last point and velocity_gradient differentiates
  // through its mirror ghost. Hand-built grids default to outflow (no condition assumed:
  // one-sided differences); a grid_window keeps them only on the sides it reaches.
  std::array<SideType, 6> side{SideType::outflow, SideType::outflow, SideType::outflow,
                               SideType::outflow, SideType::outflow, SideType::outflow};

  std::size_t size() const { return std::size_t(n[0]) * n[1] * n[2]; }
  std::size_t index(int i, int j, int k) const { return (std::size_t(k) * n[1] + j) * n[0] + i; }
  std::array<double, 3> point(std::size_t p) const;
  double length(int axis) const { return n[axis] * h; }
};

SampleGrid sample_grid(const DomainSpec& d);
// 1 where the case says the cell is fluid (the shared fluid_cell rule), 0 in solids.
std::vector<std::uint8_t> case_fluid_mask(const Case& c);

struct SampledFrame {
  double time = 0.0;
  std::vector<double> velocity;        // 3 per point, x fastest
  std::vector<double> microrotation;   // 3 per point, or empty (OpenFOAM)
  std::vector<std::uint8_t> valid;     // 0: masked (solid, outside the mesh)
};

// Linear interpolation in time between two frames of one run; a point is valid only
// where both are.
SampledFrame interpolate_in_time(const SampledFrame& a, const SampledFrame& b, double t);

}  // namespace mpapic::compare
