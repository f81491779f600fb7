#pragma once
// The regions every statistic is reported for ([compare] wall_band, metrics.md REGIONS):
// `whole` (the common mask), `band` (its points within wall_band cells of a masked point
// or of a non-periodic side of the domain) and `bulk` (the rest). Wall artefacts (the
// staircased disc of the matched mesh, the two solvers' different wall treatments) sit in
// the band; the added-turbulence ratios use the bulk.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "compare/sampled_field.hpp"

namespace mpapic::compare {

enum class Region { whole = 0, bulk = 1, band = 2 };
inline constexpr std::array<Region, 3> all_regions{Region::whole, Region::bulk, Region::band};
const char* region_name(Region r);

// 1 at valid points whose Chebyshev distance (in points) to a masked point, or to the
// outside of a non-periodic axis, is at most `cells`; 0 elsewhere. cells = 0: no band.
std::vector<std::uint8_t> wall_band(const SampleGrid& g, const std::vector<std::uint8_t>& valid, int cells);

struct RegionMasks {
  std::array<std::vector<std::uint8_t>, 3> mask;  // indexed by Region
  const std::vector<std::uint8_t>& operator[](Region r) const { return mask[std::size_t(r)]; }
};
RegionMasks region_masks(const SampleGrid& g, const std::vector<std::uint8_t>& valid, int wall_band_cells);

}  // namespace mpapic::compare
