// The wall band of [compare] wall_band (compare/regions.hpp): points within N cells
// (Chebyshev distance) of a masked point or of a non-periodic side, never across a
// periodic side.
#include <gtest/gtest.h>

#include "compare/regions.hpp"

using namespace mpapic::compare;

TEST(Regions, BandAroundASolidAndAtNonPeriodicSides) {
  SampleGrid g;
  g.dim = 2;
  g.n = {20, 12, 1};
  g.h = 0.1;
  g.periodic = {true, false, false};
  std::vector<std::uint8_t> valid(g.size(), 1);
  valid[g.index(10, 6, 0)] = 0;  // one solid point
  auto band = wall_band(g, valid, 2);
  auto in = [&](int i, int j) { return band[g.index(i, j, 0)] != 0; };
  // Sides y: rows 0, 1 and 10, 11 (the side lies half a cell outside the first centre).
  for (int i = 0; i < 20; ++i) EXPECT_TRUE(in(i, 0) && in(i, 1) && in(i, 10) && in(i, 11)) << i;
  EXPECT_FALSE(in(5, 2));
  // Periodic x: no band at i = 0 away from the walls.
  EXPECT_FALSE(in(0, 5));
  // Around the solid: Chebyshev distance 2 (the corner (12, 8) too), not 3.
  EXPECT_TRUE(in(12, 8));
  EXPECT_TRUE(in(8, 4));
  EXPECT_FALSE(in(13, 6));
  EXPECT_FALSE(in(10, 6));  // the solid itself belongs to no region
  auto m = region_masks(g, valid, 2);
  for (std::size_t p = 0; p < g.size(); ++p) {
    EXPECT_EQ(m[Region::whole][p], valid[p]);
    EXPECT_EQ(m[Region::bulk][p] + m[Region::band][p], valid[p]);
  }
  // wall_band = 0: everything is bulk.
  auto none = region_masks(g, valid, 0);
  EXPECT_EQ(none[Region::bulk], valid);
}

TEST(Regions, PeriodicWrapCarriesTheBandAcross) {
  SampleGrid g;
  g.dim = 2;
  g.n = {16, 16, 1};
  g.periodic = {true, true, false};
  std::vector<std::uint8_t> valid(g.size(), 1);
  valid[g.index(0, 8, 0)] = 0;
  auto band = wall_band(g, valid, 1);
  EXPECT_TRUE(band[g.index(15, 8, 0)]);  // across the periodic seam
  EXPECT_TRUE(band[g.index(1, 9, 0)]);
  EXPECT_FALSE(band[g.index(14, 8, 0)]);
}
