#pragma once
// The force coefficients of an obstacle, c = 2 F / (rho U^2 A): one definition for both
// solvers (solver/run_loop.cpp, openfoam_cases/foam_run.cpp), so that their forces.csv
// agree on the same force. The reference area A and why: force_coefficients.md.

#include <string>
#include <vector>

#include "data_formats/case_file.hpp"

namespace mpapic {

// A of obstacle o in case c: L in 2D (per unit depth), pi L^2 / 4 for a sphere, L times
// the span for a cylinder, L times the z edge for a box (L: obstacle.reference.length).
double reference_area(const Case& c, const ObstacleSpec& o);

struct ForceCoefficients {
  double drag = 0;  // c_D from F_x
  double lift = 0;  // c_L from F_y
};
// `force` on the obstacle: per unit depth in 2D, the whole force in 3D (density included).
ForceCoefficients force_coefficients(const Case& c, const ObstacleSpec& o, const Vec3d& force);

// The forces.csv values of one obstacle, in the order of forces_csv_columns
// (time_series_csv.hpp): f_x, f_y[, f_z], c_D, c_L.
void append_force_values(std::vector<double>& row, const Case& c, const ObstacleSpec& o, const Vec3d& force);

// The APIC solver's second measurement of the same force, from the momentum balance of a box
// around the body (solver/control_volume_force.md): columns <o>_cd_cv, <o>_cl_cv per
// obstacle, written after all shared columns; readers find columns by name.
std::vector<std::string> control_volume_force_columns(const Case& c);
// Their values for obstacle o: c_D, c_L of `force` (the same scale as the shared columns).
void append_control_volume_values(std::vector<double>& row, const Case& c, const ObstacleSpec& o, const Vec3d& force);

}  // namespace mpapic
