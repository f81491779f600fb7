// Checks a lid-driven cavity run against Ghia, Ghia & Shin 1982 (Re 100): u along the
// vertical centreline x = 0.5 from the last frame of RUN/fields.pvd, at the table's 17
// points, each within TOL (default 0.02). Usage: check_cavity_centreline RUN TABLE.csv [TOL]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "data_formats/grid_frame.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: check_cavity_centreline RUN TABLE.csv [TOL]\n";
    return 2;
  }
  const std::filesystem::path run = argv[1];
  const double tol = argc > 3 ? std::stod(argv[3]) : 0.02;
  const auto frames = mpapic::read_pvd(run / "fields.pvd");
  if (frames.empty()) {
    std::cerr << "no frames in " << run << "\n";
    return 2;
  }
  const mpapic::GridFrame f = mpapic::read_vti(run / frames.back().file);
  const auto* vel = f.find("velocity");
  if (!vel) {
    std::cerr << "no velocity array\n";
    return 2;
  }
  // Bilinear interpolation of the cell-centred u at (x, y); the walls hold u = 0, the lid 1.
  auto u_at = [&](double x, double y) {
    const int nx = f.cells[0], ny = f.cells[1];
    const double h = f.spacing[0];
    auto cell_u = [&](int i, int j) {
      if (j < 0) return -vel->values[3 * (i + nx * 0)];          // mirror at the bottom wall (u = 0)
      if (j >= ny) return 2.0 - vel->values[3 * (i + nx * (ny - 1))];  // lid u = 1
      return vel->values[3 * (i + nx * j)];
    };
    const double gx = (x - f.origin[0]) / h, gy = (y - f.origin[1]) / h;
    const int i = std::clamp(static_cast<int>(std::floor(gx)), 0, nx - 2);
    const int j = static_cast<int>(std::floor(gy));
    const double fx = gx - i, fy = gy - j;
    return (1 - fx) * ((1 - fy) * cell_u(i, j) + fy * cell_u(i, j + 1)) +
           fx * ((1 - fy) * cell_u(i + 1, j) + fy * cell_u(i + 1, j + 1));
  };
  std::ifstream table(argv[2]);
  std::string line;
  int failures = 0, points = 0;
  double worst = 0;
  std::printf("%8s %10s %10s %10s  (t = %g)\n", "y", "u", "Ghia", "error", frames.back().time);
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'y') continue;
    double y, u_ref;
    char comma;
    std::istringstream(line) >> y >> comma >> u_ref;
    const double u = u_at(0.5, y), err = std::abs(u - u_ref);
    worst = std::max(worst, err);
    ++points;
    if (err > tol) ++failures;
    std::printf("%8.4f %10.5f %10.5f %10.5f%s\n", y, u, u_ref, err, err > tol ? "  FAIL" : "");
  }
  std::printf("%d of %d points within %g (worst %.4f)\n", points - failures, points, tol, worst);
  return failures == 0 && points == 17 ? 0 : 1;
}
