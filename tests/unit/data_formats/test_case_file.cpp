// Case-file parsing: every shipped case loads; bad input names file, line, key and what
// was expected; --set overrides apply before validation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "data_formats/case_file.hpp"
#include "data_formats/case_geometry.hpp"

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
