#pragma once
// Small case files for the solver tests, written as TOML so they go through the same
// parser and validation as the shipped cases.
#include <sstream>
#include <string>
#include <vector>

#include <cmath>

#include "data_formats/case_file.hpp"
#include "solver/simulation.hpp"
#include "tests/support/case_text.hpp"

namespace mpapic::test_cases {

using test_support::periodic_box;  // [0, 2 pi]^Dim, n cells per axis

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

struct Amplitudes { double a, b; };

// Taylor-Green A and B by least squares against the exact shapes on faces and nodes.
inline Amplitudes fit(const Simulation<2>& s) {
  const auto& g = s.grid();
  double va = 0, vv = 0, wb = 0, ww = 0;
  for (int c = 0; c < 2; ++c) {
    const auto& f = s.velocity()[c];
    for (std::size_t l = 0; l < f.size(); ++l) {
      const auto x = g.position(f.stagger, GridShape<2>::unlinear(f.dims, l));
      const double shape = c == 0 ? std::sin(x[0]) * std::cos(x[1]) : -std::cos(x[0]) * std::sin(x[1]);
      va += f.data[l] * shape;
      vv += shape * shape;
    }
  }
  const auto& w = s.microrotation()[0];
  for (std::size_t l = 0; l < w.size(); ++l) {
    const auto x = g.position(w.stagger, GridShape<2>::unlinear(w.dims, l));
    const double shape = std::sin(x[0]) * std::sin(x[1]);
    wb += w.data[l] * shape;
    ww += shape * shape;
  }
  return {va / vv, wb / ww};
}

}  // namespace mpapic::test_cases
