#pragma once
// Case-file text for tests: the periodic box, the 3D Taylor-Green vortex and the 2D channel, written as
// TOML so they go through the same parser and validation as the shipped cases.
#include <sstream>
#include <string>

namespace mpapic::test_support {

// The [domain] table of the periodic box [0, 2 pi]^Dim with n cells per axis.
inline std::string periodic_box(int dim, int n) {
  std::ostringstream s;
  s.precision(17);
  const double L = 6.283185307179586;
  s << "[domain]\ndim = " << dim << "\nsize = [" << L << ", " << L;
  if (dim == 3) s << ", " << L;
  s << "]\ncells = [" << n << ", " << n << (dim == 3 ? ", " + std::to_string(n) : "") << "]\n"
    << "boundary = { x_min = \"periodic\", x_max = \"periodic\", y_min = \"periodic\", y_max = \"periodic\""
    << (dim == 3 ? ", z_min = \"periodic\", z_max = \"periodic\"" : "") << " }\n";
  return s.str();
}

// The 3D Taylor-Green vortex (initial.type = "taylor_green_vortex") at amplitude V0 on the
// n^3 periodic cube, nu = 1/1600 (Re 1600 for V0 = 1), t = 0..end.
inline std::string taylor_green_vortex(int n, double velocity = 1.0, double end = 20.0) {
  std::ostringstream s;
  s.precision(17);
  s << periodic_box(3, n) << "[fluid]\nnu = 0.000625\n[time]\nend = " << end << "\noutput_interval = " << end / 4
    << "\n[initial]\ntype = \"taylor_green_vortex\"\nvelocity = " << velocity << "\n";
  return s.str();
}

// channel_2d's geometry (Schaefer-Turek 2D-2: 2.2 x 0.41, the disc "cylinder" of D = 0.1 at
// (0.2, 0.2)) at h = 0.01, a parabolic inflow of peak max_velocity; `reference` the
// obstacle's reference table, e.g. "{ velocity = 1.0, length = 0.1 }".
inline std::string channel_2d(double max_velocity, const std::string& reference) {
  std::ostringstream s;
  s.precision(17);
  s << "[domain]\ndim = 2\nsize = [2.2, 0.41]\ncells = [220, 41]\n"
    << "boundary = { x_min = \"inflow\", x_max = \"outflow\", y_min = \"no-slip\", y_max = \"no-slip\" }\n"
    << "[inflow]\nprofile = \"parabolic\"\nmax_velocity = " << max_velocity << "\n[time]\nend = 10.0\noutput_interval = 0.1\n"
    << "[[obstacle]]\nname = \"cylinder\"\nshape = \"disc\"\ncenter = [0.2, 0.2]\nradius = 0.05\nreference = " << reference
    << "\n";
  return s.str();
}

}  // namespace mpapic::test_support
