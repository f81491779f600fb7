#include "compare/regions.hpp"

#include <algorithm>

namespace mpapic::compare {

const char* region_name(Region r) {
  switch (r) {
    case Region::whole: return "whole";
    case Region::bulk: return "bulk";
    case Region::band: return "band";
  }
  return "?";
}

std::vector<std::uint8_t> wall_band(const SampleGrid& g, const std::vector<std::uint8_t>& valid, int cells) {
  std::vector<std::uint8_t> near(g.size(), 0);
  if (cells <= 0) return near;
  // "Blocked" points: masked ones. Dilating them by `cells` along each axis in turn (a
  // separable max filter) gives the Chebyshev neighbourhood; sides count as blocked
  // points just outside a non-periodic axis.
  for (std::size_t p = 0; p < g.size(); ++p) near[p] = !valid[p];
  std::vector<std::uint8_t> line;
  for (int a = 0; a < g.dim; ++a) {
    const int n = g.n[a];
    std::array<int, 3> other{};
    int b = (a + 1) % 3, c = (a + 2) % 3;
    std::vector<std::uint8_t> out = near;
    for (other[b] = 0; other[b] < g.n[b]; ++other[b])
      for (other[c] = 0; other[c] < g.n[c]; ++other[c]) {
        auto at = [&](int i) {
          std::array<int, 3> ijk = other;
          ijk[a] = i;
          return g.index(ijk[0], ijk[1], ijk[2]);
        };
        line.assign(n, 0);
        for (int i = 0; i < n; ++i) line[i] = near[at(i)];
        for (int i = 0; i < n; ++i) {
          bool hit = !g.periodic[a] && (i < cells || i >= n - cells);
          for (int d = -cells; d <= cells && !hit; ++d) {
            int j = i + d;
            if (g.periodic[a]) j = ((j % n) + n) % n;
            else if (j < 0 || j >= n) continue;
            hit = line[j];
          }
          out[at(i)] = hit;
        }
      }
    near.swap(out);
  }
  for (std::size_t p = 0; p < g.size(); ++p) near[p] = near[p] && valid[p];
  return near;
}

RegionMasks region_masks(const SampleGrid& g, const std::vector<std::uint8_t>& valid, int cells) {
  RegionMasks m;
  std::vector<std::uint8_t> band = wall_band(g, valid, cells);
  m.mask[std::size_t(Region::whole)] = valid;
  m.mask[std::size_t(Region::band)] = band;
  std::vector<std::uint8_t> bulk(valid.size());
  for (std::size_t p = 0; p < valid.size(); ++p) bulk[p] = valid[p] && !band[p];
  m.mask[std::size_t(Region::bulk)] = std::move(bulk);
  return m;
}

}  // namespace mpapic::compare
