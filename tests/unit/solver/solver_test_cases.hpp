#pragma once
// Small case files for the solver tests, written as TOML so they go through the same
// parser and validation as the shipped cases.
#include <sstream>
#include <string>
#include <vector>

#include "data_formats/case_file.hpp"

namespace mpapic::test_cases {

// Periodic box [0, 2 pi]^Dim with n cells per axis.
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

// Micropolar Taylor-Green vortex on a periodic box.
inline Case taylor_green(int dim, int n, const std::string& model, double nu, double nu_t, double a0, double b0,
                         double end, const std::vector<std::string>& extra = {}) {
  std::ostringstream s;
  s.precision(17);
  s << "[case]\nname = \"tg_test\"\n" << periodic_box(dim, n) << "[fluid]\nnu = " << nu << "\n"
    << "[micropolar]\nmodel = \"" << model << "\"\nnu_t = " << nu_t << "\ntheta = 2.0\n"
    << "[time]\nend = " << end << "\noutput_interval = " << end << "\n"
    << "[initial]\ntype = \"taylor_green\"\nvelocity = " << a0 << "\nmicrorotation = " << b0 << "\n";
  return parse_case(s.str(), "taylor_green_test", extra);
}

}  // namespace mpapic::test_cases
