// Grid convergence (compare/convergence.hpp) on values with a known expansion
// f(h) = f0 + c h^p: the observed order is p, the Richardson estimate f0, and the GCI
// of the finest grid bounds its true relative error (|f1 - f0| / |f0| <= GCI).
#include <gtest/gtest.h>

#include <cmath>

#include "compare/convergence.hpp"

using namespace mpapic::compare;

TEST(Convergence, SecondOrderSequence) {
  auto f = [](double h) { return 2.0 + 0.7 * h * h; };
  auto e = grid_convergence({f(0.4), f(0.2), f(0.1)});
  ASSERT_TRUE(e.order && e.richardson && e.gci_fine);
  EXPECT_EQ(e.behaviour, "monotone");
  EXPECT_NEAR(*e.order, 2.0, 1e-9);
  EXPECT_NEAR(*e.richardson, 2.0, 1e-12);
  const double true_error = std::abs(f(0.1) - 2.0) / 2.0;
  EXPECT_GE(*e.gci_fine, true_error);
  // Exact expansion: |f1 - f2| / (r^p - 1) = |f1 - f0|, so GCI = Fs |f1 - f0| / |f1|.
  EXPECT_NEAR(*e.gci_fine, 1.25 * std::abs(f(0.1) - 2.0) / f(0.1), 1e-12);
}

TEST(Convergence, FirstOrderAndPathologicalSequences) {
  auto first = grid_convergence({1.0 + 0.8, 1.0 + 0.4, 1.0 + 0.2});
  EXPECT_NEAR(*first.order, 1.0, 1e-9);
  EXPECT_NEAR(*first.richardson, 1.0, 1e-12);
  EXPECT_EQ(grid_convergence({1.0, 2.0, 1.5}).behaviour, "oscillatory");
  EXPECT_FALSE(grid_convergence({1.0, 2.0, 1.5}).order);
  EXPECT_EQ(grid_convergence({1.0, 1.1, 1.5}).behaviour, "diverging");
  EXPECT_EQ(grid_convergence({1.0, 2.0}).behaviour, "too few levels");
}

TEST(Convergence, TablesFromLevelMetrics) {
  nlohmann::json levels = nlohmann::json::array();
  for (double h : {0.4, 0.2, 0.1})
    levels.push_back({{"h", h},
                      {"metrics",
                       {{"openfoam.enstrophy", 5.0 + h * h}, {"apic_nut0.enstrophy", 4.0 + h},
                        {"apic_nut0.error_velocity_l2_rel", 0.5 * h}, {"apic_nut0.bulk_enstrophy", 4.0 + h},
                        {"openfoam.bulk_enstrophy", 5.0}}}});
  auto t = convergence_table(levels);
  bool found = false;
  for (auto& row : t)
    if (row["metric"] == "apic_nut0.enstrophy") {
      found = true;
      EXPECT_NEAR(row["order"].get<double>(), 1.0, 1e-9);
      EXPECT_NEAR(row["richardson"].get<double>(), 4.0, 1e-9);
    }
  EXPECT_TRUE(found);
  auto d = distance_table(levels, "openfoam");
  bool velocity = false;
  for (auto& row : d) {
    if (row["distance"] == "velocity L2, relative") {
      velocity = true;
      EXPECT_TRUE(row["shrinks"].get<bool>());
      EXPECT_NEAR(row["orders"][0].get<double>(), 1.0, 1e-9);
    }
    if (row["distance"] == "bulk enstrophy |test/ref - 1|") {
      // |4 + h| / 5 - 1 = 0.12, 0.16, 0.18: the distance grows toward the finest grid.
      EXPECT_FALSE(row["shrinks"].get<bool>());
    }
  }
  EXPECT_TRUE(velocity);
}
