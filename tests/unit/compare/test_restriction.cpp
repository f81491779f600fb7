// compare restricting a finer APIC run onto the case grid (compare/restriction.hpp,
// compare/resample.md "Finer APIC runs"): cell averages over an integer ratio per axis,
// checked against fields whose cell averages are known exactly, the identities the
// averaging keeps (momentum) and loses (the block variance of the energy), the solid mask,
// the errors for grids that do not refine the case's, and compare end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>

#include "compare/compare_runs.hpp"
#include "compare/restriction.hpp"
#include "compare/run_inputs.hpp"
#include "data_formats/grid_frame.hpp"
#include "data_formats/metrics.hpp"
#include "tests/support/case_text.hpp"

namespace fs = std::filesystem;
using namespace mpapic;
using namespace mpapic::compare;
constexpr double pi = std::numbers::pi;

namespace {

using Point = std::array<double, 3>;
using VectorField = std::function<Point(const Point&)>;

// A plane wave cos(k.x + phase): its mean over the r_a points of spacing s_a centred on X
// is cos(k.X + phase) prod_a sin(r_a k_a s_a / 2) / (r_a sin(k_a s_a / 2)) (a geometric sum).
struct Wave {
  Point k;
  double phase;
  double at(const Point& x) const { return std::cos(k[0] * x[0] + k[1] * x[1] + k[2] * x[2] + phase); }
  double block_mean(const Point& x, const std::array<int, 3>& r, double s) const {
    double factor = 1;
    for (int a = 0; a < 3; ++a)
      if (r[a] > 1) factor *= std::sin(r[a] * k[a] * s / 2) / (r[a] * std::sin(k[a] * s / 2));
    return factor * at(x);
  }
};
const Wave wave_x{{1.3, -2.1, 0.7}, 0.3}, wave_y{{-0.6, 1.9, 2.4}, -1.1}, wave_w{{2.2, 0.4, -1.7}, 0.8};

// The grid of `cells` points of spacing h whose cells start at `lower` (3D).
SampleGrid grid_of(const std::array<int, 3>& cells, double h, const Point& lower) {
  SampleGrid g;
  g.dim = 3;
  g.n = cells;
  g.h = h;
  for (int a = 0; a < 3; ++a) g.origin[a] = lower[a] + 0.5 * h;
  return g;
}

// An APIC-format run (fields.pvd and one .vti per time) on grid g: velocity v(x) scaled by
// (1 - t), microrotation (wave_w, 0, 0) when `micro`, `solid` 1 where solid(x).
void write_grid_run(const fs::path& dir, const SampleGrid& g, const VectorField& v, bool micro,
                    const std::function<bool(const Point&)>& solid, const std::vector<double>& times) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<PvdEntry> entries;
  for (std::size_t s = 0; s < times.size(); ++s) {
    GridFrame f;
    f.dim = g.dim;
    f.cells = g.n;
    f.origin = g.origin;
    f.spacing = {g.h, g.h, g.h};
    f.time = times[s];
    auto& vel = f.add("velocity", 3);
    auto& solid_flag = f.add("solid", 1);
    FieldArray* w = micro ? &f.add("microrotation", 3) : nullptr;
    for (std::size_t p = 0; p < g.size(); ++p) {
      const Point x = g.point(p);
      const Point u = v(x);
      for (int c = 0; c < 3; ++c) vel.values[3 * p + c] = (1 - times[s]) * u[c];
      if (w) w->values[3 * p] = wave_w.at(x);
      solid_flag.values[p] = solid(x) ? 1.0 : 0.0;
    }
    const std::string name = "fields_0000" + std::to_string(s) + ".vti";
    write_vti(f, dir / name);
    entries.push_back({times[s], name});
  }
  write_pvd(entries, dir / "fields.pvd");
}

const VectorField waves = [](const Point& x) { return Point{wave_x.at(x), wave_y.at(x), 0.5}; };
const auto no_solid = [](const Point&) { return false; };

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  return d;
}

}  // namespace

// A run at twice the case grid's cells, opened as compare opens it, holds on every case
// point the mean of its 2 x 2 x 2 fine points: velocity and microrotation equal the waves'
// exact block means. The block factor is far from 1 here (0.70-0.92), so a point sample
// (the fine value nearest the centre) or a window off by one fine cell fails by > 1e-2.
TEST(Restriction, CellAveragesOfPlaneWavesAreExact) {
  const fs::path dir = fresh_dir("mpapic_test_restriction_waves");
  const SampleGrid coarse = grid_of({8, 6, 4}, 0.5, {-1.0, 0.25, 2.0});
  const std::array<int, 3> r{2, 2, 2};
  const SampleGrid fine = grid_of({16, 12, 8}, 0.25, {-1.0, 0.25, 2.0});
  write_grid_run(dir, fine, waves, true, no_solid, {0.0});
  auto run = open_run(dir, coarse, "U");
  ASSERT_EQ(run->times.size(), 1u);
  const SampledFrame f = run->load(0);
  ASSERT_EQ(f.velocity.size(), 3 * coarse.size());
  ASSERT_EQ(f.microrotation.size(), 3 * coarse.size());
  double farthest_from_point_sample = 0;
  for (std::size_t p = 0; p < coarse.size(); ++p) {
    const Point x = coarse.point(p);
    EXPECT_EQ(f.valid[p], 1);
    EXPECT_NEAR(f.velocity[3 * p], wave_x.block_mean(x, r, fine.h), 1e-13) << p;
    EXPECT_NEAR(f.velocity[3 * p + 1], wave_y.block_mean(x, r, fine.h), 1e-13) << p;
    EXPECT_NEAR(f.velocity[3 * p + 2], 0.5, 1e-15);
    EXPECT_NEAR(f.microrotation[3 * p], wave_w.block_mean(x, r, fine.h), 1e-13) << p;
    farthest_from_point_sample = std::max(farthest_from_point_sample, std::abs(f.velocity[3 * p] - wave_x.at(x)));
  }
  EXPECT_GT(farthest_from_point_sample, 1e-2);
}

// A 2D run (one layer of points) refines only in the plane: 2 x 2 blocks, the layer kept.
TEST(Restriction, TwoDimensionalRunsAreAveragedInThePlane) {
  const fs::path dir = fresh_dir("mpapic_test_restriction_2d");
  SampleGrid coarse = grid_of({8, 6, 1}, 0.5, {-1.0, 0.25, 0.0});
  coarse.dim = 2;
  coarse.origin[2] = 0.0;
  SampleGrid fine = grid_of({16, 12, 1}, 0.25, {-1.0, 0.25, 0.0});
  fine.dim = 2;
  fine.origin[2] = 0.0;
  const Wave planar{{1.3, -2.1, 0.0}, 0.3};
  write_grid_run(dir, fine, [&](const Point& x) { return Point{planar.at(x), 0.0, 0.0}; }, false, no_solid, {0.0});
  const SampledFrame f = open_run(dir, coarse, "U")->load(0);
  ASSERT_EQ(f.velocity.size(), 3 * coarse.size());
  for (std::size_t p = 0; p < coarse.size(); ++p)
    EXPECT_NEAR(f.velocity[3 * p], planar.block_mean(coarse.point(p), {2, 2, 1}, fine.h), 1e-13) << p;
}

// Averaging keeps the volume integral of every component (momentum) to round-off and loses
// exactly the energy of the variation inside each block:
//   sum_fine |u|^2 V_f = sum_case |mean u|^2 V_c + sum_case sum_fine |u - mean u|^2 V_f.
// A ratio 3 x 2 x 2 (unequal per axis) of a random field; a wrong normalisation or a block
// read with the wrong stride breaks both identities.
TEST(Restriction, KeepsMomentumAndLosesOnlyTheBlockVariance) {
  const std::array<int, 3> r{3, 2, 2}, fine_n{12, 10, 10};
  SampleGrid coarse;
  coarse.dim = 3;
  coarse.n = {4, 5, 5};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  SampledFrame fine;
  const std::size_t nf = std::size_t(fine_n[0]) * fine_n[1] * fine_n[2];
  for (std::size_t q = 0; q < 3 * nf; ++q) fine.velocity.push_back(u(rng));
  fine.valid.assign(nf, 1);
  const SampledFrame c = restrict_to_grid(fine, fine_n, r, coarse);
  const double vf = 1.0, vc = double(r[0] * r[1] * r[2]);  // volumes in fine cells
  Point momentum_fine{}, momentum_case{};
  double energy_fine = 0, energy_case = 0, variance = 0;
  for (std::size_t q = 0; q < nf; ++q) {
    const std::size_t i = q % fine_n[0], j = (q / fine_n[0]) % fine_n[1], k = q / (fine_n[0] * fine_n[1]);
    const std::size_t p = coarse.index(int(i) / r[0], int(j) / r[1], int(k) / r[2]);
    for (int d = 0; d < 3; ++d) {
      momentum_fine[d] += fine.velocity[3 * q + d] * vf;
      energy_fine += fine.velocity[3 * q + d] * fine.velocity[3 * q + d] * vf;
      variance += std::pow(fine.velocity[3 * q + d] - c.velocity[3 * p + d], 2) * vf;
    }
  }
  for (std::size_t p = 0; p < coarse.size(); ++p)
    for (int d = 0; d < 3; ++d) {
      momentum_case[d] += c.velocity[3 * p + d] * vc;
      energy_case += c.velocity[3 * p + d] * c.velocity[3 * p + d] * vc;
    }
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(momentum_case[d], momentum_fine[d], 1e-12 * nf);
  EXPECT_NEAR(energy_case + variance, energy_fine, 1e-12 * energy_fine);
  EXPECT_LT(energy_case, 0.5 * energy_fine);  // random blocks of 12: most energy is variance
}

// A case point is masked when any fine point of its block is solid: its value would
// otherwise mix the solid's velocity into the fluid's mean. A ball whose fine solid points
// reach into case cells the ball's centre-based case mask keeps as fluid.
TEST(Restriction, ABlockReachingIntoASolidIsMasked) {
  const fs::path dir = fresh_dir("mpapic_test_restriction_solid");
  const SampleGrid coarse = grid_of({8, 8, 8}, 0.25, {0, 0, 0});
  const SampleGrid fine = grid_of({16, 16, 16}, 0.125, {0, 0, 0});
  const Point centre{1.03, 0.97, 1.01};
  auto ball = [&](const Point& x) {
    return std::pow(x[0] - centre[0], 2) + std::pow(x[1] - centre[1], 2) + std::pow(x[2] - centre[2], 2) < 0.33 * 0.33;
  };
  write_grid_run(dir, fine, waves, false, ball, {0.0});
  auto run = open_run(dir, coarse, "U");
  const SampledFrame f = run->load(0);
  int masked = 0, masked_with_fluid_centre = 0;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) {
        bool any_solid = false;
        for (int c = 0; c < 2; ++c)
          for (int b = 0; b < 2; ++b)
            for (int a = 0; a < 2; ++a) any_solid = any_solid || ball(fine.point(fine.index(2 * i + a, 2 * j + b, 2 * k + c)));
        const std::size_t p = coarse.index(i, j, k);
        EXPECT_EQ(f.valid[p], any_solid ? 0 : 1) << i << " " << j << " " << k;
        masked += any_solid;
        masked_with_fluid_centre += any_solid && !ball(coarse.point(p));
      }
  EXPECT_GT(masked, 0);
  EXPECT_GT(masked_with_fluid_centre, 0);  // the rule is not the case grid's own centre test
}

// Grids that do not refine the case grid are bad input (compare exits 2): the message
// names the file and says what was expected.
TEST(Restriction, GridsThatDoNotRefineTheCaseGridAreRefusedWithTheFileNamed) {
  const SampleGrid coarse = grid_of({8, 6, 4}, 0.5, {-1.0, 0.25, 2.0});
  auto message = [&](const std::string& name, const SampleGrid& g) {
    const fs::path dir = fresh_dir(name);
    write_grid_run(dir, g, waves, false, no_solid, {0.0});
    try {
      open_run(dir, coarse, "U")->load(0);
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find((dir / "fields_00000.vti").string()), std::string::npos) << m;
      return m;
    }
    ADD_FAILURE() << name << ": accepted";
    return std::string();
  };
  // 1.5 times the cells: h / spacing = 1.5.
  const std::string ratio = message("mpapic_test_restriction_ratio", grid_of({12, 9, 6}, 0.5 / 1.5, {-1.0, 0.25, 2.0}));
  EXPECT_NE(ratio.find("h / spacing = 1.5"), std::string::npos) << ratio;
  EXPECT_NE(ratio.find("integer ratio"), std::string::npos) << ratio;
  // Coarser than the case grid.
  const std::string coarser = message("mpapic_test_restriction_coarser", grid_of({4, 3, 2}, 1.0, {-1.0, 0.25, 2.0}));
  EXPECT_NE(coarser.find("integer ratio"), std::string::npos) << coarser;
  // Twice the resolution but shifted by one fine cell along y.
  const std::string shifted = message("mpapic_test_restriction_shift", grid_of({16, 12, 8}, 0.25, {-1.0, 0.5, 2.0}));
  EXPECT_NE(shifted.find("covers y in [0.5, 3.5]"), std::string::npos) << shifted;
  EXPECT_NE(shifted.find("not the case's domain"), std::string::npos) << shifted;
  // Twice the resolution over a shorter box along z.
  const std::string shorter = message("mpapic_test_restriction_short", grid_of({16, 12, 6}, 0.25, {-1.0, 0.25, 2.0}));
  EXPECT_NE(shorter.find("needs 8 cells"), std::string::npos) << shorter;
}

// `compare --case CASE --ref REF --test FINE` end to end: the reference holds the exact
// cell averages of the fine run's waves on the case grid, so after the restriction the
// two agree to round-off in every measure (velocity error, energy and enstrophy ratios),
// while the fine run's own point values differ from them by several per cent.
TEST(Restriction, CompareMeasuresAFineRunOnTheCaseGrid) {
  const fs::path root = fresh_dir("mpapic_test_restriction_compare");
  fs::create_directories(root);
  const int n = 8;
  const double h = 2 * pi / n;
  std::ofstream(root / "case.toml") << "[case]\nname = \"restriction\"\n" << test_support::periodic_box(3, n)
                                    << "[fluid]\nnu = 0.01\n[time]\nend = 0.5\noutput_interval = 0.5\n";
  const SampleGrid coarse = grid_of({n, n, n}, h, {0, 0, 0});
  const SampleGrid fine = grid_of({2 * n, 2 * n, 2 * n}, h / 2, {0, 0, 0});
  // Periodic waves of the box (wavenumbers 1..3), so the case's periodic vorticity holds.
  const Wave px{{2, -1, 1}, 0.3}, py{{1, 3, -2}, -1.1};
  const std::array<int, 3> r{2, 2, 2};
  write_grid_run(root / "fine", fine, [&](const Point& x) { return Point{px.at(x), py.at(x), 0.5}; }, false, no_solid,
                 {0.0, 0.5});
  write_grid_run(root / "reference", coarse,
                 [&](const Point& x) { return Point{px.block_mean(x, r, h / 2), py.block_mean(x, r, h / 2), 0.5}; }, false,
                 no_solid, {0.0, 0.5});
  CompareOptions o;
  o.reference = root / "reference";
  o.tests = {root / "fine"};
  o.out = root / "compare";
  o.case_file = root / "case.toml";
  run_compare(o);
  auto m = flat_metrics(read_metrics_json(root / "compare" / "metrics.json"));
  EXPECT_LT(m.at("fine.error_velocity_l2_rel"), 1e-13);
  EXPECT_NEAR(m.at("fine.kinetic_energy"), m.at("reference.kinetic_energy"), 1e-13);
  EXPECT_NEAR(m.at("fine.ratio_enstrophy"), 1.0, 1e-12);
  // The point values the restriction replaced: the block factors at these wavenumbers.
  double point_error = 0, norm = 0;
  for (std::size_t p = 0; p < coarse.size(); ++p) {
    const Point x = coarse.point(p);
    point_error += std::pow(px.at(x) - px.block_mean(x, r, h / 2), 2);
    norm += std::pow(px.block_mean(x, r, h / 2), 2);
  }
  EXPECT_GT(std::sqrt(point_error / norm), 0.03);
}
