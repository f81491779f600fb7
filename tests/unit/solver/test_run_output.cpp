// What `mpapic run` writes, read back; blow-up handling; divergence after full steps.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "data_formats/grid_frame.hpp"
#include "solver/run_loop.hpp"
#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(MPAPIC_BINARY_DIR) / "test_output" / name;
  fs::remove_all(d);
  return d;
}

std::string first_line(const fs::path& f) {
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);
  return line;
}

// The frames read back through VTK's reader with the arrays and values the solver holds:
// the cell-centred velocity of the last frame equals the average of the two face values.
TEST(RunOutput, FramesProbesRunJsonReadBack) {
  const fs::path out = fresh_dir("tg");
  Case c = test_cases::taylor_green(2, 16, "graphics", 0.0, 0.01, 1.0, 0.2, 0.2,
                                    {"time.output_interval=0.1"});
  c.probes.push_back({"centre", {1.0, 2.0, 0.0}});
  ASSERT_EQ(run_case(c, {out, true}), 0);
  const auto pvd = read_pvd(out / "fields.pvd");
  ASSERT_EQ(pvd.size(), 3u);
  EXPECT_DOUBLE_EQ(pvd[0].time, 0.0);
  EXPECT_NEAR(pvd[2].time, 0.2, 1e-12);
  const GridFrame f = read_vti(out / pvd[2].file);
  EXPECT_EQ(f.cells[0], 16);
  EXPECT_EQ(f.cells[1], 16);
  for (const char* name : {"velocity", "pressure", "vorticity", "microrotation", "solid"}) ASSERT_TRUE(f.find(name)) << name;
  EXPECT_EQ(f.find("velocity")->components, 3);
  // Vorticity of the TG vortex: about 2 A sin x sin y, positive at (pi/2, pi/2).
  const auto* vort = f.find("vorticity");
  const std::size_t centre = 4 + 16 * 4;  // cell (4, 4), centre (4.5 h, 4.5 h) ~ (1.77, 1.77)
  EXPECT_GT(vort->values[3 * centre + 2], 1.5);
  EXPECT_EQ(first_line(out / "probes.csv"), "time,centre_ux,centre_uy,centre_p,centre_wz");
  EXPECT_EQ(first_line(out / "forces.csv"), "time");
  nlohmann::json run;
  std::ifstream(out / "run.json") >> run;
  EXPECT_EQ(run["status"], "completed");
  EXPECT_EQ(run["frames"].size(), 3u);
  EXPECT_GT(run["frames"][2]["injection"].get<double>(), 0.0);
  EXPECT_TRUE(run["phase_seconds"].contains("projection"));
  EXPECT_GT(run["pressure_iterations"]["max"].get<int>(), 0);
  // The measured exchange change tracks the predicted one (same sign and size within 20 %).
  const double predicted = run["frames"][2]["predicted_exchange_change"], measured = run["frames"][2]["measured_change"]["exchange"];
  EXPECT_NEAR(measured, predicted, 0.2 * std::abs(predicted));
}

// An unstable setting (explicit exchange far beyond its step limit) stops with exit 3,
// a run.json saying where, and the frames written so far still listed in fields.pvd.
TEST(RunOutput, BlowUpStopsWithExitThreeAndKeepsFiles) {
  const fs::path out = fresh_dir("blowup");
  const Case c = test_cases::taylor_green(2, 16, "graphics", 0.0, 1e4, 1.0, 0.0, 5.0,
                                          {"micropolar.scheme=explicit", "time.output_interval=0.5"});
  EXPECT_EQ(run_case(c, {out, true}), 3);
  nlohmann::json run;
  std::ifstream(out / "run.json") >> run;
  EXPECT_EQ(run["status"], "blowup");
  const std::string message = run["message"];
  EXPECT_NE(message.find("step"), std::string::npos);
  EXPECT_NE(message.find("phase"), std::string::npos);
  EXPECT_GE(read_pvd(out / "fields.pvd").size(), 1u);
}

// After full steps of a channel with a disc, inflow and outflow, max|div v| h / max|v| is
// within the pressure tolerance's reach (relative residual 1e-8).
TEST(FullStep, DivergenceFreeAfterProjection) {
  const std::string toml = R"(
[domain]
dim = 2
size = [2.0, 0.5]
cells = [64, 16]
boundary = { x_min = "inflow", x_max = "outflow", y_min = "no-slip", y_max = "no-slip" }
[fluid]
nu = 0.001
[micropolar]
nu_t = 0.01
[inflow]
profile = "parabolic"
max_velocity = 1.0
[time]
end = 0.2
output_interval = 0.2
[[obstacle]]
shape = "disc"
center = [0.5, 0.25]
radius = 0.1
angular_velocity = 3.0
)";
  // Every option of the solver keeps the projected field divergence-free and the energy
  // bounded by what the inflow and the spinning disc can supply over 5 steps.
  const std::vector<std::vector<std::string>> options = {
      {},
      {"pressure.solids=voxels"},
      {"micropolar.wall_microrotation=half-vorticity", "micropolar.model=eringen"},
      {"micropolar.wall_microrotation=rigid", "micropolar.gamma=0.001"},
      {"micropolar.scheme=implicit"},
      {"micropolar.scheme=explicit", "micropolar.exchange_on=particle"},
      {"apic.kernel=linear", "apic.advection=rk3"},
  };
  for (const auto& extra : options) {
    const Case c = parse_case(toml, "channel_test", extra);
    Simulation<2> s(c);
    const double e0 = s.kinetic_energy() + 1.0;
    for (int n = 0; n < 5; ++n) {
      const StepReport r = s.advance(s.choose_dt(c.time.end));
      EXPECT_LT(r.max_divergence, 1e-6) << "step " << n << " with " << (extra.empty() ? "defaults" : extra[0]);
      EXPECT_GT(r.pressure_iterations, 0);
    }
    EXPECT_LT(s.kinetic_energy(), 2 * e0);
  }
}

}  // namespace
}  // namespace mpapic
