#pragma once
// Time averages of per-frame series and their uncertainty. Frames of one run are not
// independent samples: a vortex lives for many output intervals, so neighbouring frames
// are correlated and the naive standard error s / sqrt(n) is too small. The standard
// error here uses the effective sample size n_eff = n / tau, with tau the integrated
// autocorrelation time of the series (compare/time_average.md).

#include <optional>
#include <vector>

namespace mpapic::compare {

struct TimeAverage {
  double mean = 0;
  std::optional<double> standard_error;  // null with fewer than 2 samples
  double effective_samples = 0;          // n / tau, in [1, n]
  int samples = 0;                       // finite entries used
};

// tau = 1 + 2 sum_{k>=1} rho_k, summed while rho_k > 0 (the initial positive sequence),
// rho_k the biased sample autocorrelation. 1 for white noise; (1 + phi) / (1 - phi) for
// an AR(1) series; a constant series has tau = 1.
double integrated_autocorrelation_time(const std::vector<double>& x);

// Mean of the finite entries of x (NaN entries are skipped, the rest kept in order) and
// its standard error sqrt(s^2 / n_eff), s^2 the unbiased sample variance.
std::optional<TimeAverage> time_average(const std::vector<double>& x);

struct RatioOfMeans {
  double value = 0;                      // mean(a) / mean(b)
  std::optional<double> standard_error;
};

// mean(a) / mean(b) over the frames where both are finite, and its standard error by the
// delta method on the paired series z_i = (a_i - r b_i) / mean(b): correlations between
// the two runs (the same initial condition, the same decay) cancel instead of adding.
// null when mean(b) is 0 or nothing is finite.
std::optional<RatioOfMeans> ratio_of_means(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace mpapic::compare
