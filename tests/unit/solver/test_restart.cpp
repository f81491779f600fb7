// Exact restart: Simulation::save_state / restore_state through an HDF5 checkpoint file.
// A simulation restored after k steps and advanced m more must hold the same bits as the
// one that ran k + m steps without stopping; a field, counter or RNG state the checkpoint
// missed shows as a difference (particle order, the pressure warm start and the RNG each
// change the bits when left out: inflow reseeding draws from the RNG, the CG stops at a
// tolerance from its start point).
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "data_formats/case_file.hpp"
#include "data_formats/checkpoint.hpp"
#include "solver/simulation.hpp"
#include "solver_test_cases.hpp"

namespace mpapic {
namespace {

namespace fs = std::filesystem;

// A channel with inflow (reseeding), a disc (forces, cut cells), viscosity and the exchange.
Case small_channel(const std::vector<std::string>& extra = {}) {
  const std::string toml = R"(
[case]
name = "restart_channel"
[domain]
dim = 2
size = [2.2, 0.4]
cells = [110, 20]
boundary = { x_min = "inflow", x_max = "outflow", y_min = "no-slip", y_max = "no-slip" }
[fluid]
nu = 1e-3
[micropolar]
nu_t = 0.01
theta = 2.0
[inflow]
profile = "parabolic"
max_velocity = 1.5
[time]
end = 1.0
output_interval = 0.5
[apic]
splitting = "reflection"
[[obstacle]]
name = "cylinder"
shape = "disc"
center = [0.2, 0.2]
radius = 0.05
reference = { velocity = 1.0, length = 0.1 }
)";
  return parse_case(toml, "restart_channel", extra);
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

template <int Dim>
void expect_same_state(const Simulation<Dim>& a, const Simulation<Dim>& b) {
  EXPECT_EQ(a.step_index(), b.step_index());
  EXPECT_TRUE(a.time() == b.time()) << a.time() << " vs " << b.time();
  ASSERT_EQ(a.particles().size(), b.particles().size());
  EXPECT_EQ(std::memcmp(a.particles().data(), b.particles().data(), a.particles().size() * sizeof(Particle<Dim>)), 0)
      << "particles differ";
  for (int c = 0; c < Dim; ++c) EXPECT_TRUE(same_bits(a.velocity()[c].data, b.velocity()[c].data)) << "velocity " << c;
  for (int r = 0; r < Simulation<Dim>::NW; ++r)
    EXPECT_TRUE(same_bits(a.microrotation()[r].data, b.microrotation()[r].data)) << "microrotation " << r;
  EXPECT_TRUE(same_bits(a.pressure().data, b.pressure().data)) << "pressure";
  EXPECT_TRUE(a.budget().injection == b.budget().injection && a.budget().dissipation == b.budget().dissipation);
  // The phases' energy changes are sums over the grid run in parallel: fixed blocks, so the
  // same bits on any thread count (a thread-dependent reduction would fail here).
  EXPECT_TRUE(a.budget().kinetic == b.budget().kinetic) << a.budget().kinetic << " vs " << b.budget().kinetic;
  for (int p = 0; p < static_cast<int>(Phase::count); ++p)
    EXPECT_TRUE(a.budget().change[p] == b.budget().change[p])
        << phase_names[p] << ": " << a.budget().change[p] << " vs " << b.budget().change[p];
}

template <int Dim>
void advance_steps(Simulation<Dim>& s, int steps) {
  for (int k = 0; k < steps; ++k) s.advance(s.choose_dt(s.spec().time.end));
}

template <int Dim>
void check_restart(const Case& c, int before, int after, const std::string& name) {
  const fs::path file = fs::path(MPAPIC_BINARY_DIR) / "test_output" / "restart" / (name + ".h5");
  fs::create_directories(file.parent_path());
  Simulation<Dim> straight(c);
  advance_steps(straight, before);
  Checkpoint saved;
  straight.save_state(saved);
  write_checkpoint(saved, file);
  advance_steps(straight, after);

  Simulation<Dim> restarted(c);
  restarted.restore_state(read_checkpoint(file));
  EXPECT_EQ(restarted.step_index(), before);
  advance_steps(restarted, after);
  expect_same_state(straight, restarted);
}

TEST(Restart, AChannelRestoredFromItsCheckpointContinuesBitForBit) {
  check_restart<2>(small_channel(), 9, 11, "channel");  // 9: not a multiple of the sorting cadence
}

// A pressure predictor reads the last step's pressure: the checkpoint's.
TEST(Restart, AnIncrementalSplittingRunContinuesBitForBit) {
  check_restart<2>(small_channel({"apic.predictor=rotational"}), 9, 11, "channel_rotational");
  // Each of the two passes predicts with its own last pressure: both in the checkpoint.
  check_restart<2>(small_channel({"apic.splitting=reflection", "apic.predictor=incremental"}), 9, 11, "channel_incremental_reflection");
}

TEST(Restart, A3DMicropolarRunRestoredFromItsCheckpointContinuesBitForBit) {
  check_restart<3>(test_cases::taylor_green(3, 8, "graphics", 0.01, 0.02, 0.5, 0.2, 20.0), 5, 4, "tg3d");
}

TEST(Restart, ACheckpointOfAnotherGridIsRefusedNamingTheArray) {
  Simulation<2> s(small_channel());
  Checkpoint saved;
  s.save_state(saved);
  Simulation<2> other(small_channel({"domain.cells=[220,40]"}));
  try {
    other.restore_state(saved);
    ADD_FAILURE() << "a 110 x 20 checkpoint restored into 220 x 40";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("grid/velocity_0"), std::string::npos) << e.what();
  }
  Simulation<3> three(test_cases::taylor_green(3, 4, "graphics", 0.01, 0.02, 0.5, 0.2, 1.0));
  EXPECT_THROW(three.restore_state(saved), std::runtime_error);
}

TEST(Restart, TheCheckpointIntervalIsANonNegativeNumber) {
  EXPECT_EQ(small_channel().time.checkpoint_interval, 0.0);
  EXPECT_EQ(small_channel({"time.checkpoint_interval=0.25"}).time.checkpoint_interval, 0.25);
  for (const char* bad : {"time.checkpoint_interval=-1", "time.checkpoint_interval=\"often\""}) {
    try {
      small_channel({bad});
      ADD_FAILURE() << bad << " accepted";
    } catch (const CaseError& e) {
      EXPECT_NE(std::string(e.what()).find("time.checkpoint_interval: expected a number >= 0"), std::string::npos)
          << e.what();
    }
  }
}

// The transport opens each step, so a step's projection removes only increments made over
// its own dt and its pressure phi / dt is a rate of that dt. Halving dt mid-run must then
// leave the drag alone. When the transport closed the previous step instead, the first
// short step's projection divided the divergence of the previous full step's advection by
// the short dt and its pressure force doubled (channel_2d: c_D 7.63 at the step halved to
// land on t = 3.1, against 3.4 around it).
TEST(StepTransport, AHalvedStepKeepsTheDrag) {
  for (const char* splitting : {"chorin", "reflection"}) {
    const Case c = small_channel({"micropolar.nu_t=0", std::string("apic.splitting=") + splitting});
    Simulation<2> a(c), b(c);
    double dt = 0;
    while (a.time() < 0.5) {
      dt = a.choose_dt(1.0);
      a.advance(dt);
      b.advance(dt);
    }
    const StepReport full = a.advance(dt);
    const StepReport half_1 = b.advance(0.5 * dt);
    const StepReport half_2 = b.advance(0.5 * dt);
    const StepReport next = a.advance(dt);
    for (int measure = 0; measure < 2; ++measure) {
      auto drag = [&](const StepReport& r) { return (measure == 0 ? r.force : r.force_control_volume)[0][0]; };
      const double f = drag(full), step_change = std::abs(drag(next) - f);
      std::printf("%s %s: full step %.4f (next %.4f), halves %.4f %.4f\n", splitting, measure == 0 ? "surface" : "cv", f,
                  drag(next), drag(half_1), drag(half_2));
      // The surface force: within the step-to-step change plus 5 % (measured +5 %; +62 %
      // chorin, +37 % reflection with the transport closing the step). The control volume
      // also divides the transfers' per-step momentum jitter in the box by dt: +24 % / +16 %
      // (before: +133 % / +77 %), so it gets 30 %.
      const double allowed = measure == 0 ? step_change + 0.05 * std::abs(f) : 0.3 * std::abs(f);
      for (const StepReport* r : {&half_1, &half_2})
        EXPECT_NEAR(drag(*r), f, allowed) << splitting << (measure == 0 ? " surface" : " cv");
    }
  }
}

// A run's bits do not depend on the thread count: P2G sums in slab order, the multigrid
// works row by row, and every sum of the Krylov solves and of the null-space projection
// runs in fixed blocks (cg_vector::blocked_sum). Grids above the parallel threshold (32768
// cells), so the parallel paths run: the channel (inflow, outflow, viscosity, exchange, a
// disc) and the shipped vortex_sheet_2d at 320 x 160 (a spinning disc, reflection, free-slip
// walls: a pressure null space over the fluid cells only).
TEST(Threads, ARunHoldsTheSameBitsOnOneAndOnTwoThreads) {
  const std::string sheet = std::string(MPAPIC_SOURCE_DIR) + "/cases/vortex_sheet_2d.toml";
  for (const Case& c : {small_channel({"domain.cells=[440,80]"}), load_case(sheet, {"domain.cells=[320,160]"})}) {
    omp_set_num_threads(1);
    Simulation<2> one(c);
    advance_steps(one, 3);
    omp_set_num_threads(2);
    Simulation<2> two(c);
    advance_steps(two, 3);
    omp_set_num_threads(1);  // single_thread.cpp's setting for the other tests
    SCOPED_TRACE(c.name);
    expect_same_state(one, two);
  }
}

}  // namespace
}  // namespace mpapic
