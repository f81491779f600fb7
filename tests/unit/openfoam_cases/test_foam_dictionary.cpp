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

// writeFormat binary: header and keywords stay text, each List<scalar> / List<vector>
// holds raw little-endian doubles between its parentheses (0/C of writeCellCentres).
TEST(FoamDictionary, ReadsBinaryListsBitForBit) {
  auto dir = scratch("binary");
  const std::vector<double> v{0.1, -2.0 / 3.0, 1e-300, 4.0, 5.5, -0.0};
  const std::vector<double> p{1.0 / 7.0, 2.0};
  auto raw = [](const std::vector<double>& x) { return std::string(reinterpret_cast<const char*>(x.data()), x.size() * 8); };
  std::ofstream(dir / "C", std::ios::binary)
      << "FoamFile\n{\n    version 2.0;\n    format      binary;\n    arch        \"LSB;label=32;scalar=64\";\n"
         "    class volVectorField;\n    object C;\n}\ndimensions [0 1 0 0 0 0 0];\n\n"
      << "internalField   nonuniform List<vector> 2(" << raw(v) << ");\n"
      << "boundaryField\n{\n    top\n    {\n        type calculated;\n        value nonuniform List<scalar> 2(" << raw(p)
      << ");\n    }\n}\n";
  FoamFieldValues r = read_foam_field(dir / "C");
  ASSERT_EQ(r.internal.size(), 2u);
  EXPECT_EQ(r.internal[0], (std::array<double, 3>{v[0], v[1], v[2]}));
  EXPECT_EQ(r.internal[1], (std::array<double, 3>{v[3], v[4], v[5]}));
  ASSERT_EQ(r.patches["top"].size(), 2u);
  EXPECT_EQ(r.patches["top"][0][0], p[0]);
  // A list cut short is an error naming the file, not a read past the end.
  std::ofstream(dir / "cut", std::ios::binary)
      << "FoamFile { format binary; }\ninternalField nonuniform List<vector> 3(" << raw(v) << ");\n";
  try {
    read_foam_field(dir / "cut");
    ADD_FAILURE() << "a short binary list was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cut: cannot read the binary field"), std::string::npos) << e.what();
  }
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
