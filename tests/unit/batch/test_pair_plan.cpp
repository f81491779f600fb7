// mpapic pair's plan: run directory names, and the key that decides whether an OpenFOAM
// reference can be reused. Reusing a stale reference would compare APIC against a
// different flow, so the key must change with every key OpenFOAM reads and with none of
// the APIC-only ones.
#include <gtest/gtest.h>

#include "batch/pair_plan.hpp"

using namespace mpapic;

namespace {
const std::string case_path = std::string(MPAPIC_SOURCE_DIR) + "/cases/vortex_sheet_2d.toml";
std::string key(const std::vector<std::string>& sets, const std::string& mesh = "matched", int np = 1) {
  return foam_reference_key(load_case(case_path, sets), mesh, np);
}
}  // namespace

TEST(PairPlan, RunLabels) {
  auto runs = plan_runs({"0", "0.01", "0.02"}, {});
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[1].label, "apic_nut0.01");
  EXPECT_EQ(runs[1].overrides, std::vector<std::string>{"micropolar.nu_t=0.01"});
  runs = plan_runs({"0.01"}, {"2"});
  EXPECT_EQ(runs[0].label, "apic_nut0.01");  // one theta: short name
  EXPECT_EQ(runs[0].overrides.back(), "micropolar.theta=2");
  runs = plan_runs({"0", "0.01"}, {"1", "4"});
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[3].label, "apic_nut0.01_theta4");
  EXPECT_THROW(plan_runs({"0.01", "0.01"}, {}), CaseError);
  EXPECT_THROW(plan_runs({"-0.01"}, {}), CaseError);
  EXPECT_THROW(plan_runs({"abc"}, {}), CaseError);
  EXPECT_THROW(plan_runs({"0.01"}, {"0"}), CaseError);
  EXPECT_THROW(plan_runs({}, {}), CaseError);
}

TEST(PairPlan, FoamKeyIgnoresApicOnlyKeys) {
  const std::string k0 = key({});
  EXPECT_EQ(k0.size(), 16u);
  EXPECT_EQ(k0, key({"micropolar.nu_t=0.02"}));
  EXPECT_EQ(k0, key({"micropolar.theta=4", "micropolar.model=eringen"}));
  EXPECT_EQ(k0, key({"apic.particles_per_cell=8"}));
  EXPECT_EQ(k0, key({"compare.average_from=1.0"}));
}

TEST(PairPlan, FoamKeyFollowsWhatOpenFoamReads) {
  const std::string k0 = key({});
  EXPECT_NE(k0, key({"fluid.nu=5e-4"}));
  EXPECT_NE(k0, key({"time.end=2.0"}));
  EXPECT_NE(k0, key({"domain.cells=[128, 64]"}));
  EXPECT_NE(k0, key({"obstacle.0.angular_velocity=-5.0"}));
  EXPECT_NE(k0, key({"openfoam.max_courant=0.25"}));
  EXPECT_NE(k0, key({}, "bodyfitted"));
  EXPECT_NE(k0, key({}, "matched", 2));
}
