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

// forces.csv's first lines: one '#' line per obstacle stating the scale of its c_D and c_L
// (U, L, A, rho and where U came from), then the header line of `columns` (which the
// readers find their columns in by name; '#' lines are comments to them).
std::string forces_csv_head(const Case& c, const std::vector<std::string>& columns);

// The forces.csv values of one obstacle, in the order of forces_csv_columns
// (time_series_csv.hpp): f_x, f_y[, f_z], c_D, c_L.
void append_force_values(std::vector<double>& row, const Case& c, const ObstacleSpec& o, const Vec3d& force);

// The APIC solver's two measurements of the same force under their own names, after all
// shared columns (which carry the one apic.force selects): <o>_cd_cv, <o>_cl_cv from the
// momentum balance of a box around the body (solver/control_volume_force.md), <o>_cd_surface,
// <o>_cl_surface from the cut cells' pressure and the viscous wall links. Readers find
// columns by name.
std::vector<std::string> apic_force_columns(const Case& c);
// Their values for obstacle o: c_D, c_L of each force (the same scale as the shared columns).
void append_apic_force_values(std::vector<double>& row, const Case& c, const ObstacleSpec& o,
                              const Vec3d& control_volume, const Vec3d& surface);

}  // namespace mpapic
