// compare/force_statistics.hpp on signals with known answers: a lift at f = 3 (St 0.3 with
// L = 0.1, U = 1) plus white noise of variance sigma^2 sampled every dt, whose PSD is
// 2 sigma^2 dt at every frequency; and the refusals of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "compare/force_statistics.hpp"
#include "compare/run_inputs.hpp"
#include "data_formats/force_coefficients.hpp"
#include "tests/support/case_text.hpp"

namespace fs = std::filesystem;
using namespace mpapic::compare;
constexpr double pi = std::numbers::pi;

namespace {
// c_D = 3.2 + 0.02 sin(2 w t), c_L = sin(w t) + noise, w = 2 pi 3, t = i dt, i < n.
mpapic::TimeSeriesTable shedding(double sigma, unsigned seed, int n = 10000, double dt = 0.002) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  mpapic::TimeSeriesTable t;
  t.columns = {"cylinder_cd", "cylinder_cl"};
  t.values.resize(2);
  for (int i = 0; i < n; ++i) {
    const double x = i * dt;
    t.time.push_back(x);
    t.values[0].push_back(3.2 + 0.02 * std::sin(4 * pi * 3 * x));
    t.values[1].push_back(std::sin(2 * pi * 3 * x) + noise(rng));
  }
  return t;
}
ForceStatisticsOptions cylinder() {
  ForceStatisticsOptions o;
  o.obstacle = "cylinder";
  o.scale = ForceScale{1.0, 0.1, "test"};
  return o;
}
}  // namespace

// The floor is the noise's one-sided PSD 2 sigma^2 dt. Its band (3.5 f_L = 10.5 .. 100)
// holds ~1800 bins, neighbours correlated by the Kaiser window; measured over 8 seeds, the
// band mean / (2 sigma^2 dt) is 1.003 +- 0.019 and the median / (ln 2 of it: a periodogram's
// bins are exponential) 1.003 +- 0.030, so 10 % and 15 % are 5 standard deviations. Half or
// twice the normalisation (a one-sided PSD without its factor 2) fails the mean, median,
// variance and shedding-line checks below (tried).
TEST(ForceStatistics, TheFloorIsTheWhiteNoisesPsd) {
  const double sigma = 0.01, dt = 0.002, white = 2 * sigma * sigma * dt;
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const ForceStatistics s = force_statistics(shedding(sigma, seed), "synthetic.csv", cylinder());
    ASSERT_TRUE(s.floor) << "seed " << seed;
    EXPECT_NEAR(s.floor->mean / white, 1.0, 0.10) << "seed " << seed;
    EXPECT_NEAR(s.floor->median / (std::log(2.0) * white), 1.0, 0.15) << "seed " << seed;
    EXPECT_NEAR(s.floor->variance / (white * (s.floor->f_to - s.floor->f_from)), 1.0, 0.10) << "seed " << seed;
    EXPECT_NEAR(s.floor->f_from, 3.5 * 3, 0.01);
    EXPECT_DOUBLE_EQ(s.floor->f_to, 100);
    // The shedding line holds the sine's variance 1/2 (sum PSD df over its main lobe).
    double line = 0;
    for (std::size_t k = 0; k < s.lift_psd.f.size(); ++k)
      if (std::abs(s.lift_psd.f[k] - 3) < 0.5) line += s.lift_psd.psd[k] * s.lift_psd.df;
    EXPECT_NEAR(line, 0.5, 1e-3);
    EXPECT_DOUBLE_EQ(s.floor->ratio, s.floor->median / s.floor->peak);
    EXPECT_GT(s.floor->peak, 0.5 / (10 * s.lift_psd.df));  // the line within ~10 bins
    // St both ways: the Hann PSD's peak within a bin (0.05) of f = 3, the zero crossings of
    // the filtered lift closer (the noise moves each crossing by ~sigma / (2 pi f)).
    ASSERT_TRUE(s.strouhal() && s.crossing_strouhal());
    EXPECT_NEAR(*s.strouhal(), 0.3, 0.005);
    EXPECT_NEAR(*s.crossing_strouhal(), 0.3, 3e-4);
    // White noise's high-passed lag-1 autocorrelation is the band's own value.
    EXPECT_NEAR(*s.lag1, *s.lag1_white, 0.05);
  }
}

TEST(ForceStatistics, RawAndFilteredExtrema) {
  // Without noise the moving average over w = 0.02 shrinks the sine at f = 3 by
  // sinc(w f) = sin(pi 0.06) / (pi 0.06) = 0.99409, and the raw extrema are the sine's.
  ForceStatisticsOptions o = cylinder();
  o.from = 1, o.to = 19;
  const ForceStatistics s = force_statistics(shedding(0.0, 1), "clean.csv", o);
  EXPECT_NEAR(s.cl_max, 1.0, 1e-4);
  EXPECT_NEAR(s.cl_min, -1.0, 1e-4);
  EXPECT_NEAR(s.cd_max, 3.22, 1e-5);
  EXPECT_NEAR(s.cd_mean, 3.2, 1e-5);
  const double sinc = std::sin(pi * 0.06) / (pi * 0.06);
  EXPECT_NEAR(s.cl_filtered_max, sinc, 2e-4);
  EXPECT_NEAR(s.cl_filtered_amplitude, sinc, 2e-4);
  EXPECT_NEAR(s.cd_filtered_max - 3.2, 0.02 * std::sin(pi * 0.12) / (pi * 0.12), 1e-5);
  EXPECT_EQ(s.crossing_periods, 53);  // 18 time units at f = 3, the first upcrossing after t = 1
  EXPECT_GE(s.from, 1.0);
  EXPECT_LE(s.to, 19.0);
}

TEST(ForceStatistics, ReadsTheScaleForcesCsvStates) {
  const mpapic::Case c = mpapic::parse_case(mpapic::test_support::channel_2d(3.0, "{ length = 0.125 }"), "channel.toml");
  const fs::path file = fs::temp_directory_path() / "mpapic_test_force_head.csv";
  std::ofstream(file) << mpapic::forces_csv_head(c, mpapic::forces_csv_columns(c));
  const auto head = read_forces_head(file);
  ASSERT_EQ(head.count("cylinder"), 1u);
  EXPECT_DOUBLE_EQ(head.at("cylinder").velocity, 2.0);  // the parabola's mean, 2/3 of 3
  EXPECT_DOUBLE_EQ(head.at("cylinder").length, 0.125);
  EXPECT_EQ(head.at("cylinder").source, "the inflow's mean");
  std::ofstream(file) << "# cylinder: c_D, c_L = 2 F / (rho U^2 A) with U = fast (x), L = 0.1\ntime,cylinder_cd\n";
  EXPECT_THROW(read_forces_head(file), InputError);
  fs::remove(file);
}

TEST(ForceStatistics, RefusesBadInputNamingFileAndColumn) {
  auto message = [](const mpapic::TimeSeriesTable& t, ForceStatisticsOptions o) -> std::string {
    try {
      force_statistics(t, "run/forces.csv", o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const mpapic::TimeSeriesTable t = shedding(0.01, 1, 100);
  ForceStatisticsOptions o = cylinder();
  o.obstacle = "disc";
  EXPECT_EQ(message(t, o), "run/forces.csv: no column disc_cd (obstacles: cylinder)");
  o = cylinder();
  o.force = ForceKind::cv;
  EXPECT_NE(message(t, o).find("run/forces.csv: no column cylinder_cd_cv"), std::string::npos);
  o = cylinder();
  o.from = 0.1, o.to = 0.1;
  EXPECT_NE(message(t, o).find("run/forces.csv: --from (0.1"), std::string::npos);
  o.from = 0.1, o.to = 0.105;  // two samples
  EXPECT_NE(message(t, o).find("run/forces.csv: column time: 3 samples"), std::string::npos);
  // The surface force falls back to <o>_cd in a file from before the APIC solver wrote both.
  o = cylinder();
  o.force = ForceKind::surface;
  EXPECT_EQ(force_statistics(t, "run/forces.csv", o).cd_column, "cylinder_cd");
}
