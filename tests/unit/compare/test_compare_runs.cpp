// mpapic compare end to end on synthetic runs with known answers: a Taylor-Green vortex
// as an "OpenFOAM" reference (cell data on a one-cell-thick hex mesh, with a point-data
// decoy) and as an "APIC" run scaled by 1.1 at other output times (paired by linear
// interpolation in time).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "compare/compare_runs.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/grid_frame.hpp"
#include "data_formats/metrics.hpp"

namespace fs = std::filesystem;
using namespace mpapic;
constexpr double pi = std::numbers::pi;

namespace {
const int N = 32;
double amp_ref(double t) { return 1.0 - t; }
double amp_test(double t) { return 1.1 * (1.0 - t); }  // linear in t: interpolation is exact

void write_case(const fs::path& f) {
  std::ofstream(f) << R"(
[case]
name = "tg_compare"
[domain]
dim = 2
size = [6.283185307179586, 6.283185307179586]
cells = [32, 32]
boundary = { x_min = "periodic", x_max = "periodic", y_min = "periodic", y_max = "periodic" }
[fluid]
nu = 0.01
[micropolar]
nu_t = 0.02
theta = 2.0
[time]
end = 0.2
output_interval = 0.1
[initial]
type = "taylor_green"
[compare]
average_from = 0.1
)";
}

void write_reference(const fs::path& dir) {
  const double h = 2 * pi / N;
  fs::create_directories(dir / "VTK");
  std::string series = R"({"file-series-version":"1.0","files":[)";
  for (int s = 0; s < 3; ++s) {
    double t = 0.1 * s;
    vtkNew<vtkUnstructuredGrid> ug;
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    for (int k = 0; k <= 1; ++k)
      for (int j = 0; j <= N; ++j)
        for (int i = 0; i <= N; ++i) pts->InsertNextPoint(i * h, j * h, k * h);
    ug->SetPoints(pts);
    auto id = [](int i, int j, int k) { return vtkIdType((k * (N + 1) + j) * (N + 1) + i); };
    vtkNew<vtkDoubleArray> cu, pu;
    cu->SetName("U"), pu->SetName("U");
    cu->SetNumberOfComponents(3), pu->SetNumberOfComponents(3);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) {
        vtkIdType c[8] = {id(i, j, 0), id(i + 1, j, 0), id(i + 1, j + 1, 0), id(i, j + 1, 0),
                          id(i, j, 1), id(i + 1, j, 1), id(i + 1, j + 1, 1), id(i, j + 1, 1)};
        ug->InsertNextCell(VTK_HEXAHEDRON, 8, c);
        double x = (i + 0.5) * h, y = (j + 0.5) * h, A = amp_ref(t);
        cu->InsertNextTuple3(A * std::sin(x) * std::cos(y), -A * std::cos(x) * std::sin(y), 0.0);
      }
    for (vtkIdType p = 0; p < ug->GetNumberOfPoints(); ++p) pu->InsertNextTuple3(5, 5, 5);  // decoy
    ug->GetCellData()->AddArray(cu);
    ug->GetPointData()->AddArray(pu);
    std::string name = "ref_" + std::to_string(s);
    fs::create_directories(dir / "VTK" / name);
    vtkNew<vtkXMLUnstructuredGridWriter> w;
    w->SetFileName((dir / "VTK" / name / "internal.vtu").c_str());
    w->SetInputData(ug);
    w->Write();
    std::ofstream(dir / "VTK" / (name + ".vtm")) << "<?xml version='1.0'?>\n<VTKFile type='vtkMultiBlockDataSet' version='1.0'>\n<vtkMultiBlockDataSet>\n"
                                                 << "<DataSet name='internal' file='" << name << "/internal.vtu' />\n</vtkMultiBlockDataSet>\n</VTKFile>\n";
    series += std::string(s ? "," : "") + "{\"name\":\"" + name + ".vtm\",\"time\":" + std::to_string(t) + "}";
  }
  std::ofstream(dir / "VTK" / "ref.vtm.series") << series << "]}";
}

void write_test(const fs::path& dir, const fs::path& case_file) {
  const double h = 2 * pi / N;
  fs::create_directories(dir);
  std::vector<PvdEntry> entries;
  for (int s = 0; s < 4; ++s) {
    double t = 0.07 * s;
    GridFrame f;
    f.dim = 2;
    f.cells = {N, N, 1};
    f.origin = {0.5 * h, 0.5 * h, 0.0};
    f.spacing = {h, h, h};
    f.time = t;
    auto& v = f.add("velocity", 3);
    auto& m = f.add("microrotation", 3);
    f.add("solid", 1);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) {
        std::size_t p = std::size_t(j) * N + i;
        double x = (i + 0.5) * h, y = (j + 0.5) * h, A = amp_test(t);
        v.values[3 * p] = A * std::sin(x) * std::cos(y);
        v.values[3 * p + 1] = -A * std::cos(x) * std::sin(y);
        m.values[3 * p + 2] = 0.5;  // microrotation energy Theta/2 * 0.25 = 0.25
      }
    char name[32];
    std::snprintf(name, sizeof name, "fields_%05d.vti", s);
    write_vti(f, dir / name);
    entries.push_back({t, name});
  }
  write_pvd(entries, dir / "fields.pvd");
  // run.json as the solver writes it: the resolved case, the overrides, and per output
  // domain integrals and running totals of the energy budget (volume (2 pi)^2).
  Case c = load_case(case_file, {"micropolar.nu_t=0.05"});
  const double V = 4 * pi * pi;
  nlohmann::json rj;
  rj["case"] = c.name;
  rj["case_toml"] = c.resolved_toml;
  rj["overrides"] = c.overrides;
  rj["frames"] = {{{"time", 0.0}, {"kinetic_energy", 0.30 * V}, {"microrotation_energy", 0.25 * V}, {"injection", 0.0},
                   {"dissipation", 0.0}, {"predicted_exchange_change", 0.0}, {"measured_change", {{"exchange", 0.0}, {"viscosity", 0.0}}}},
                  {{"time", 0.21}, {"kinetic_energy", 0.20 * V}, {"microrotation_energy", 0.20 * V}, {"injection", 0.03 * V},
                   {"dissipation", 0.01 * V}, {"predicted_exchange_change", 0.02 * V},
                   {"measured_change", {{"exchange", 0.019 * V}, {"viscosity", -0.1 * V}}}}};
  std::ofstream(dir / "run.json") << rj.dump(2);
}
}  // namespace

// Checks, against the known answers: frames paired by time (reference times 0.1, 0.2
// inside the test run's span; the test run interpolated), KE = A^2/4, ratios of the
// test (1.1 x) to the reference = 1.21 for energy-like quantities, relative velocity
// error 0.1, microrotation energy 0.25, Parseval of the time-averaged spectrum, the
// parameters of run.json's overrides, the point-data decoy never used, all files written.
TEST(CompareRuns, TaylorGreenPairAgainstKnownAnswers) {
  fs::path root = fs::temp_directory_path() / "mpapic_test_compare_runs";
  fs::remove_all(root);
  fs::create_directories(root);
  write_case(root / "case.toml");
  write_reference(root / "openfoam");
  write_test(root / "apic_nut0.05", root / "case.toml");
  compare::CompareOptions o;
  o.reference = root / "openfoam";
  o.tests = {root / "apic_nut0.05"};
  o.out = root / "compare";
  compare::run_compare(o);  // the case comes from the test run's run.json

  auto doc = read_metrics_json(root / "compare" / "metrics.json");
  auto m = flat_metrics(doc);
  ASSERT_EQ(doc["settings"]["times"].size(), 3u);  // 0, 0.1, 0.2 all inside [0, 0.21]
  EXPECT_EQ(doc["reference"]["solver"], "openfoam");
  EXPECT_EQ(doc["runs"][0]["solver"], "apic");
  EXPECT_EQ(doc["runs"][0]["label"], "apic_nut0.05");
  EXPECT_DOUBLE_EQ(doc["runs"][0]["parameters"]["nu_t"].get<double>(), 0.05);
  EXPECT_EQ(doc["grid"]["fluid_points"], N * N);
  // The energy budget of run.json, per unit mass (integrals / fluid volume).
  // One name per quantity from run.json on: injection, measured_change.<phase>.
  EXPECT_NEAR(m.at("apic_nut0.05.energy_injection"), 0.03, 1e-12);
  EXPECT_NEAR(m.at("apic_nut0.05.energy_predicted_exchange_change"), 0.02, 1e-12);
  EXPECT_NEAR(m.at("apic_nut0.05.energy_measured_change_exchange"), 0.019, 1e-12);
  EXPECT_NEAR(m.at("apic_nut0.05.energy_total_change"), 0.40 - 0.55, 1e-12);
  EXPECT_NEAR(doc["runs"][0]["energy_budget"]["per_output"][1]["measured_change"]["viscosity"].get<double>(), -0.1, 1e-12);
  EXPECT_TRUE(doc["reference"]["energy_budget"].is_null());
  // Averaged over t = 0.1, 0.2: KE = A^2/4, sampled at cell centres exactly.
  double ke_ref = (std::pow(amp_ref(0.1), 2) + std::pow(amp_ref(0.2), 2)) / 8;
  EXPECT_NEAR(m.at("openfoam.kinetic_energy"), ke_ref, 1e-12);
  EXPECT_NEAR(m.at("apic_nut0.05.kinetic_energy"), 1.21 * ke_ref, 1e-12);
  EXPECT_NEAR(m.at("apic_nut0.05.ratio_enstrophy"), 1.21, 1e-10);
  // The test run is 1.1 x the reference at every frame: the ratio of the means is exact
  // although both series fall by half over the window. The paired (delta-method) error
  // is 0; treating the two series as independent would give ~0.4.
  EXPECT_NEAR(m.at("apic_nut0.05.ratio_enstrophy_stderr"), 0.0, 1e-12);
  EXPECT_GT(m.at("openfoam.kinetic_energy_stderr"), 0.01);
  EXPECT_EQ(doc["runs"][0]["added_turbulence"]["region"], "bulk");
  EXPECT_TRUE(doc["runs"][0]["added_turbulence"]["vs_nut0"].is_null());  // no nu_t = 0 run here
  // Periodic, no solid: no wall band, the bulk is the whole domain.
  EXPECT_EQ(doc["grid"]["band_points"], 0);
  EXPECT_DOUBLE_EQ(m.at("openfoam.bulk_enstrophy"), m.at("openfoam.enstrophy"));
  EXPECT_EQ(m.count("openfoam.band_enstrophy"), 0u);
  // All Taylor-Green energy sits at |k| = sqrt 2, far below k_cut = pi / (4 h) = 4.
  EXPECT_LT(m.at("openfoam.high_k_energy"), 1e-20);
  EXPECT_NEAR(m.at("apic_nut0.05.error_velocity_l2_rel"), 0.1, 1e-10);
  EXPECT_NEAR(m.at("apic_nut0.05.microrotation_energy"), 0.25, 1e-12);
  EXPECT_EQ(m.count("openfoam.microrotation_energy"), 0u);  // null for OpenFOAM: left out
  // Enstrophy with the central-difference operator: 1/2 <omega^2> = A^2/2 (sin h / h)^2.
  double h = 2 * pi / N, fd = std::pow(std::sin(h) / h, 2);
  EXPECT_NEAR(m.at("openfoam.enstrophy"), (std::pow(amp_ref(0.1), 2) + std::pow(amp_ref(0.2), 2)) / 4 * fd, 1e-10);
  // A Taylor-Green cell pattern: 4 vortices of alternating sign in [0, 2 pi]^2.
  EXPECT_NEAR(m.at("openfoam.vortex_count"), 4, 1e-12);

  // spectra.csv: the time-averaged shell spectrum integrates to the mean KE.
  std::ifstream sp(root / "compare" / "spectra.csv");
  std::string line;
  std::getline(sp, line);
  EXPECT_EQ(line, "run,region,kind,signal,time,k,energy");
  double sum = 0;
  while (std::getline(sp, line)) {
    if (line.rfind("openfoam,whole,shell_mean,velocity,,", 0) == 0) sum += std::stod(line.substr(line.rfind(',') + 1));
    // time, k, energy: numbers or empty (the mean is its own kind), never a word.
    std::vector<std::string> cells;
    for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = line.find(',', a);
      if (b == std::string::npos) b = line.size();
      cells.push_back(line.substr(a, b - a));
    }
    ASSERT_EQ(cells.size(), 7u) << line;
    for (int c = 4; c < 7; ++c)
      if (!cells[c].empty()) {
        std::size_t used = 0;
        std::stod(cells[c], &used);
        EXPECT_EQ(used, cells[c].size()) << line;
      }
  }
  EXPECT_NEAR(sum * doc["settings"]["shell_width"].get<double>(), ke_ref, 1e-12);
  for (auto f : {"series.csv", "pdf.csv", "images/vorticity_t0.2000.png", "images/difference_apic_nut0.05_t0.2000.png",
                 "images/vorticity_t0.1000.csv"})
    EXPECT_TRUE(fs::exists(root / "compare" / f)) << f;

  // Bad input: a missing run directory names it.
  o.tests = {root / "nothing_here"};
  try {
    compare::run_compare(o);
    FAIL() << "no error for a missing run";
  } catch (const compare::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing_here"), std::string::npos);
  }
  if (!HasFailure()) fs::remove_all(root);
}
