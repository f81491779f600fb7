// OpenFOAM decomposition: the hierarchical split cuts the fewest cell faces (instead of
// slabs along the longest axis), the written decomposeParDict names the method and split,
// and binary writeFormat reaches controlDict.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "data_formats/case_file.hpp"
#include "openfoam_cases/foam_case.hpp"

namespace mpapic::openfoam {
namespace {

TEST(Decomposition, TheHierarchicalSplitCutsTheFewestFaces) {
  // 4 ranks on 64 x 64: 2 x 2 cuts 128 faces, slabs (4 x 1) 192.
  EXPECT_EQ(subdomain_split(4, {64, 64, 1}), (std::array<int, 3>{2, 2, 1}));
  // A long channel keeps slabs: 4 x 1 cuts 3 x 41 faces, 2 x 2 cuts 41 + 440.
  EXPECT_EQ(subdomain_split(4, {440, 41, 1}), (std::array<int, 3>{4, 1, 1}));
  EXPECT_EQ(subdomain_split(8, {32, 32, 32}), (std::array<int, 3>{2, 2, 2}));
  EXPECT_EQ(subdomain_split(6, {60, 40, 1}), (std::array<int, 3>{3, 2, 1}));
  // A prime count on a square: slabs are the only split (a tie: the fewest parts along x);
  // never more parts than cells along an axis (2 x 64: 1 x 4 cuts 6 faces, 2 x 2 cuts 66).
  EXPECT_EQ(subdomain_split(7, {64, 64, 1}), (std::array<int, 3>{1, 7, 1}));
  EXPECT_EQ(subdomain_split(4, {2, 64, 1}), (std::array<int, 3>{1, 4, 1}));
  EXPECT_EQ(subdomain_split(4, {1, 64, 1})[0], 1);
  for (int np : {1, 2, 3, 4, 6, 8, 12, 16}) {
    const auto s = subdomain_split(np, {48, 48, 48});
    EXPECT_EQ(s[0] * s[1] * s[2], np);
  }
}

TEST(Decomposition, AutoIsScotchOnlyWhereItsLibraryIsReal) {
  EXPECT_EQ(decomposition_method("auto"), scotch_works() ? "scotch" : "hierarchical");
  EXPECT_EQ(decomposition_method("simple"), "simple");
  EXPECT_EQ(decomposition_method("scotch"), "scotch");
}

TEST(Decomposition, TheCaseKeysReachTheDictionaries) {
  const std::string toml = R"(
[domain]
dim = 2
size = [1.0, 1.0]
cells = [64, 64]
boundary = { x_min = "periodic", x_max = "periodic", y_min = "periodic", y_max = "periodic" }
[fluid]
nu = 0.01
[time]
end = 0.1
output_interval = 0.05
[initial]
type = "taylor_green"
[openfoam]
np = 4
decomposition = "hierarchical"
write_format = "binary"
)";
  const Case c = parse_case(toml, "decomposition_test", {});
  const std::filesystem::path dir = std::filesystem::path(MPAPIC_BINARY_DIR) / "test_output" / "decomposition";
  std::filesystem::remove_all(dir);
  FoamOptions options;
  options.np = 4;
  write_foam_case(c, options, dir);
  auto text = [](const std::filesystem::path& f) {
    std::ifstream in(f);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const std::string d = text(dir / "system/decomposeParDict");
  EXPECT_NE(d.find(" hierarchical;"), std::string::npos) << d;
  EXPECT_NE(d.find("(2 2 1);"), std::string::npos) << d;
  EXPECT_EQ(d.find("simpleCoeffs"), std::string::npos) << d;
  EXPECT_NE(text(dir / "system/controlDict").find(" binary;"), std::string::npos);
  EXPECT_THROW(parse_case(toml, "t", {"openfoam.decomposition=\"metis\""}), CaseError);
}

}  // namespace
}  // namespace mpapic::openfoam
