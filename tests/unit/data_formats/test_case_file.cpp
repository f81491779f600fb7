// Case-file parsing: every shipped case loads; bad input names file, line, key and what
// was expected; --set overrides apply before validation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <algorithm>

#include "data_formats/case_file.hpp"
#include "data_formats/case_geometry.hpp"
#include "tests/support/case_text.hpp"

using namespace mpapic;

namespace {

const std::string minimal = R"(
[domain]
dim = 2
size = [2.0, 1.0]
cells = [32, 16]
boundary = { x_min = "periodic", x_max = "periodic", y_min = "free-slip", y_max = "free-slip" }

[time]
end = 1.0
output_interval = 0.1
)";

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_case(text, "bad.toml", overrides);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CaseFile, EveryShippedCaseLoads) {
  int n = 0;
  for (auto& entry : std::filesystem::directory_iterator(std::string(MPAPIC_SOURCE_DIR) + "/cases")) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    Case c = load_case(entry.path());
    EXPECT_FALSE(c.name.empty());
    EXPECT_GT(c.domain.h(), 0);
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(CaseFile, DefaultsFollowTheSeed) {
  Case c = parse_case(minimal, "m.toml");
  EXPECT_EQ(c.micropolar.theta, 2.0);
  EXPECT_EQ(c.micropolar.nu_t, 0.01);
  EXPECT_EQ(c.micropolar.model, MicropolarModel::graphics);
  EXPECT_EQ(c.domain.side(1, true), SideType::free_slip);
  EXPECT_TRUE(c.domain.periodic(0));
  EXPECT_FALSE(c.domain.periodic(1));
  EXPECT_DOUBLE_EQ(c.domain.h(), 1.0 / 16);
  EXPECT_EQ(c.name, "m");
}

TEST(CaseFile, OverridesApplyBeforeValidation) {
  Case c = parse_case(minimal, "m.toml", {"micropolar.nu_t=0.02", "domain.cells=[64,32]", "initial.type=shear_layer"});
  EXPECT_EQ(c.micropolar.nu_t, 0.02);
  EXPECT_EQ(c.domain.cells[0], 64);
  EXPECT_EQ(c.initial.type, InitialType::shear_layer);
  EXPECT_NE(error_of(minimal, {"micropolar.nu_t=-1"}).find("--set micropolar.nu_t=-1: micropolar.nu_t: expected a number >= 0"),
            std::string::npos)
      << error_of(minimal, {"micropolar.nu_t=-1"});
  EXPECT_NE(error_of(minimal, {"nonsense"}).find("expected key=value"), std::string::npos);
}

TEST(CaseFile, OverrideIndexesArraysOfTables) {
  std::string text = minimal + "[[obstacle]]\nshape = \"disc\"\ncenter = [1.0, 0.5]\nradius = 0.1\n";
  Case c = parse_case(text, "m.toml", {"obstacle.0.radius=0.2"});
  ASSERT_EQ(c.obstacles.size(), 1u);
  EXPECT_EQ(c.obstacles[0].radius, 0.2);
  EXPECT_NE(error_of(text, {"obstacle.3.radius=0.2"}).find("expected an index from 0 to 0"), std::string::npos);
}

TEST(CaseFile, ErrorsNameFileLineKeyAndExpectation) {
  std::string text = minimal + "[micropolar]\nnu_t = \"lots\"\n";
  std::string e = error_of(text);
  EXPECT_NE(e.find("bad.toml:12: micropolar.nu_t: expected a number >= 0, got the string \"lots\""), std::string::npos) << e;
}

TEST(CaseFile, UnknownKeySuggestsNearest) {
  std::string e = error_of(minimal + "[micropolar]\nnut = 0.01\n");
  EXPECT_NE(e.find("unknown key micropolar.nut (did you mean micropolar.nu_t?)"), std::string::npos) << e;
  e = error_of(minimal + "[micropolr]\nnu_t = 0.01\n");
  EXPECT_NE(e.find("unknown key micropolr (did you mean micropolar?)"), std::string::npos) << e;
}

TEST(CaseFile, RefusesInconsistentCases) {
  std::string one_sided = minimal;
  one_sided.replace(one_sided.find("x_max = \"periodic\""), 18, "x_max = \"outflow\"");
  EXPECT_NE(error_of(one_sided).find("periodic on both x_min and x_max or on neither"), std::string::npos) << error_of(one_sided);

  std::string inflow = minimal;
  inflow.replace(inflow.find("x_min = \"periodic\", x_max = \"periodic\""), 38, "x_min = \"inflow\", x_max = \"outflow\"");
  EXPECT_NE(error_of(inflow).find("an [inflow] table"), std::string::npos) << error_of(inflow);

  std::string outside = minimal + "[[obstacle]]\nshape = \"disc\"\ncenter = [1.95, 0.5]\nradius = 0.1\n";
  EXPECT_NE(error_of(outside).find("obstacle[0].center: expected an obstacle that lies inside the domain"), std::string::npos)
      << error_of(outside);

  std::string q = minimal + "[compare]\nq_threshold = 0\n";
  EXPECT_NE(error_of(q).find("compare.q_threshold: expected a number > 0"), std::string::npos) << error_of(q);

  std::string syntax = minimal + "[time\n";
  EXPECT_NE(error_of(syntax).find("bad.toml:11"), std::string::npos) << error_of(syntax);
}

TEST(CaseGeometry, TaylorGreenIsTheExactSolutionsInitialState) {
  Case c = parse_case(minimal, "m.toml", {"initial.type=taylor_green", "initial.microrotation=0.5"});
  Vec3d x{0.3, 1.1, 0};
  Vec3d v = initial_velocity(c, x);
  EXPECT_DOUBLE_EQ(v[0], std::sin(0.3) * std::cos(1.1));
  EXPECT_DOUBLE_EQ(v[1], -std::cos(0.3) * std::sin(1.1));
  EXPECT_DOUBLE_EQ(initial_microrotation(c, x)[2], 0.5 * std::sin(0.3) * std::sin(1.1));
}

// The 3D shear layer: v carries (1 + cos(kz z)) / 2, so it vanishes on the planes
// kz z = pi (no 2D mode alone: the oblique modes are seeded) and is the 2D wave at z = 0;
// u does not depend on z. modes_z is refused in 2D, naming the key.
TEST(CaseGeometry, ShearLayerPerturbationIsModulatedAlongZIn3D) {
  Case c = load_case(std::filesystem::path(MPAPIC_SOURCE_DIR) / "cases/vortex_sheet_3d.toml");
  ASSERT_EQ(c.initial.modes_z, 2);
  const double x = 0.3, y = 0.52;  // near the layer, where the perturbation lives
  Vec3d at0 = initial_velocity(c, {x, y, 0.0});
  Vec3d node = initial_velocity(c, {x, y, 0.25});   // kz z = pi with 2 periods in Lz = 1
  Vec3d half = initial_velocity(c, {x, y, 0.125});  // kz z = pi / 2: half the amplitude
  EXPECT_GT(std::abs(at0[1]), 1e-3);
  EXPECT_NEAR(node[1], 0.0, 1e-15);
  EXPECT_NEAR(half[1], 0.5 * at0[1], 1e-15);
  EXPECT_DOUBLE_EQ(at0[0], node[0]);
  Case flat = load_case(std::filesystem::path(MPAPIC_SOURCE_DIR) / "cases/vortex_sheet_3d.toml", {"initial.modes_z=0"});
  EXPECT_DOUBLE_EQ(initial_velocity(flat, {x, y, 0.25})[1], at0[1]);
  std::string m;
  try {
    parse_case(minimal, "m.toml", {"initial.type=shear_layer", "initial.modes_z=1"});
  } catch (const CaseError& e) {
    m = e.what();
  }
  EXPECT_NE(m.find("initial.modes_z"), std::string::npos) << m;
}

// The 3D Taylor-Green vortex of the Re 1600 benchmark: the field at a point, and the two
// integrals its DNS reference starts from (tests/reference/tgv_re1600_dns.csv, t = 0):
// E = 1/2 <|u|^2> = 1/8 and enstrophy 1/2 <|omega|^2> = 3/8 on the periodic cube, with
// div u = 0. Midpoint sums of a trigonometric polynomial of degree 2 on 16 points per
// period are exact, so both integrals hold to rounding; a field with w != 0, a missing
// factor or the 2D vortex's (sin x cos y, -cos x sin y) fails one of them.
const std::string tgv_case = test_support::taylor_green_vortex(16, 2.0, 1.0);

TEST(CaseGeometry, TaylorGreenVortexIsTheBenchmarksInitialField) {
  Case c = parse_case(tgv_case, "tgv.toml");
  ASSERT_EQ(c.initial.type, InitialType::taylor_green_vortex);
  Vec3d x{0.3, 1.1, 2.5};
  Vec3d v = initial_velocity(c, x);
  EXPECT_DOUBLE_EQ(v[0], 2.0 * std::sin(0.3) * std::cos(1.1) * std::cos(2.5));
  EXPECT_DOUBLE_EQ(v[1], -2.0 * std::cos(0.3) * std::sin(1.1) * std::cos(2.5));
  EXPECT_EQ(v[2], 0.0);
  EXPECT_EQ(initial_microrotation(c, x), (Vec3d{0, 0, 0}));

  // Vorticity and divergence by central differences of the analytic field (step d), the
  // integrals by the midpoint rule on n^3 points.
  const int n = 16;
  const double L = 2 * std::numbers::pi, d = 1e-5;
  auto u = [&](double a, double b, double e) { return initial_velocity(c, {a, b, e}); };
  double energy = 0, enstrophy = 0, max_div = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double a = (i + 0.5) * L / n, b = (j + 0.5) * L / n, e = (k + 0.5) * L / n;
        const Vec3d p = u(a, b, e);
        energy += 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        auto dd = [&](int comp, int axis) {
          Vec3d lo{a, b, e}, hi{a, b, e};
          lo[axis] -= d, hi[axis] += d;
          return (u(hi[0], hi[1], hi[2])[comp] - u(lo[0], lo[1], lo[2])[comp]) / (2 * d);
        };
        const double wx = dd(2, 1) - dd(1, 2), wy = dd(0, 2) - dd(2, 0), wz = dd(1, 0) - dd(0, 1);
        enstrophy += 0.5 * (wx * wx + wy * wy + wz * wz);
        max_div = std::max(max_div, std::abs(dd(0, 0) + dd(1, 1) + dd(2, 2)));
      }
  energy /= n * n * n, enstrophy /= n * n * n;
  EXPECT_NEAR(energy, 4.0 * 0.125, 1e-12);  // V0^2 / 8
  EXPECT_NEAR(enstrophy, 4.0 * 0.375, 1e-8);  // 3 V0^2 / 8 (difference error ~d^2)
  EXPECT_LT(max_div, 1e-8);
}

TEST(CaseFile, TaylorGreenVortexRefusesWhatItCannotMean) {
  // Only in 3D: the message names the key, what is expected and the 2D type instead.
  std::string e = error_of(minimal, {"initial.type=taylor_green_vortex"});
  EXPECT_NE(e.find("initial.type: expected \"taylor_green_vortex\" only in 3D"), std::string::npos) << e;
  EXPECT_NE(e.find("\"taylor_green\""), std::string::npos) << e;
  // It starts with w = 0: a B(0) would be silently ignored, so it is refused.
  e = error_of(tgv_case, {"initial.microrotation=0.5"});
  EXPECT_NE(e.find("initial.microrotation: expected 0 with type \"taylor_green_vortex\""), std::string::npos) << e;
  EXPECT_NE(e.find("got"), std::string::npos) << e;
  e = error_of(tgv_case, {"initial.type=taylor_green_vortx"});
  EXPECT_NE(e.find("initial.type"), std::string::npos) << e;
  EXPECT_NE(e.find("taylor_green_vortex"), std::string::npos) << e;
}

TEST(CaseGeometry, FluidCellRuleAndRigidWallVelocity) {
  std::string text = minimal + "[[obstacle]]\nshape = \"disc\"\ncenter = [1.0, 0.5]\nradius = 0.1\nangular_velocity = -10.0\n";
  Case c = parse_case(text, "m.toml");
  // h = 1/16: cell (15, 7) has its centre at (0.96875, 0.46875), 0.044 from the centre.
  EXPECT_FALSE(fluid_cell(c, {15, 7, 0}));
  EXPECT_TRUE(fluid_cell(c, {0, 0, 0}));
  Vec3d v = obstacle_velocity(c.obstacles[0], {1.1, 0.5, 0});
  EXPECT_NEAR(v[0], 0, 1e-15);
  EXPECT_NEAR(v[1], -1.0, 1e-15);  // clockwise: -10 rad/s x 0.1 m
}

// Input that used to be accepted and go wrong later: integers past 2^31 wrapped, grids too
// large to allocate aborted, names broke CSV headers, a --set key with an empty part named
// nothing, invalid UTF-8 ended a run unrecorded. Each is refused now, naming the key.
namespace {
const std::string with_probe = minimal + R"(
[[probe]]
name = "centre"
position = [1.0, 0.5]
)";
std::string limits_error(const std::vector<std::string>& overrides) { return error_of(with_probe, overrides); }
}  // namespace

// 2147483648 passed ">= 1" as a 64-bit value and became -2147483648 as an int: 0 pressure
// iterations, status "completed".
TEST(CaseFile, IntegersAreRangeCheckedBeforeNarrowing) {
  EXPECT_EQ(parse_case(with_probe, "m.toml", {"pressure.max_iterations=2147483647"}).pressure.max_iterations, 2147483647);
  for (const char* v : {"2147483648", "4294967297", "9223372036854775807"}) {
    const std::string e = limits_error({std::string("pressure.max_iterations=") + v});
    EXPECT_NE(e.find("pressure.max_iterations: expected an integer from 1 to 2147483647"), std::string::npos) << e;
  }
  EXPECT_NE(limits_error({"initial.type=rest", "initial.modes=4294967296"}).find("initial.modes"), std::string::npos);
  EXPECT_NE(limits_error({"openfoam.np=4294967297"}).find("openfoam.np"), std::string::npos);
  EXPECT_NE(limits_error({"openfoam.obstacle_faces=4294967312"}).find("openfoam.obstacle_faces"), std::string::npos);
  EXPECT_NE(limits_error({"domain.dim=4294967298"}).find("domain.dim"), std::string::npos);
  // cells are read as numbers: 1e20 passed "integer >= 4" and its cast to int was undefined.
  EXPECT_NE(limits_error({"domain.cells=[1e20,1e20]", "domain.size=[1,1]"}).find("domain.cells"), std::string::npos);
}

// cells = [100000, 100000] was accepted and aborted in the allocator (exit 134); now the
// estimate is checked against the machine's memory or [limits] memory_gb first.
TEST(CaseFile, GridsBeyondTheMemoryLimitAreRefusedWithTheEstimate) {
  const Case ok = parse_case(with_probe, "m.toml");
  EXPECT_GT(ok.limits.memory_bytes, 0u);  // the machine's memory
  EXPECT_GT(estimated_run_bytes(ok), 32u * 16u * 4u * 8u);
  const std::string e = limits_error({"domain.cells=[100000,50000]"});
  EXPECT_NE(e.find("domain.cells: expected a grid that fits in memory: 100000 x 50000 cells"), std::string::npos) << e;
  EXPECT_NE(e.find("need about"), std::string::npos) << e;
  EXPECT_NE(e.find("TB"), std::string::npos) << e;
  const std::string l = limits_error({"limits.memory_gb=0.05", "domain.cells=[1024,512]"});
  EXPECT_NE(l.find("limits.memory_gb"), std::string::npos) << l;
  EXPECT_NE(l.find("domain.cells"), std::string::npos) << l;
  EXPECT_EQ(limits_error({"limits.memory_gb=1000", "domain.cells=[1024,512]"}), "");
  EXPECT_NE(limits_error({"limits.memory_gb=-1"}).find("limits.memory_gb: expected a number > 0"), std::string::npos);
  // More cells than the solver's int index holds, even with the memory to spare.
  EXPECT_NE(limits_error({"limits.memory_gb=1e12", "domain.cells=[131072,65536]"})
                .find("at most 2^31 - 1 cells in total"),
            std::string::npos);
}

// "a,b" and "a\nb" broke the headers of probes.csv / forces.csv.
TEST(CaseFile, NamesThatHeadCsvColumnsHaveNoSeparators) {
  for (const char* bad : {R"("a,b")", R"("a\nb")", R"("a\"b")", R"("")", R"("tab\there")"}) {
    const std::string e = limits_error({std::string("probe.0.name=") + bad});
    EXPECT_NE(e.find("probe[0].name: expected a non-empty name without commas, quotes or control characters"),
              std::string::npos)
        << bad << ": " << e;
  }
  const std::string with_obstacle = with_probe + R"(
[[obstacle]]
name = "disc"
shape = "disc"
center = [1.0, 0.5]
radius = 0.1
)";
  EXPECT_NE(error_of(with_obstacle, {"obstacle.0.name=\"x,y\""}).find("obstacle[0].name"), std::string::npos);
  EXPECT_EQ(parse_case(with_obstacle, "m.toml", {"obstacle.0.name=cylinder_1"}).obstacles[0].name, "cylinder_1");
}

// "--set .nu_t=1" said "unknown key  (known keys ...)": the empty part is named now.
TEST(CaseFile, SetKeysWithAnEmptyPartAreNamed) {
  for (const char* s : {".nu_t=1", "micropolar..nu_t=1", "micropolar.=1", "micropolar.nu_t.=1"}) {
    const std::string e = limits_error({s});
    EXPECT_NE(e.find(std::string("--set ") + s), std::string::npos) << e;
    EXPECT_NE(e.find("has an empty part"), std::string::npos) << e;
  }
}

// A bare word from --set went into the case unchecked; nlohmann::json then threw on
// dumping run.json after every frame was written.
TEST(CaseFile, StringsMustBeValidUtf8) {
  EXPECT_NE(limits_error({"case.name=\xff\xfe"}).find("expected valid UTF-8"), std::string::npos);
  EXPECT_EQ(parse_case(with_probe, "m.toml", {"case.name=gr\xc3\xbc\xc3\x9f"}).name, "gr\xc3\xbc\xc3\x9f");
  EXPECT_TRUE(valid_utf8("plain ascii"));
  EXPECT_TRUE(valid_utf8("\xe2\x82\xac\xf0\x9f\x98\x80"));  // euro sign, an emoji
  EXPECT_FALSE(valid_utf8("\xc0\xaf"));          // overlong "/"
  EXPECT_FALSE(valid_utf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(valid_utf8("\xe2\x82"));          // truncated
  EXPECT_FALSE(valid_utf8("\xf4\x90\x80\x80"));  // past U+10FFFF
}

// Found by the bad-case generator: obstacle.0.radius = 2147483648 was refused on
// obstacle[0].center; the key at fault is the radius.
TEST(CaseFile, AnObstacleWiderThanTheDomainIsRefusedOnItsSize) {
  const std::string with_obstacle = minimal + R"(
[[obstacle]]
shape = "disc"
center = [1.0, 0.5]
radius = 0.1
)";
  const std::string e = error_of(with_obstacle, {"obstacle.0.radius=2147483648"});
  EXPECT_NE(e.find("obstacle[0].radius: expected an obstacle smaller than the domain"), std::string::npos) << e;
  EXPECT_NE(error_of(with_obstacle, {"obstacle.0.center=[1.0,0.05]"}).find("obstacle[0].center"), std::string::npos);
}

// apic.splitting (transport: one pass or reflection) and apic.predictor (none,
// incremental, rotational) are two keys; the three old names that combined them still
// read as exactly that combination, with a note naming the line, and beside
// apic.predictor an old name is refused (it would say the predictor twice).
TEST(CaseFile, SplittingAndPredictorAreTwoKeysAndTheOldNamesAreAliases) {
  const Case plain = parse_case(minimal, "s.toml");
  EXPECT_EQ(plain.apic.splitting, Splitting::chorin);
  EXPECT_EQ(plain.apic.predictor, PressurePredictor::none);
  EXPECT_TRUE(plain.notes.empty());
  const Case both = parse_case(minimal + "[apic]\nsplitting = \"reflection\"\npredictor = \"rotational\"\n", "s.toml");
  EXPECT_EQ(both.apic.splitting, Splitting::reflection);
  EXPECT_EQ(both.apic.predictor, PressurePredictor::rotational);
  EXPECT_TRUE(both.notes.empty());
  for (const auto& old : old_splitting_names()) {
    const Case c = parse_case(minimal + "[apic]\nsplitting = \"" + old.name + "\"\n", "s.toml");
    EXPECT_EQ(c.apic.splitting, old.splitting) << old.name;
    EXPECT_EQ(c.apic.predictor, old.predictor) << old.name;
    ASSERT_EQ(c.notes.size(), 1u) << old.name;
    EXPECT_NE(c.notes[0].find("s.toml:12: apic.splitting = \"" + std::string(old.name) + "\" is the old name of"),
              std::string::npos)
        << c.notes[0];
    const Case set = parse_case(minimal, "s.toml", {std::string("apic.splitting=") + old.name});
    EXPECT_EQ(set.apic.predictor, old.predictor) << old.name;
    ASSERT_EQ(set.notes.size(), 1u);
    EXPECT_NE(set.notes[0].find("--set apic.splitting="), std::string::npos) << set.notes[0];
  }
  const Case incremental_reflection = parse_case(minimal + "[apic]\nsplitting = \"incremental-reflection\"\n", "s.toml");
  EXPECT_NE(incremental_reflection.notes[0].find("apic.splitting = \"reflection\" with apic.predictor = \"incremental\""),
            std::string::npos)
      << incremental_reflection.notes[0];
  std::string e = error_of(minimal + "[apic]\nsplitting = \"incremental\"\npredictor = \"rotational\"\n");
  EXPECT_NE(e.find("bad.toml:13: apic.predictor: expected no apic.predictor beside apic.splitting = \"incremental\""),
            std::string::npos)
      << e;
  e = error_of(minimal + "[apic]\nsplitting = \"chorn\"\n");
  EXPECT_NE(e.find("apic.splitting: expected one of \"chorin\", \"reflection\", got the string \"chorn\""),
            std::string::npos)
      << e;
  e = error_of(minimal + "[apic]\npredictor = \"goda\"\n");
  EXPECT_NE(e.find("apic.predictor: expected one of \"none\", \"incremental\", \"rotational\""), std::string::npos) << e;
}
