#include "compare/restriction.hpp"

#include <cmath>
#include <sstream>

#include "compare/run_inputs.hpp"

namespace mpapic::compare {

std::array<int, 3> refinement_ratio(const GridFrame& f, const SampleGrid& g, const std::filesystem::path& file) {
  std::array<int, 3> ratio{1, 1, 1};
  for (int a = 0; a < 3; ++a) {
    const char axis = "xyz"[a];
    auto fail = [&](const std::string& what) {
      throw InputError(file.string() + ": grid (" + std::to_string(f.cells[0]) + " x " + std::to_string(f.cells[1]) + " x " +
                       std::to_string(f.cells[2]) + " points) " + what);
    };
    if (a >= g.dim) {  // the 2D frame's one layer
      if (f.cells[a] != 1 || std::abs(f.origin[a] - g.origin[a]) > 1e-6 * g.h)
        fail(std::string("does not match the case grid's cell centres along ") + axis);
      continue;
    }
    const double by = g.h / f.spacing[a];
    const long r = std::lround(by);
    std::ostringstream m;
    m.precision(10);
    if (!(f.spacing[a] > 0) || r < 1 || std::abs(by - double(r)) > 1e-8 * by) {
      m << "has spacing " << f.spacing[a] << " along " << axis << ", not the case grid's h = " << g.h
        << " divided by an integer (h / spacing = " << by << "): compare restricts a finer run onto the case grid only by an "
        << "integer ratio per axis";
      fail(m.str());
    }
    // The fine cells must tile the case's cells: first centre half a fine cell inside the
    // case domain's lower side, r fine cells per case cell.
    const double lower = g.origin[a] - 0.5 * g.h, fine_lower = f.origin[a] - 0.5 * f.spacing[a];
    if (f.cells[a] != r * g.n[a] || std::abs(fine_lower - lower) > 1e-6 * g.h) {
      m << "covers " << axis << " in [" << fine_lower << ", " << fine_lower + f.cells[a] * f.spacing[a] << "] with "
        << f.cells[a] << " cells; the case domain is [" << lower << ", " << lower + g.n[a] * g.h << "], so a run "
        << (r == 1 ? "on the case grid" : "refined " + std::to_string(r) + " times") << " needs " << r * g.n[a]
        << " cells from " << lower << ": not the case's domain";
      fail(m.str());
    }
    ratio[a] = int(r);
  }
  return ratio;
}

SampledFrame restrict_to_grid(const SampledFrame& fine, const std::array<int, 3>& fine_n, const std::array<int, 3>& ratio,
                              const SampleGrid& g) {
  SampledFrame s;
  s.time = fine.time;
  const std::size_t n = g.size();
  s.velocity.assign(3 * n, 0.0);
  if (!fine.microrotation.empty()) s.microrotation.assign(3 * n, 0.0);
  s.valid.assign(n, 1);
  const double inv_block = 1.0 / double(ratio[0] * ratio[1] * ratio[2]);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const std::size_t p = g.index(i, j, k);
        double v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
        for (int c = 0; c < ratio[2]; ++c)
          for (int b = 0; b < ratio[1]; ++b)
            for (int a = 0; a < ratio[0]; ++a) {
              const std::size_t q = (std::size_t(k * ratio[2] + c) * fine_n[1] + (j * ratio[1] + b)) * fine_n[0] + (i * ratio[0] + a);
              if (!fine.valid[q]) s.valid[p] = 0;
              for (int d = 0; d < 3; ++d) {
                v[d] += fine.velocity[3 * q + d];
                if (!fine.microrotation.empty()) w[d] += fine.microrotation[3 * q + d];
              }
            }
        for (int d = 0; d < 3; ++d) {
          s.velocity[3 * p + d] = v[d] * inv_block;
          if (!fine.microrotation.empty()) s.microrotation[3 * p + d] = w[d] * inv_block;
        }
      }
  return s;
}

}  // namespace mpapic::compare
