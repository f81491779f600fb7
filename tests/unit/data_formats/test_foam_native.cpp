// Reading OpenFOAM cases as they are kept (data_formats/foam_native.hpp): the icoFoam
// cavity run here on 2 ranks and left decomposed, in ascii and in binary, against the
// same run reconstructed by reconstructPar. Fails (never skips) without OpenFOAM.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <tuple>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>

#include "data_formats/foam_dictionary.hpp"
#include "data_formats/foam_native.hpp"
#include "tests/support/openfoam_cavity.hpp"

namespace fs = std::filesystem;

namespace {

// Cell centre (vertex mean) -> U, so meshes whose cells come in another order (processor
// by processor) compare cell by cell. Keys on a 1e-7 lattice (cells are 0.005 wide).
using CentreKey = std::tuple<long, long, long>;
std::map<CentreKey, std::array<double, 3>> velocity_by_centre(vtkUnstructuredGrid* mesh) {
  std::map<CentreKey, std::array<double, 3>> out;
  vtkDataArray* u = mesh->GetCellData()->GetArray("U");
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < mesh->GetNumberOfCells(); ++c) {
    mesh->GetCellPoints(c, ids);
    double centre[3] = {0, 0, 0}, x[3];
    for (vtkIdType q = 0; q < ids->GetNumberOfIds(); ++q) {
      mesh->GetPoint(ids->GetId(q), x);
      for (int a = 0; a < 3; ++a) centre[a] += x[a] / double(ids->GetNumberOfIds());
    }
    std::array<double, 3> v;
    u->GetTuple(c, v.data());
    out[{std::lround(centre[0] * 1e7), std::lround(centre[1] * 1e7), std::lround(centre[2] * 1e7)}] = v;
  }
  return out;
}

// reconstructPar in a copy of the decomposed case, its processor*/ removed: the same
// values as one reconstructed case.
fs::path reconstructed_copy(const fs::path& decomposed, const std::string& tag) {
  fs::path dir = decomposed.parent_path() / (decomposed.filename().string() + "_" + tag);
  fs::remove_all(dir);
  fs::copy(decomposed, dir, fs::copy_options::recursive);
  const std::string cmd = "cd '" + dir.string() + "' && reconstructPar > log.reconstructPar 2>&1";
  if (std::system(cmd.c_str()) != 0) return {};
  for (int p = 0; fs::exists(dir / ("processor" + std::to_string(p))); ++p) fs::remove_all(dir / ("processor" + std::to_string(p)));
  return dir;
}

void expect_decomposed_reads_as_reconstructed(bool binary) {
  const std::string tag = binary ? "native_binary" : "native_ascii";
  const fs::path dir = mpapic::testing::run_cavity_as_kept(tag, 2, binary);
  ASSERT_FALSE(dir.empty()) << "OpenFOAM (blockMesh, decomposePar, mpirun, icoFoam) did not run: see " << mpapic::testing::cavity_dir(tag);
  const fs::path whole = reconstructed_copy(dir, "reconstructed");
  ASSERT_FALSE(whole.empty()) << "reconstructPar failed";

  mpapic::FoamCaseReader decomposed(dir, "U"), reconstructed(whole, "U");
  ASSERT_TRUE(decomposed.layout().decomposed);
  EXPECT_EQ(decomposed.layout().processors, 2);
  EXPECT_FALSE(reconstructed.layout().decomposed);
  // Every time folder of the run, t = 0 included: 0, 0.005, 0.01.
  for (auto* r : {&decomposed, &reconstructed}) {
    ASSERT_EQ(r->layout().times.size(), 3u);
    EXPECT_DOUBLE_EQ(r->layout().times[0], 0.0);
    EXPECT_DOUBLE_EQ(r->layout().times[2], 0.01);
  }
  auto d_mesh = decomposed.internal_mesh(2), r_mesh = reconstructed.internal_mesh(2);
  ASSERT_EQ(d_mesh->GetNumberOfCells(), 400);
  ASSERT_EQ(r_mesh->GetNumberOfCells(), 400);
  // 21 x 21 x 2 points; the decomposed mesh repeats the 21 x 2 on the processor boundary.
  EXPECT_EQ(r_mesh->GetNumberOfPoints(), 882);
  EXPECT_EQ(d_mesh->GetNumberOfPoints(), 924);
  EXPECT_EQ(d_mesh->GetPointData()->GetNumberOfArrays(), 0);  // cell data only

  // The decomposed read holds the reconstructed case's values cell by cell, bit for bit
  // (the same numbers parsed the same way)...
  auto d = velocity_by_centre(d_mesh), r = velocity_by_centre(r_mesh);
  ASSERT_EQ(d.size(), 400u);
  ASSERT_EQ(r.size(), 400u);
  for (auto& [key, v] : r) {
    auto it = d.find(key);
    ASSERT_NE(it, d.end()) << "a reconstructed cell centre is not in the decomposed mesh";
    for (int q = 0; q < 3; ++q) EXPECT_EQ(it->second[q], v[q]);
  }
  // ...which are the values OpenFOAM wrote, to VTK's float32, against mpapic's own field
  // reader (data_formats/foam_dictionary.hpp, ascii and binary) in the cells' file order.
  const auto written = mpapic::read_foam_field(whole / "0.01" / "U").internal;
  ASSERT_EQ(written.size(), 400u);
  const auto diff = mpapic::testing::field_difference(r_mesh->GetCellData()->GetArray("U"), written);
  EXPECT_GT(diff.largest_value, 1e-3);  // the lid has set the fluid moving
  EXPECT_LE(diff.largest_difference, 1e-7 * diff.largest_value);
  EXPECT_GT(diff.largest_difference, 0.0) << "float32 rounding expected (VTK 9.1's reader holds float32)";

  // reconstructPar run in place: both layouts hold every time, the reconstructed one is read.
  const std::string in_place = "cd '" + dir.string() + "' && reconstructPar > log.reconstructPar 2>&1";
  ASSERT_EQ(std::system(in_place.c_str()), 0);
  EXPECT_FALSE(mpapic::inspect_foam_case(dir, "U").decomposed);
  fs::remove_all(dir);
  fs::remove_all(whole);
}

void expect_error(const fs::path& dir, const std::string& field, const std::vector<std::string>& words) {
  try {
    mpapic::FoamCaseReader r(dir, field);
    ADD_FAILURE() << dir << " was read";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(dir.string()), std::string::npos) << what;
    for (auto& w : words) EXPECT_NE(what.find(w), std::string::npos) << "expected '" << w << "' in: " << what;
  }
}

}  // namespace

TEST(FoamNative, DecomposedAsciiCaseReadsAsReconstructed) { expect_decomposed_reads_as_reconstructed(false); }

TEST(FoamNative, DecomposedBinaryCaseReadsAsReconstructed) { expect_decomposed_reads_as_reconstructed(true); }

// writeCompression on: the time folders hold U.gz; read as the plain files would be.
TEST(FoamNative, CompressedFieldsAreRead) {
  const fs::path dir = mpapic::testing::run_cavity_as_kept("native_gz", 1, false, true);
  ASSERT_FALSE(dir.empty()) << "OpenFOAM (blockMesh, icoFoam) did not run";
  ASSERT_TRUE(fs::exists(dir / "0.01" / "U.gz"));
  mpapic::FoamCaseReader r(dir, "U");
  ASSERT_EQ(r.layout().times.size(), 3u);
  auto mesh = r.internal_mesh(2);
  ASSERT_EQ(mesh->GetNumberOfCells(), 400);
  ASSERT_EQ(std::system(("cd '" + dir.string() + "' && gunzip 0.01/U.gz").c_str()), 0);
  const auto diff = mpapic::testing::field_difference(mesh->GetCellData()->GetArray("U"), mpapic::read_foam_field(dir / "0.01" / "U").internal);
  EXPECT_GT(diff.largest_value, 1e-3);
  EXPECT_LE(diff.largest_difference, 1e-7 * diff.largest_value);
  fs::remove_all(dir);
}

// A folder that is not an OpenFOAM case, a case without a mesh, and one whose time
// folders do not hold the field: each error names the folder and what is missing.
TEST(FoamNative, MissingPiecesAreNamed) {
  const fs::path dir = mpapic::testing::run_cavity_as_kept("native_errors", 1, false);
  ASSERT_FALSE(dir.empty()) << "OpenFOAM (blockMesh, icoFoam) did not run";
  EXPECT_FALSE(mpapic::FoamCaseReader(dir, "U").layout().decomposed);
  expect_error(dir, "UMean", {"no time folder holds the field UMean", "--foam-velocity"});
  expect_error(dir / "constant", "U", {"not an OpenFOAM case", "system/controlDict"});
  expect_error(dir / "nowhere", "U", {"no such folder"});
  fs::remove_all(dir / "constant/polyMesh");
  expect_error(dir, "U", {"no mesh", "constant/polyMesh"});
  fs::remove_all(dir);
}
