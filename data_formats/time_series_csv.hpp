#pragma once
// probes.csv and forces.csv: a header line "time,<name>,<name>,..." and one row of numbers
// per sample. Both solvers write them through the functions below, so the columns are
// defined here once (force_coefficients.hpp has the c_D, c_L that forces.csv holds).

#include <filesystem>
#include <string>
#include <vector>

#include "data_formats/case_file.hpp"

namespace mpapic {

struct TimeSeriesTable {
  std::vector<std::string> columns;          // without "time"
  std::vector<double> time;
  std::vector<std::vector<double>> values;   // values[column][sample]
  std::string warning;  // non-empty: an unterminated last row was dropped (file:line and why)
  const std::vector<double>* find(const std::string& column) const;
};

// Throws std::runtime_error "file:line: ..." on a bad header, a short row or a non-number.
// The rows are appended while a run goes: a last row without its line end is a row cut
// by a killed writer, dropped with `warning` set; any complete row must be well formed.
TimeSeriesTable read_time_series_csv(const std::filesystem::path& file);

// The columns after "time". forces.csv: per obstacle <o>_fx, <o>_fy[, <o>_fz], <o>_cd,
// <o>_cl. probes.csv: per probe <p>_ux, <p>_uy[, <p>_uz], <p>_p, then with_microrotation
// (the APIC solver; OpenFOAM has none) <p>_wz in 2D, <p>_wx, <p>_wy, <p>_wz in 3D.
std::vector<std::string> forces_csv_columns(const Case& c);
std::vector<std::string> probes_csv_columns(const Case& c, bool with_microrotation);
// "time,<columns>\n"
std::string csv_header_line(const std::vector<std::string>& columns);
// "<time>,<value>,...\n", each number in the shortest form that reads back as the same
// double (nan and inf as such: a blown-up run's last rows stay readable).
std::string csv_row_line(double time, const std::vector<double>& values);

}  // namespace mpapic
