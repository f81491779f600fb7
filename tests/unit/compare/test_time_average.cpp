// Uncertainty of time averages (compare/time_average.hpp). The physics of the check: a
// standard error is right when the interval mean +- SE holds the true mean in about 68 %
// of independent repetitions. Frames of a run are correlated (AR(1)-like); the naive
// s / sqrt(n) covers far less, the effective-sample-size error covers about 68 %.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "compare/time_average.hpp"

using namespace mpapic::compare;

namespace {
std::vector<double> ar1(std::mt19937_64& rng, int n, double phi, double mean = 0) {
  std::normal_distribution<double> g(0, 1);
  std::vector<double> x(n);
  double v = g(rng) / std::sqrt(1 - phi * phi);  // start in the stationary distribution
  for (int i = 0; i < n; ++i) {
    x[i] = mean + v;
    v = phi * v + g(rng);
  }
  return x;
}
}  // namespace

TEST(TimeAverage, AutocorrelationTimeOfAr1) {
  std::mt19937_64 rng(7);
  // tau = (1 + phi) / (1 - phi): 9 for phi = 0.8, 1 for white noise.
  EXPECT_NEAR(integrated_autocorrelation_time(ar1(rng, 200000, 0.8)), 9.0, 0.9);
  EXPECT_NEAR(integrated_autocorrelation_time(ar1(rng, 200000, 0.0)), 1.0, 0.05);
  EXPECT_DOUBLE_EQ(integrated_autocorrelation_time({2, 2, 2, 2}), 1.0);
}

TEST(TimeAverage, StandardErrorCoversTheTrueMean) {
  std::mt19937_64 rng(11);
  const int reps = 2000, n = 40;  // ~40 frames: the size of a real averaging window
  const double phi = 0.6;
  int covered = 0, covered_naive = 0;
  for (int r = 0; r < reps; ++r) {
    auto x = ar1(rng, n, phi, 5.0);
    auto a = time_average(x);
    ASSERT_TRUE(a && a->standard_error);
    covered += std::abs(a->mean - 5.0) <= *a->standard_error;
    double s2 = 0;
    for (double v : x) s2 += (v - a->mean) * (v - a->mean);
    covered_naive += std::abs(a->mean - 5.0) <= std::sqrt(s2 / (n - 1) / n);
  }
  const double c = double(covered) / reps, naive = double(covered_naive) / reps;
  EXPECT_GT(c, 0.58);
  EXPECT_LT(c, 0.78);
  EXPECT_LT(naive, 0.50);  // the white-noise error is ~2 times too small here
}

TEST(TimeAverage, NullEntriesAndShortSeries) {
  auto a = time_average({1.0, std::nan(""), 3.0});
  ASSERT_TRUE(a);
  EXPECT_DOUBLE_EQ(a->mean, 2.0);
  EXPECT_EQ(a->samples, 2);
  auto one = time_average({4.0});
  ASSERT_TRUE(one);
  EXPECT_FALSE(one->standard_error);
  EXPECT_FALSE(time_average({std::nan("")}));
}

TEST(TimeAverage, RatioOfCorrelatedRunsKeepsTheirCorrelation) {
  std::mt19937_64 rng(3);
  // Two runs that share the same fluctuation (the same initial condition): b and
  // a = 1.3 b + small independent noise. The ratio is known to ~the small noise.
  auto b = ar1(rng, 60, 0.7, 10.0);
  std::normal_distribution<double> g(0, 0.01);
  std::vector<double> a(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) a[i] = 1.3 * b[i] + g(rng);
  auto r = ratio_of_means(a, b);
  ASSERT_TRUE(r && r->standard_error);
  EXPECT_NEAR(r->value, 1.3, 0.01);
  EXPECT_LT(*r->standard_error, 0.005);
  // Independent errors added in quadrature would give ~sqrt(2) x 1.3 x SE(b)/mean(b).
  auto sb = time_average(b);
  EXPECT_GT(1.3 * std::sqrt(2.0) * *sb->standard_error / sb->mean, 10 * *r->standard_error);
  EXPECT_FALSE(ratio_of_means({1, 2}, {0, 0}));
}

TEST(TimeAverage, RatioErrorCoversForIndependentRuns) {
  std::mt19937_64 rng(5);
  int covered = 0;
  const int reps = 2000;
  for (int k = 0; k < reps; ++k) {
    auto a = ar1(rng, 40, 0.5, 12.0), b = ar1(rng, 40, 0.5, 10.0);
    auto r = ratio_of_means(a, b);
    covered += std::abs(r->value - 1.2) <= *r->standard_error;
  }
  EXPECT_GT(double(covered) / reps, 0.58);
  EXPECT_LT(double(covered) / reps, 0.78);
}
