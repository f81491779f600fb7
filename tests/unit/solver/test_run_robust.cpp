// `mpapic run`'s output folder and time loop under conditions that used to go wrong: a
// rerun mixing with the old run, a foreign folder, a file as --out, run.json only at the
// end, and a time step of 1e-300 that made the loop spin at t = 0 for ever.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "data_formats/case_file.hpp"
#include "data_formats/file_write.hpp"
#include "data_formats/grid_frame.hpp"
#include "solver/run_loop.hpp"
#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(MPAPIC_BINARY_DIR) / "test_output" / "run_robust" / name;
  fs::remove_all(d);
  return d;
}

nlohmann::json run_json(const fs::path& dir) {
  nlohmann::json j;
  std::ifstream(dir / "run.json") >> j;
  return j;
}

int frames_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".vti") ++n;
  return n;
}

Case small_tg(std::vector<std::string> extra) {
  extra.push_back("time.output_interval=0.05");
  return test_cases::taylor_green(2, 8, "graphics", 0.0, 0.01, 0.2, 0.0, 0.1, extra);
}

// A shorter rerun left the old run's extra frames and, when killed, its run.json
// ("completed", another grid) beside the new frames.
TEST(RunFolder, ARerunClearsTheEarlierRunsFiles) {
  const fs::path out = fresh_dir("rerun");
  ASSERT_EQ(run_case(small_tg({"time.end=0.2"}), {out, true}), 0);
  EXPECT_EQ(frames_in(out), 5);
  fs::create_directories(out / "png");  // the user's, kept
  ASSERT_EQ(run_case(small_tg({}), {out, true}), 0);  // end 0.1: 3 frames
  EXPECT_EQ(frames_in(out), 3);
  EXPECT_EQ(read_pvd(out / "fields.pvd").size(), 3u);
  EXPECT_EQ(run_json(out)["frames"].size(), 3u);
  EXPECT_TRUE(fs::is_directory(out / "png"));
}

TEST(RunFolder, AForeignFolderOrAFileIsRefusedAndLeftAlone) {
  const fs::path out = fresh_dir("foreign");
  fs::create_directories(out);
  std::ofstream(out / "thesis.tex") << "keep me";
  EXPECT_THROW(run_case(small_tg({}), {out, true}), PathError);
  EXPECT_TRUE(fs::exists(out / "thesis.tex"));
  EXPECT_EQ(frames_in(out), 0);
  std::ofstream(out / "a_file") << "x";
  EXPECT_THROW(run_case(small_tg({}), {out / "a_file", true}), PathError);
}

// run.json was written once, at the end: a killed run left none (or the old one).
TEST(RunFolder, RunJsonSaysRunningUntilTheEndAndListsOnlyCompleteFrames) {
  const fs::path out = fresh_dir("running");
  // A blow-up after the first frames: the run.json of the frames before it must exist and
  // list them; that it then says "blowup" shows it was rewritten at the end.
  const Case c = test_cases::taylor_green(2, 16, "graphics", 0.0, 1e4, 1.0, 0.0, 5.0,
                                          {"micropolar.scheme=explicit", "time.output_interval=0.5"});
  EXPECT_EQ(run_case(c, {out, true}), 3);
  const auto j = run_json(out);
  EXPECT_EQ(j["status"], "blowup");
  for (const auto& f : j["frames"]) EXPECT_TRUE(fs::exists(out / f["file"].get<std::string>()));
  EXPECT_EQ(j["frames"].size(), read_pvd(out / "fields.pvd").size());
}
// (A run killed mid-way: tests/integration/bad_input.sh.)

// A wall velocity of 1e300 made dt = 1e-301: 12,285 steps at t = 0 in 20 s, no end.
// Now the step below the floor stops the run at once with exit 3 naming the cause.
TEST(RunLoop, ATimeStepBelowTheFloorIsABlowUp) {
  const std::string toml = R"(
[domain]
dim = 2
size = [1.0, 1.0]
cells = [8, 8]
boundary = { x_min = "no-slip", x_max = "no-slip", y_min = "no-slip", y_max = "no-slip" }
wall_velocity = { y_max = [1e300, 0.0] }
[fluid]
nu = 0.01
[time]
end = 1.0
output_interval = 0.5
)";
  const fs::path out = fresh_dir("dt_floor");
  EXPECT_EQ(run_case(parse_case(toml, "lid.toml"), {out, true}), 3);
  const auto j = run_json(out);
  EXPECT_EQ(j["status"], "blowup");
  const std::string m = j["message"];
  EXPECT_NE(m.find("below the floor"), std::string::npos) << m;
  EXPECT_LE(j["steps"].get<long>(), 1);
}

// Found by the bad-case generator: initial.velocity = 2^31 gave dt ~ 1e-10, 10^8 steps per
// frame (a run that never ends in practice). More than 10^6 steps per frame is a blow-up.
TEST(RunLoop, AMillionStepsPerFrameIsABlowUp) {
  const fs::path out = fresh_dir("fast");
  const Case c = test_cases::taylor_green(2, 8, "graphics", 0.0, 0.01, 2147483648.0, 0.0, 0.1,
                                          {"time.output_interval=0.05"});
  EXPECT_EQ(run_case(c, {out, true}), 3);
  const std::string m = run_json(out)["message"];
  EXPECT_NE(m.find("below the floor 5e-08"), std::string::npos) << m;
}

// A step of 0 (what choose_dt gives once the end is reached) would divide the projection's
// phi by 0: every pressure value NaN. advance refuses it, and negative or non-finite steps.
TEST(RunLoop, AdvanceRefusesAStepThatIsNotPositive) {
  const Case c = test_cases::taylor_green(2, 8, "graphics", 0.0, 0.01, 1.0, 0.0, 0.1);
  Simulation<2> s(c);
  for (double dt : {0.0, -0.01, std::nan(""), HUGE_VAL}) EXPECT_THROW(s.advance(dt), std::invalid_argument) << dt;
  EXPECT_EQ(s.step_index(), 0);
  s.advance(s.choose_dt(c.time.end));
  for (double p : s.pressure().data) ASSERT_TRUE(std::isfinite(p));
}

}  // namespace
}  // namespace mpapic
