#pragma once
// What a case file means at a point: initial fields, obstacle geometry and wall velocity,
// inflow profiles. The solver and the OpenFOAM generator both call these, so the two
// solvers start from the same fields and see the same solids (one rule for both).

#include <array>

#include "data_formats/case_file.hpp"

namespace mpapic {

// Initial velocity at x (3 components; z is 0 in 2D).
Vec3d initial_velocity(const Case& c, const Vec3d& x);
// Initial microrotation at x (2D: the z component carries the scalar w).
Vec3d initial_microrotation(const Case& c, const Vec3d& x);

// Signed distance to the obstacle surface: negative inside.
double obstacle_distance(const ObstacleSpec& o, int dim, const Vec3d& x);
// Smallest signed distance over all obstacles (+inf without obstacles).
double solid_distance(const Case& c, const Vec3d& x);
// Rigid velocity of the obstacle surface at x: Omega axis x (x - centre).
Vec3d obstacle_velocity(const ObstacleSpec& o, const Vec3d& x);

// Centre of cell (i, j, k) of the case grid.
Vec3d cell_center(const DomainSpec& d, const std::array<int, 3>& cell);
// The fluid-cell rule shared by the solver's voxel solids, its output mask and the
// OpenFOAM matched mesh: a cell is fluid when its centre lies outside every obstacle.
bool fluid_cell(const Case& c, const std::array<int, 3>& cell);

// Inflow velocity at x on side `side` (index into side_names), pointing into the domain.
Vec3d inflow_velocity(const Case& c, int side, const Vec3d& x);
// The mean of inflow_velocity's speed over the inflow side: inflow.max_velocity, times
// (2/3)^(dim-1) for the parabolic profile (4 s (1 - s) averages 2/3 over each transverse
// axis). The default reference velocity of the force coefficients.
double inflow_mean_speed(const Case& c);

}  // namespace mpapic
