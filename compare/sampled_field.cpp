#include "compare/sampled_field.hpp"

#include <stdexcept>

#include "data_formats/case_geometry.hpp"

namespace mpapic::compare {

std::array<double, 3> SampleGrid::point(std::size_t p) const {
  std::size_t i = p % n[0], j = (p / n[0]) % n[1], k = p / (std::size_t(n[0]) * n[1]);
  return {origin[0] + i * h, origin[1] + j * h, origin[2] + k * h};
}

SampleGrid sample_grid(const DomainSpec& d) {
  SampleGrid g;
  g.dim = d.dim;
  g.h = d.h();
  for (int a = 0; a < 3; ++a) {
    g.n[a] = a < d.dim ? d.cells[a] : 1;
    g.origin[a] = a < d.dim ? d.origin[a] + 0.5 * g.h : d.origin[a];
    g.periodic[a] = d.periodic(a);
  }
  g.side = d.boundary;
  return g;
}

std::vector<std::uint8_t> case_fluid_mask(const Case& c) {
  SampleGrid g = sample_grid(c.domain);
  std::vector<std::uint8_t> m(g.size());
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) m[g.index(i, j, k)] = fluid_cell(c, {i, j, k}) ? 1 : 0;
  return m;
}

SampledFrame interpolate_in_time(const SampledFrame& a, const SampledFrame& b, double t) {
  if (a.velocity.size() != b.velocity.size() || a.microrotation.size() != b.microrotation.size())
    throw std::runtime_error("interpolate_in_time: frames on different grids");
  double s = (b.time == a.time) ? 0.0 : (t - a.time) / (b.time - a.time);
  SampledFrame f;
  f.time = t;
  auto lerp = [s](const std::vector<double>& x, const std::vector<double>& y) {
    std::vector<double> r(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) r[i] = (1 - s) * x[i] + s * y[i];
    return r;
  };
  f.velocity = lerp(a.velocity, b.velocity);
  f.microrotation = lerp(a.microrotation, b.microrotation);
  f.valid.resize(a.valid.size());
  for (std::size_t i = 0; i < a.valid.size(); ++i) f.valid[i] = a.valid[i] && b.valid[i];
  return f;
}

}  // namespace mpapic::compare
