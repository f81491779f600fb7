#include "data_formats/force_coefficients.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "data_formats/time_series_csv.hpp"

namespace mpapic {

double reference_area(const Case& c, const ObstacleSpec& o) {
  const double L = o.reference_length;
  if (c.domain.dim == 2) return L;
  switch (o.shape) {
    case ObstacleShape::sphere:
      return std::numbers::pi * L * L / 4;
    case ObstacleShape::cylinder: {
      // The cylinder spans the domain along its axis (case_file.md).
      double span = 0;
      for (int a = 0; a < 3; ++a) span += std::abs(o.axis[a]) * c.domain.size[a];
      return L * span;
    }
    case ObstacleShape::box:
      return L * o.size[2];
    case ObstacleShape::disc:
      break;  // 2D only (load_case refuses a disc in 3D)
  }
  return L * L;
}

ForceCoefficients force_coefficients(const Case& c, const ObstacleSpec& o, const Vec3d& force) {
  const double q = 0.5 * c.fluid.density * o.reference_velocity * o.reference_velocity * reference_area(c, o);
  return {force[0] / q, force[1] / q};
}

std::string forces_csv_head(const Case& c, const std::vector<std::string>& columns) {
  std::ostringstream s;
  s.precision(12);
  for (const auto& o : c.obstacles)
    s << "# " << o.name << ": c_D, c_L = 2 F / (rho U^2 A) with U = " << o.reference_velocity << " ("
      << (o.reference_velocity_given ? "obstacle.reference.velocity" : c.inflow.given ? "the inflow's mean" : "default")
      << "), L = " << o.reference_length << ", A = " << reference_area(c, o) << ", rho = " << c.fluid.density << "\n";
  return s.str() + csv_header_line(columns);
}

void append_force_values(std::vector<double>& row, const Case& c, const ObstacleSpec& o, const Vec3d& force) {
  for (int a = 0; a < c.domain.dim; ++a) row.push_back(force[a]);
  const ForceCoefficients k = force_coefficients(c, o, force);
  row.push_back(k.drag);
  row.push_back(k.lift);
}

std::vector<std::string> apic_force_columns(const Case& c) {
  std::vector<std::string> cols;
  for (const auto& o : c.obstacles)
    for (const char* kind : {"_cv", "_surface"}) {
      cols.push_back(o.name + "_cd" + kind);
      cols.push_back(o.name + "_cl" + kind);
    }
  return cols;
}

void append_apic_force_values(std::vector<double>& row, const Case& c, const ObstacleSpec& o,
                              const Vec3d& control_volume, const Vec3d& surface) {
  for (const Vec3d& f : {control_volume, surface}) {
    const ForceCoefficients k = force_coefficients(c, o, f);
    row.push_back(k.drag);
    row.push_back(k.lift);
  }
}

}  // namespace mpapic
