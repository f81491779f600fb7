#include "compare/time_average.hpp"

#include <algorithm>
#include <cmath>

namespace mpapic::compare {

double integrated_autocorrelation_time(const std::vector<double>& x) {
  const std::size_t n = x.size();
  if (n < 2) return 1.0;
  double m = 0;
  for (double v : x) m += v;
  m /= double(n);
  auto cov = [&](std::size_t k) {
    double s = 0;
    for (std::size_t i = 0; i + k < n; ++i) s += (x[i] - m) * (x[i + k] - m);
    return s / double(n);
  };
  const double c0 = cov(0);
  if (!(c0 > 0)) return 1.0;
  double tau = 1.0;
  for (std::size_t k = 1; k < n; ++k) {
    const double rho = cov(k) / c0;
    if (!(rho > 0)) break;
    tau += 2 * rho;
  }
  return tau;
}

std::optional<TimeAverage> time_average(const std::vector<double>& raw) {
  std::vector<double> x;
  for (double v : raw)
    if (std::isfinite(v)) x.push_back(v);
  if (x.empty()) return std::nullopt;
  TimeAverage a;
  a.samples = int(x.size());
  for (double v : x) a.mean += v;
  a.mean /= double(x.size());
  a.effective_samples = 1;
  if (x.size() < 2) return a;
  double s2 = 0;
  for (double v : x) s2 += (v - a.mean) * (v - a.mean);
  s2 /= double(x.size() - 1);
  const double n = double(x.size());
  a.effective_samples = std::clamp(n / integrated_autocorrelation_time(x), 1.0, n);
  a.standard_error = std::sqrt(s2 / a.effective_samples);
  return a;
}

std::optional<RatioOfMeans> ratio_of_means(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> pa, pb;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) pa.push_back(a[i]), pb.push_back(b[i]);
  if (pa.empty()) return std::nullopt;
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) ma += pa[i], mb += pb[i];
  ma /= double(pa.size()), mb /= double(pb.size());
  if (mb == 0) return std::nullopt;
  RatioOfMeans r;
  r.value = ma / mb;
  std::vector<double> z(pa.size());
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = (pa[i] - r.value * pb[i]) / mb;
  if (auto za = time_average(z)) r.standard_error = za->standard_error;
  return r;
}

}  // namespace mpapic::compare
