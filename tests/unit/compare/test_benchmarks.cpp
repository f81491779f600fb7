// Benchmark quantities from forces.csv / probes.csv with known answers: a lift
// oscillating at f = 3 behind a cylinder with L = 0.1, U = 1 has St = 0.3.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "compare/benchmarks.hpp"
#include "compare/compare_runs.hpp"

namespace fs = std::filesystem;
constexpr double pi = std::numbers::pi;

TEST(Benchmarks, ForcesAndProbesGiveCoefficientsAndStrouhal) {
  fs::path dir = fs::temp_directory_path() / "mpapic_test_benchmarks";
  fs::remove_all(dir);
  fs::create_directories(dir);
  mpapic::Case c = mpapic::parse_case(R"(
[domain]
dim = 2
size = [2.2, 0.41]
cells = [220, 41]
boundary = { x_min = "inflow", x_max = "outflow", y_min = "no-slip", y_max = "no-slip" }
[inflow]
profile = "parabolic"
max_velocity = 1.5
[time]
end = 10.0
output_interval = 0.1
[[obstacle]]
name = "cylinder"
shape = "disc"
center = [0.2, 0.2]
radius = 0.05
reference = { velocity = 1.0, length = 0.1 }
)", "channel.toml");
  const double f = 3.0;
  {
    std::ofstream forces(dir / "forces.csv"), probes(dir / "probes.csv");
    forces << "time,cylinder_fx,cylinder_fy,cylinder_cd,cylinder_cl\n";
    probes << "time,wake_ux,wake_uy\n";
    for (int i = 0; i <= 10000; ++i) {
      double t = i * 1e-3;
      // Before t = 2 a start-up transient that must not enter the statistics.
      double cd = t < 2 ? 10.0 : 3.2 + 0.02 * std::sin(4 * pi * f * t);
      double cl = t < 2 ? 5.0 : std::sin(2 * pi * f * t);
      forces << t << ",0,0," << cd << "," << cl << "\n";
      probes << t << ",1.0," << 0.5 * std::sin(2 * pi * f * t + 1) << "\n";
    }
  }
  std::vector<mpapic::SpectrumRow> rows;
  auto b = mpapic::compare::benchmark_of(dir, c, 2.0, "run", rows);
  ASSERT_TRUE(b.is_object());
  EXPECT_NEAR(b["cd_mean"].get<double>(), 3.2, 1e-4);
  EXPECT_NEAR(b["cd_max"].get<double>(), 3.22, 1e-5);
  EXPECT_NEAR(b["cl_max"].get<double>(), 1.0, 1e-5);
  EXPECT_NEAR(b["cl_amplitude"].get<double>(), 1.0, 1e-5);
  double df = 1.0 / 8.0;  // one bin of an 8 s record
  EXPECT_NEAR(b["lift_frequency"].get<double>(), f, df);
  EXPECT_NEAR(b["strouhal"].get<double>(), 0.3, df * 0.1);
  EXPECT_FALSE(rows.empty());
  auto p = mpapic::compare::probes_of(dir, c, 2.0, "run", rows);
  EXPECT_FALSE(p.contains("wake_ux"));  // constant: no spectrum
  ASSERT_TRUE(p.contains("wake_uy"));
  EXPECT_NEAR(p["wake_uy"]["peak_frequency"].get<double>(), f, df);

  // No clear peak: c_L as white noise (no frequency stands out), and a sine with only
  // 1.5 periods in the window. St is null and the note says why.
  {
    std::ofstream forces(dir / "forces.csv");
    forces << "time,cylinder_cd,cylinder_cl\n";
    std::uint64_t s = 12345;
    for (int i = 0; i <= 10000; ++i) {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      forces << i * 1e-3 << ",3," << double(s >> 11) / double(1ULL << 53) - 0.5 << "\n";
    }
  }
  auto noise = mpapic::compare::benchmark_of(dir, c, 2.0, "run", rows);
  EXPECT_TRUE(noise["strouhal"].is_null());
  EXPECT_NE(noise["strouhal_note"].get<std::string>().find("no dominant frequency"), std::string::npos);
  {
    std::ofstream forces(dir / "forces.csv");
    forces << "time,cylinder_cd,cylinder_cl\n";
    for (int i = 0; i <= 1000; ++i) forces << i * 1e-3 << ",3," << std::sin(2 * pi * 1.5 * i * 1e-3) << "\n";
  }
  auto slow = mpapic::compare::benchmark_of(dir, c, 0.0, "run", rows);
  EXPECT_TRUE(slow["strouhal"].is_null());
  EXPECT_NE(slow["strouhal_note"].get<std::string>().find("periods"), std::string::npos);
  // The clean sine above: its peak stands far above the median bin.
  EXPECT_GT(b["peak_contrast"].get<double>(), 1e3);

  std::ofstream(dir / "forces.csv") << "time,cylinder_cd,cylinder_cl\n0,1,x\n";
  try {
    mpapic::compare::benchmark_of(dir, c, 0.0, "run", rows);
    FAIL() << "no error for a bad number";
  } catch (const mpapic::compare::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("forces.csv:2"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
