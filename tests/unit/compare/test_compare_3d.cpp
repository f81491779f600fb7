// mpapic compare in 3D on two APIC-format runs of the ABC flow with a sphere: the test
// run is the reference scaled by 1.2, so energy-like ratios are 1.44 exactly and the
// lambda2 vortex count (sign pattern unchanged by scaling) has ratio 1; the sphere's
// cells never enter statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "compare/compare_runs.hpp"
#include "compare/sampled_field.hpp"
#include "data_formats/grid_frame.hpp"
#include "data_formats/metrics.hpp"

namespace fs = std::filesystem;
using namespace mpapic;
constexpr double pi = std::numbers::pi;

namespace {
const int N = 16;
void write_abc_run(const fs::path& dir, double scale, const std::vector<std::uint8_t>& fluid) {
  fs::create_directories(dir);
  const double h = 2 * pi / N;
  std::vector<PvdEntry> entries;
  for (int s = 0; s < 2; ++s) {
    GridFrame f;
    f.dim = 3;
    f.cells = {N, N, N};
    f.origin = {0.5 * h, 0.5 * h, 0.5 * h};
    f.spacing = {h, h, h};
    auto& v = f.add("velocity", 3);
    auto& solid = f.add("solid", 1);
    for (int k = 0; k < N; ++k)
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
          std::size_t p = (std::size_t(k) * N + j) * N + i;
          double x = (i + 0.5) * h, y = (j + 0.5) * h, z = (k + 0.5) * h, a = scale * (1 - 0.1 * s);
          v.values[3 * p] = a * (std::sin(z) + std::cos(y));
          v.values[3 * p + 1] = a * (std::sin(x) + std::cos(z));
          v.values[3 * p + 2] = a * (std::sin(y) + std::cos(x));
          solid.values[p] = fluid[p] ? 0 : 1;
        }
    std::string name = "fields_0000" + std::to_string(s) + ".vti";
    write_vti(f, dir / name);
    entries.push_back({0.5 * s, name});
  }
  write_pvd(entries, dir / "fields.pvd");
  // Forces on the ball: c_D = 2.5 scale + 0.1 sin(2 pi t), c_L = sin(2 pi t) / 2.
  std::ofstream forces(dir / "forces.csv");
  forces << "time,ball_fx,ball_fy,ball_fz,ball_cd,ball_cl\n";
  for (int i = 0; i <= 500; ++i) {
    double t = i * 0.001;
    forces << t << ",0,0,0," << 2.5 * scale + 0.1 * std::sin(2 * pi * t) << "," << 0.5 * std::sin(2 * pi * t) << "\n";
  }
}
}  // namespace

TEST(CompareRuns3D, AbcFlowWithSphere) {
  fs::path root = fs::temp_directory_path() / "mpapic_test_compare_3d";
  fs::remove_all(root);
  fs::create_directories(root);
  std::ofstream(root / "case.toml") << R"(
[domain]
dim = 3
size = [6.283185307179586, 6.283185307179586, 6.283185307179586]
cells = [16, 16, 16]
boundary = { x_min = "periodic", x_max = "periodic", y_min = "periodic", y_max = "periodic", z_min = "periodic", z_max = "periodic" }
[time]
end = 0.5
output_interval = 0.5
[[obstacle]]
name = "ball"
shape = "sphere"
center = [3.14159, 3.14159, 3.14159]
radius = 1.0
[compare]
window = [0.5, 5.5, 0.5, 5.5, 0.5, 5.5]
[benchmark]
cd_max = [2.5, 2.7]
)";
  Case c = load_case(root / "case.toml");
  auto fluid = compare::case_fluid_mask(c);
  std::size_t nfluid = std::count(fluid.begin(), fluid.end(), 1);
  ASSERT_LT(nfluid, std::size_t(N * N * N));
  write_abc_run(root / "ref", 1.0, fluid);
  write_abc_run(root / "test", 1.2, fluid);
  compare::CompareOptions o;
  o.reference = root / "ref";
  o.tests = {root / "test"};
  o.out = root / "out";
  o.case_file = root / "case.toml";
  compare::run_compare(o);
  auto doc = read_metrics_json(root / "out" / "metrics.json");
  auto m = flat_metrics(doc);
  EXPECT_EQ(doc["grid"]["fluid_points"].get<std::size_t>(), nfluid);
  EXPECT_NEAR(m.at("test.kinetic_energy") / m.at("ref.kinetic_energy"), 1.44, 1e-12);
  EXPECT_NEAR(m.at("test.ratio_enstrophy"), 1.44, 1e-12);
  EXPECT_NEAR(m.at("test.ratio_high_k_energy"), 1.44, 1e-9);
  EXPECT_NEAR(m.at("test.ratio_vortex_count"), 1.0, 1e-12);
  EXPECT_GT(m.at("ref.vortex_count"), 0);
  // The ABC flow is a Beltrami field: relative helicity near +1 (exactly 1 away from the
  // sphere, where one-sided differences are not the central sin(h)/h), unchanged by
  // scaling; the helicity scales like the energy.
  EXPECT_GT(m.at("ref.relative_helicity"), 0.98);
  EXPECT_LE(m.at("ref.relative_helicity"), 1.0 + 1e-12);
  EXPECT_NEAR(m.at("test.relative_helicity"), m.at("ref.relative_helicity"), 1e-12);
  EXPECT_NEAR(m.at("test.helicity") / m.at("ref.helicity"), 1.44, 1e-12);
  EXPECT_NEAR(m.at("test.vorticity_flatness_x"), m.at("ref.vorticity_flatness_x"), 1e-12);
  EXPECT_EQ(m.count("ref.microrotation_energy"), 0u);  // no microrotation array: null, not 0
  // [benchmark] cd_max = [2.5, 2.7]: the reference (2.6) passes, the test (3.1) fails.
  ASSERT_EQ(doc["benchmark_checks"].size(), 2u);
  EXPECT_EQ(doc["benchmark_checks"][0]["run"], "ref");
  EXPECT_NEAR(doc["benchmark_checks"][0]["value"].get<double>(), 2.6, 1e-6);
  EXPECT_TRUE(doc["benchmark_checks"][0]["pass"].get<bool>());
  EXPECT_EQ(doc["benchmark_checks"][1]["run"], "test");
  EXPECT_FALSE(doc["benchmark_checks"][1]["pass"].get<bool>());
  // Half a period of c_L = sin(2 pi t) / 2 over [0, 0.5]: max 0.5, min 0, amplitude 0.25.
  EXPECT_NEAR(m.at("test.cl_amplitude"), 0.25, 1e-6);
  // The reference's shell spectrum at t = 0 integrates to its KE over the fluid points.
  std::ifstream sp(root / "out" / "spectra.csv");
  std::string line;
  double sum = 0;
  bool window = false, x = false;
  while (std::getline(sp, line)) {
    if (line.rfind("ref,whole,shell,velocity,0,", 0) == 0) sum += std::stod(line.substr(line.rfind(',') + 1));
    window = window || line.rfind("ref,whole,window,", 0) == 0;
    x = x || line.rfind("ref,whole,x,", 0) == 0;
  }
  EXPECT_TRUE(window);
  EXPECT_TRUE(x);
  // 3D images: the |v| and |omega| slices and one Q volume per run at the last time.
  int q_fields = 0, slices = 0;
  for (auto& im : doc["images"]) {
    EXPECT_TRUE(fs::exists(root / "out" / im["file"].get<std::string>())) << im["file"];
    q_fields += im["kind"] == "q_field";
    slices += im["kind"] == "field_slice";
  }
  EXPECT_EQ(q_fields, 2);
  EXPECT_EQ(slices, 2 * 2);  // speed and vorticity_magnitude at t = 0 and 0.5
  EXPECT_NEAR(sum * doc["settings"]["shell_width"].get<double>(), doc["reference"]["frames"][0]["whole"]["kinetic_energy"].get<double>(), 1e-12);
  if (!HasFailure()) fs::remove_all(root);
}
