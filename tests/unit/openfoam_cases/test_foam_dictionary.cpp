// The dictionary writer and field reader: what OpenFOAM reads must be what we meant.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "data_formats/foam_dictionary.hpp"

namespace mpapic {
namespace {

std::filesystem::path scratch(const std::string& name) {
  auto p = std::filesystem::path(MPAPIC_BINARY_DIR) / "test_scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

// A nonuniform field must come back bit for bit: initial fields compare to the analytic
// function exactly only if the text holds every digit (shortest round-trip printing).
TEST(FoamDictionary, NonuniformVectorFieldRoundTripsExactly) {
  std::vector<std::array<double, 3>> v;
  for (int i = 0; i < 50; ++i) v.push_back({std::sin(0.1 * i) / 3.0, -1e-17 * i, 1.0 / (i + 1)});
  std::vector<std::array<double, 3>> face{{0.1, 0.2, 0.3}, {1e300, -2.5e-300, 0}};
  FoamDictionary d;
  d.set("dimensions", foam::dimensions({0, 1, -1, 0, 0, 0, 0})).set("internalField", foam::vector_field(v));
  auto& b = d.sub("boundaryField");
  b.sub("inlet").set("type", "fixedValue").set("value", foam::vector_field(face));
  b.sub("wall").set("type", "noSlip");
  auto dir = scratch("roundtrip");
  write_foam_file(dir / "U", "volVectorField", "U", d, "0");
  FoamFieldValues r = read_foam_field(dir / "U");
  ASSERT_EQ(r.internal.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(r.internal[i], v[i]) << i;
  ASSERT_EQ(r.patches.count("inlet"), 1u);
  EXPECT_EQ(r.patches["inlet"], face);
  EXPECT_EQ(r.patches.count("wall"), 0u);
}

// OpenFOAM writes lists of equal values as N{value}, scalars without parentheses, and
// comments anywhere: the reader takes all of them.
TEST(FoamDictionary, ReadsOpenFoamCompactListsAndComments) {
  auto dir = scratch("compact");
  std::ofstream(dir / "p") << "FoamFile { version 2.0; format ascii; class volScalarField; object p; }\n"
                              "/* block */ dimensions [0 2 -2 0 0 0 0];\n// line\n"
                              "internalField nonuniform List<scalar> 3(1.5 -2 3e-3);\n"
                              "boundaryField { top { type fixedValue; value nonuniform List<scalar> 4{0.25}; }\n"
                              " side { type cyclic; } }\n";
  FoamFieldValues r = read_foam_field(dir / "p");
  ASSERT_EQ(r.internal.size(), 3u);
  EXPECT_EQ(r.internal[1][0], -2.0);
  EXPECT_EQ(r.internal[2][0], 3e-3);
  ASSERT_EQ(r.patches["top"].size(), 4u);
  EXPECT_EQ(r.patches["top"][3][0], 0.25);
}

TEST(FoamDictionary, ReaderRejectsAShortList) {
  auto dir = scratch("short");
  std::ofstream(dir / "U") << "internalField nonuniform List<vector> 3((0 0 0) (1 1 1));\n";
  EXPECT_THROW(read_foam_field(dir / "U"), std::runtime_error);
}

// The layout OpenFOAM expects: header, "key value;", nested braces, named list items.
TEST(FoamDictionary, WritesEntriesSubDictionariesAndNamedListItems) {
  FoamDictionary a;
  a.set("name", "fluid").set("action", "new");
  FoamDictionary d;
  d.set("endTime", 8.0).set("deltaT", 1e-4).sub("PIMPLE").set("nCorrectors", 2);
  d.sub("solvers").sub("pFinal").directive("$p;").set("relTol", 0);
  d.set("actions", foam::list({foam::named("", a)}, true));
  d.set("nu", foam::dimensioned({0, 2, -1, 0, 0, 0, 0}, 1e-3));
  d.set("endTime", 4.0);  // replaced in place
  std::string t = foam_file_text("dictionary", "controlDict", d, "system");
  EXPECT_NE(t.find("FoamFile\n{\n    version         2.0;\n    format          ascii;\n    class           dictionary;\n"
                   "    location        \"system\";\n    object          controlDict;\n}"),
            std::string::npos) << t;
  EXPECT_NE(t.find("endTime         4;\n"), std::string::npos) << t;
  EXPECT_EQ(t.find("endTime         8"), std::string::npos);
  EXPECT_NE(t.find("PIMPLE\n{\n    nCorrectors     2;\n}"), std::string::npos) << t;
  EXPECT_NE(t.find("pFinal\n    {\n        $p;\n        relTol          0;\n    }"), std::string::npos) << t;
  EXPECT_NE(t.find("nu              [0 2 -1 0 0 0 0] 0.001;"), std::string::npos) << t;
  EXPECT_NE(t.find("(\n    {\n        name            fluid;"), std::string::npos) << t;
}

}  // namespace
}  // namespace mpapic
