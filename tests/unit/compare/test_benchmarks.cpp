// Benchmark quantities from forces.csv / probes.csv with known answers: a lift
// oscillating at f = 3 behind a cylinder with L = 0.1, U = 1 has St = 0.3.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "compare/benchmarks.hpp"
#include "compare/compare_runs.hpp"
#include "tests/support/case_text.hpp"

namespace fs = std::filesystem;
constexpr double pi = std::numbers::pi;

TEST(Benchmarks, ForcesAndProbesGiveCoefficientsAndStrouhal) {
  fs::path dir = fs::temp_directory_path() / "mpapic_test_benchmarks";
  fs::remove_all(dir);
  fs::create_directories(dir);
  mpapic::Case c = mpapic::parse_case(mpapic::test_support::channel_2d(1.5, "{ velocity = 1.0, length = 0.1 }"), "channel.toml");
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
  // BENCH states its scale, the filtered extrema and the lift floor; a clean sine written to
  // 6 digits leaves a floor some 1e-12 of its shedding bin, and so does the probe's. The
  // moving average (0.02) runs over the whole file, so at t = 2 it still holds the 10 samples
  // of the start-up's c_D = 10 before it (compare/benchmarks.md: choose `from` a window after
  // a transient); c_L's minimum, where the start-up's 5 does not reach, is the sine's shrunk
  // by sinc(0.06).
  EXPECT_EQ(b["reference_velocity"].get<double>(), 1.0);
  EXPECT_EQ(b["reference_length"].get<double>(), 0.1);
  double first = 10 * 10.0;
  for (int i = 2000; i <= 2010; ++i) first += 3.2 + 0.02 * std::sin(4 * pi * f * i * 1e-3);
  EXPECT_NEAR(b["cd_max_filtered"].get<double>(), first / 21, 1e-5);
  EXPECT_NEAR(b["cl_min_filtered"].get<double>(), -std::sin(pi * 0.06) / (pi * 0.06), 1e-4);
  EXPECT_NEAR(b["crossing_strouhal"].get<double>(), 0.3, 1e-4);
  const auto& floor = b["lift_psd"]["floor"];
  ASSERT_TRUE(floor.is_object());
  EXPECT_NEAR(floor["f_from"].get<double>(), 3.5 * f, 1e-3);
  EXPECT_DOUBLE_EQ(floor["ratio"].get<double>(), floor["median"].get<double>() / floor["peak"].get<double>());
  EXPECT_LT(floor["ratio"].get<double>(), 1e-9);
  EXPECT_GT(floor["peak"].get<double>(), 0.01);
  EXPECT_NEAR(p["wake_uy"]["psd_floor_band"][0].get<double>(), 3.5 * f, 3.5 * df);
  EXPECT_LT(p["wake_uy"]["psd_floor_ratio"].get<double>(), 1e-9);
  EXPECT_GT(p["wake_uy"]["psd_floor"].get<double>(), 0.0);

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

// ---- the decay of the 3D Taylor-Green vortex (benchmarks.hpp dissipation_of) ----

// The derivative is exact for quadratics on uneven times (second order), the peak of a
// sampled parabola is its vertex: both fail if a weight or a sign is wrong.
TEST(TaylorGreenDecay, DerivativeAndPeakAreExactForParabolas) {
  std::vector<double> t{0, 0.3, 0.5, 1.1, 1.4, 2.0}, f, df;
  for (double x : t) f.push_back(0.5 - 0.7 * (x - 1.23) * (x - 1.23)), df.push_back(-1.4 * (x - 1.23));
  auto d = mpapic::compare::time_derivative(t, f);
  ASSERT_EQ(d.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(d[i], df[i], 1e-12) << i;
  auto p = mpapic::compare::peak_of(t, f);
  EXPECT_NEAR(p.time, 1.23, 1e-12);
  EXPECT_NEAR(p.value, 0.5, 1e-12);
}

// The shipped DNS table is what its header says: E(0) = 1/8 and Z(0) = 3/8 (the initial
// field's integrals), dissipation = -dE/dt of its own energies (0.5 % where the curve bends
// most at 0.05 spacing) and = 2 nu Z (the identity of a periodic incompressible flow, 1e-4),
// and the peak of -dE/dt, 0.01286 at t = 8.97 (the full 0.01 table's 0.012857528 at 8.97).
TEST(TaylorGreenDecay, TheDnsTableIsSelfConsistent) {
  const auto& dns = mpapic::compare::taylor_green_re1600_dns();
  ASSERT_EQ(dns.time.size(), 401u);
  EXPECT_DOUBLE_EQ(dns.kinetic_energy[0], 0.125);
  EXPECT_DOUBLE_EQ(dns.enstrophy[0], 0.375);
  auto d = mpapic::compare::time_derivative(dns.time, dns.kinetic_energy);
  for (std::size_t i = 1; i + 1 < dns.time.size(); ++i) {
    EXPECT_NEAR(-d[i] / dns.dissipation[i], 1.0, 5e-3) << dns.time[i];
    EXPECT_NEAR(dns.dissipation[i] / (2.0 / 1600 * dns.enstrophy[i]), 1.0, 1e-4) << dns.time[i];
  }
  auto p = mpapic::compare::peak_of(dns.time, dns.dissipation);
  EXPECT_NEAR(p.time, 8.97, 0.01);
  EXPECT_NEAR(p.value, 0.0128575, 2e-6);
}

TEST(TaylorGreenDecay, ParseRefusesMalformedTables) {
  using mpapic::compare::parse_decay_csv;
  const std::string ok = "# c\ntime,kinetic_energy,dissipation,enstrophy\n0,1,2,3\n1,1,2,3\n2,1,2,3\n";
  EXPECT_EQ(parse_decay_csv(ok, "x.csv").time.size(), 3u);
  auto message = [&](const std::string& text) {
    try {
      parse_decay_csv(text, "x.csv");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("t,E\n0,1\n").find("x.csv:1: expected the header"), std::string::npos);
  EXPECT_NE(message(ok + "3,1,x,3\n").find("x.csv:6: expected 4 numbers"), std::string::npos) << message(ok + "3,1,x,3\n");
  EXPECT_NE(message(ok + "1.5,1,2,3\n").find("times increasing"), std::string::npos);
}

// A run that follows the DNS exactly scores (almost) zero error and the DNS's peak; one
// whose energy decays 10 % faster everywhere (E = E0 - 1.1 (E0 - E_dns)) has a dissipation
// 10 % high: peak ratio 1.1 and a relative L2 error of 0.1, but a 2 nu Z that still matches.
// Frames every 0.25 (the case's spacing) smooth the DNS's sharp peak: its -dE/dt from
// those frames peaks 0.7 % low (measured 0.9930), hence the 1 % on the peak ratios.
// Without Re = 1600 the reference is left out and the note says why.
TEST(TaylorGreenDecay, ErrorsAgainstTheDns) {
  const auto& dns = mpapic::compare::taylor_green_re1600_dns();
  mpapic::Case c = mpapic::parse_case(mpapic::test_support::taylor_green_vortex(16), "tgv.toml");
  std::vector<double> t, E, Efast, Z;
  for (double x = 0; x <= 19.9; x += 0.25) {
    t.push_back(x);
    E.push_back(mpapic::compare::interpolate(dns.time, dns.kinetic_energy, x));
    Efast.push_back(0.125 - 1.1 * (0.125 - E.back()));
    Z.push_back(mpapic::compare::interpolate(dns.time, dns.enstrophy, x));
  }
  nlohmann::json same = mpapic::compare::dissipation_of(t, E, Z, c);
  ASSERT_TRUE(same["reference"].is_object()) << same.dump();
  EXPECT_NEAR(same["reference"]["peak_ratio"].get<double>(), 1.0, 0.01);
  EXPECT_NEAR(same["reference"]["peak_time_shift"].get<double>(), 0.0, 0.05);
  EXPECT_LT(same["reference"]["dissipation_error_l2"].get<double>(), 0.005);
  EXPECT_LT(same["reference"]["kinetic_energy_error_l2"].get<double>(), 1e-4);
  EXPECT_LT(same["reference"]["enstrophy_dissipation_error_l2"].get<double>(), 0.005);

  nlohmann::json fast = mpapic::compare::dissipation_of(t, Efast, Z, c);
  EXPECT_NEAR(fast["reference"]["peak_ratio"].get<double>(), 1.1, 0.011);
  EXPECT_NEAR(fast["reference"]["dissipation_error_l2"].get<double>(), 0.1, 0.006);
  EXPECT_LT(fast["reference"]["enstrophy_dissipation_error_l2"].get<double>(), 0.005);

  mpapic::Case other = mpapic::parse_case(c.resolved_toml, "tgv.toml", {"fluid.nu=0.001"});
  nlohmann::json off = mpapic::compare::dissipation_of(t, E, Z, other);
  EXPECT_TRUE(off["reference"].is_null());
  EXPECT_NE(off["reference_note"].get<std::string>().find("Re = velocity / nu = 1000"), std::string::npos);
  mpapic::Case not_tgv = mpapic::parse_case(c.resolved_toml, "tgv.toml", {"initial.type=abc"});
  EXPECT_TRUE(mpapic::compare::dissipation_of(t, E, Z, not_tgv).is_null());
}

// The free-slip symmetry cell [0, pi]^3 holds the cube's flow per unit volume: it is
// measured against the DNS. A box of that size with its faces off the mirror planes, or
// with other walls, holds another flow and is not.
TEST(TaylorGreenDecay, TheSymmetryCellIsMeasuredAgainstTheDns) {
  const auto& dns = mpapic::compare::taylor_green_re1600_dns();
  std::vector<double> t, E, Z;
  for (double x = 0; x <= 12; x += 0.25) {
    t.push_back(x);
    E.push_back(mpapic::compare::interpolate(dns.time, dns.kinetic_energy, x));
    Z.push_back(mpapic::compare::interpolate(dns.time, dns.enstrophy, x));
  }
  const std::string file = std::string(MPAPIC_SOURCE_DIR) + "/cases/taylor_green_3d_re1600_octant.toml";
  const mpapic::Case octant = mpapic::load_case(file);
  const nlohmann::json d = mpapic::compare::dissipation_of(t, E, Z, octant);
  ASSERT_TRUE(d["reference"].is_object()) << d.dump();
  EXPECT_NEAR(d["reference"]["peak_ratio"].get<double>(), 1.0, 0.01);
  const mpapic::Case shifted = mpapic::load_case(file, {"domain.origin=[1.5707963267948966, 0.0, 0.0]"});
  EXPECT_TRUE(mpapic::compare::dissipation_of(t, E, Z, shifted)["reference"].is_null());
  const mpapic::Case walled = mpapic::load_case(file, {"domain.boundary.z_max=no-slip"});
  const nlohmann::json w = mpapic::compare::dissipation_of(t, E, Z, walled);
  EXPECT_TRUE(w["reference"].is_null());
  EXPECT_NE(w["reference_note"].get<std::string>().find("axis 2"), std::string::npos) << w.dump();
}
