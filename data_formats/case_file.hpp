#pragma once
// The case file: one TOML file is the single source of truth for both solvers.
// Every key is documented in data_formats/case_file.md; load_case validates them all
// and throws CaseError with "file:line: key: expected ..., got ..." on bad input.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mpapic {

class CaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Vec3d = std::array<double, 3>;

enum class SideType { periodic, no_slip, free_slip, inflow, outflow };
// Sides in the order x_min, x_max, y_min, y_max, z_min, z_max: index 2*axis + (max ? 1 : 0).
inline constexpr std::array<const char*, 6> side_names = {"x_min", "x_max", "y_min",
                                                          "y_max", "z_min", "z_max"};
const char* to_string(SideType t);

struct DomainSpec {
  int dim = 2;
  Vec3d origin{0, 0, 0};
  Vec3d size{1, 1, 1};
  std::array<int, 3> cells{1, 1, 1};   // unused axes hold 1
  std::array<SideType, 6> boundary{};  // unused axes hold periodic
  std::array<Vec3d, 6> wall_velocity{};  // tangential velocity of no-slip walls (a lid)
  double h() const { return size[0] / cells[0]; }  // cells are cubes (validated)
  SideType side(int axis, bool max_side) const { return boundary[2 * axis + (max_side ? 1 : 0)]; }
  bool periodic(int axis) const { return axis < dim && boundary[2 * axis] == SideType::periodic; }
};

struct FluidSpec {
  double nu = 0.0;       // kinematic viscosity
  double density = 1.0;  // only scales forces
  Vec3d gravity{0, 0, 0};
};

enum class MicropolarModel { graphics, eringen };
enum class ExchangeScheme { explicit_euler, semi_implicit, implicit_euler, crank_nicolson };
// Case-file names of the exchange schemes: one table for parsing and printing.
inline const std::vector<std::pair<const char*, ExchangeScheme>>& exchange_scheme_names() {
  static const std::vector<std::pair<const char*, ExchangeScheme>> names = {
      {"explicit", ExchangeScheme::explicit_euler},
      {"semi-implicit", ExchangeScheme::semi_implicit},
      {"implicit", ExchangeScheme::implicit_euler},
      {"crank-nicolson", ExchangeScheme::crank_nicolson}};
  return names;
}
// The case-file name of `value` in one of the name tables.
template <class E>
const char* enum_name(const std::vector<std::pair<const char*, E>>& names, E value) {
  for (const auto& [name, e] : names)
    if (e == value) return name;
  return "?";
}
inline const char* exchange_scheme_name(ExchangeScheme s) { return enum_name(exchange_scheme_names(), s); }
enum class ExchangeOn { grid, particle };
enum class WallMicrorotation { no_spin, half_vorticity, rigid };

struct MicropolarSpec {
  MicropolarModel model = MicropolarModel::graphics;
  double nu_t = 0.01;  // kinematic transfer coefficient (the seed's nu_t)
  double theta = 2.0;  // microinertia (the seed's Theta)
  double gamma = 0.0;  // angular viscosity
  ExchangeScheme scheme = ExchangeScheme::semi_implicit;
  ExchangeOn exchange_on = ExchangeOn::grid;
  WallMicrorotation wall = WallMicrorotation::no_spin;
  // Viscosity acting on v: nu for the graphics model, nu + nu_t for Eringen's.
  double nu_v(double nu) const { return model == MicropolarModel::eringen ? nu + nu_t : nu; }
};

enum class Kernel { linear, quadratic };
enum class Advection { rk2, rk3 };
// Two independent choices make the pressure-transport splitting of one step.
// `splitting`: Chorin's one pass (advect dt, project), whose projection removes energy in
// proportion to dt, or advection-reflection (Zehnder, Narain & Thomaszewski 2018: advect
// dt/2, project and reflect, advect dt/2, project): 8x less projection loss at CFL 1 on the
// vortex sheet (solver/validation.md, solver/advection_reflection.md).
enum class Splitting { chorin, reflection };
// `predictor`: what each pass's predictor carries of the last pressure. `none`: nothing,
// the projection solves for the whole pressure. `incremental` (Goda 1979) and `rotational`
// (p += -nu div u*, Timmermans, Minev & van de Vosse 1996): the previous pressure gradient
// acts before the viscous solve and the projection solves for the increment, so the
// viscous solve's no-slip survives it (solver/pressure_projection.md "Incremental
// splitting"). Under reflection each pass predicts with its own last pressure and the
// whole impulse is reflected (solver/advection_reflection.md "With the increment").
enum class PressurePredictor { none, incremental, rotational };
// Case-file names of both choices, and the five names apic.splitting had before the
// predictor was a key of its own (still read, with a note): one table each.
inline const std::vector<std::pair<const char*, Splitting>>& splitting_names() {
  static const std::vector<std::pair<const char*, Splitting>> names = {{"chorin", Splitting::chorin},
                                                                       {"reflection", Splitting::reflection}};
  return names;
}
inline const std::vector<std::pair<const char*, PressurePredictor>>& pressure_predictor_names() {
  static const std::vector<std::pair<const char*, PressurePredictor>> names = {
      {"none", PressurePredictor::none}, {"incremental", PressurePredictor::incremental},
      {"rotational", PressurePredictor::rotational}};
  return names;
}
struct OldSplittingName {
  const char* name;
  Splitting splitting;
  PressurePredictor predictor;
};
inline const std::vector<OldSplittingName>& old_splitting_names() {
  static const std::vector<OldSplittingName> names = {
      {"incremental", Splitting::chorin, PressurePredictor::incremental},
      {"rotational", Splitting::chorin, PressurePredictor::rotational},
      {"incremental-reflection", Splitting::reflection, PressurePredictor::incremental}};
  return names;
}
// Which measurement of the force on an obstacle forces.csv's shared columns (<o>_fx ..
// <o>_cl, what compare reads) carry: the momentum the grid phases exchange with the cut
// cells (surface), or the momentum balance of a box around the body (control volume,
// solver/control_volume_force.md). Both are always written under their own names too.
enum class ForceMeasure { surface, control_volume };

struct ApicSpec {
  Kernel kernel = Kernel::quadratic;
  int particles_per_cell = 4;
  std::uint64_t seed = 1;
  Advection advection = Advection::rk2;
  Splitting splitting = Splitting::chorin;
  PressurePredictor predictor = PressurePredictor::none;
  ForceMeasure force = ForceMeasure::surface;
};

enum class SolidMethod { fractions, voxels };

struct PressureSpec {
  double tolerance = 1e-8;  // relative residual of the pressure Poisson solve
  int max_iterations = 500;
  SolidMethod solids = SolidMethod::fractions;
};

// The implicit viscous solve (solver/implicit_viscosity.hpp). Its relative residual is in
// velocity: 1e-8 moves c_D of channel_2d by 2e-7 of itself against 1e-10, at 8 CG
// iterations instead of 10.
struct ViscositySpec {
  double tolerance = 1e-8;
};

struct TimeSpec {
  double end = 1.0;
  double cfl = 1.0;
  double output_interval = 0.1;
  double max_dt = 0.0;       // 0: no cap besides CFL and output times
  double blowup_cfl = 5.0;   // measured CFL above this stops the run
  double checkpoint_interval = 0.0;  // simulated time between checkpoints; 0: none (a signal still writes one)
};

// taylor_green: the 2D vortex (laid in a plane in 3D); taylor_green_vortex: the 3D Taylor & Green (1937)
// vortex of the Re 1600 benchmark (Brachet et al. 1983), u = V0 (sin x cos y cos z, -cos x sin y cos z, 0).
enum class InitialType { rest, uniform, taylor_green, shear_layer, double_shear_layer, abc, taylor_green_vortex };

struct InitialSpec {
  InitialType type = InitialType::rest;
  double velocity = 1.0;       // amplitude: TG A(0), TGV V0, shear-layer U, uniform speed
  double microrotation = 0.0;  // TG B(0)
  Vec3d direction{1, 0, 0};    // uniform flow direction (normalised)
  std::string plane = "xy";    // TG plane in 3D: xy | yz | zx
  Vec3d abc{1, 1, 1};          // ABC flow coefficients A, B, C
  double thickness = 0.02;     // shear layer tanh thickness
  double perturbation = 0.01;  // shear layer: normal velocity amplitude / U
  int modes = 1;               // shear layer: perturbation wavenumber (periods per x length)
  int modes_z = 0;             // shear layer (3D): periods of its modulation per z length; 0: none
};

enum class InflowProfile { uniform, parabolic };

struct InflowSpec {
  bool given = false;
  InflowProfile profile = InflowProfile::parabolic;
  double max_velocity = 1.0;
};

enum class ObstacleShape { disc, sphere, cylinder, box };

struct ObstacleSpec {
  std::string name;
  ObstacleShape shape = ObstacleShape::disc;
  Vec3d center{0, 0, 0};
  double radius = 0.1;       // disc, sphere, cylinder
  Vec3d size{0, 0, 0};       // box edge lengths
  Vec3d axis{0, 0, 1};       // cylinder axis and rotation axis (3D); z in 2D
  double angular_velocity = 0.0;  // rad/s about axis
  // for c_D = 2 F / (rho U^2 L [* span]); default: the inflow's mean speed
  // (inflow_mean_speed), 1 without an inflow side
  double reference_velocity = 1.0;
  bool reference_velocity_given = false;  // obstacle.reference.velocity was in the case
  double reference_length = 0.2;
};

struct ProbeSpec {
  std::string name;
  Vec3d position{0, 0, 0};
};

enum class FoamMesh { matched, bodyfitted };

struct OpenFoamSpec {
  FoamMesh mesh = FoamMesh::matched;
  std::string solver = "pimpleFoam";
  double max_courant = 0.5;
  int np = 1;
  int obstacle_faces = 128;       // bodyfitted: faces around the obstacle (multiple of 4)
  double wall_cell = 0.0;         // bodyfitted: first cell height at the obstacle; 0: a quarter of the tangential spacing
  double far_cell = 0.0;          // bodyfitted: largest cell away from the obstacle; 0: 5x the cell size next to it
  // bodyfitted O-grid: false grows the cells away from the obstacle to far_cell; true
  // ("far_field = grid") sizes the ring's box and everything beyond it at the case's h, so
  // the reference has the APIC grid's resolution away from the body at any domain.cells.
  bool far_field_at_grid = false;
  std::string convection = "linear";  // div(phi,U): "linear" (Gauss linear) | "linearUpwind"
  std::string time_scheme = "backward";  // ddtSchemes default: "backward" (2nd order) | "Euler"
  // decomposeParDict method for np > 1: "auto" (scotch when OpenFOAM's scotch library is
  // real, else hierarchical) | "scotch" | "hierarchical" (split computed from the cells) | "simple" (slabs)
  std::string decomposition = "auto";
  std::string write_format = "ascii";  // controlDict writeFormat: "ascii" | "binary" (big meshes)
};

struct CompareSpec {
  double high_k_fraction = 0.25;   // energy above this fraction of the Nyquist wavenumber
  double average_from = 0.0;       // time averages start here
  std::vector<double> window;      // [x0, x1, y0, y1(, z0, z1)] for windowed spectra; empty: none
  int wall_band = 3;               // cells from walls and solids reported apart from the bulk (0: none)
  double mask_taper = 8.0;         // cells over which spectra ramp the weight up from masked points (0: sharp cut)
  double q_threshold = 0.5;        // 3D vortex count: Q > q_threshold <|Omega|^2> (compare/vortex_statistics.md)
};

struct LimitsSpec {
  std::uint64_t memory_bytes = 0;  // estimated run memory above this is refused; 0: no check
  bool memory_given = false;       // from [limits] memory_gb (else the machine's memory)
};

struct Case {
  std::filesystem::path source;  // the file it was read from
  std::string name;
  std::string description;
  DomainSpec domain;
  FluidSpec fluid;
  MicropolarSpec micropolar;
  ApicSpec apic;
  PressureSpec pressure;
  ViscositySpec viscosity;
  TimeSpec time;
  InitialSpec initial;
  InflowSpec inflow;
  std::vector<ObstacleSpec> obstacles;
  std::vector<ProbeSpec> probes;
  OpenFoamSpec openfoam;
  CompareSpec compare;
  LimitsSpec limits;
  std::map<std::string, std::pair<double, double>> benchmark;  // published intervals
  std::vector<std::string> overrides;  // the --set strings applied, in order
  std::string resolved_toml;           // the case after overrides, as TOML (for provenance)
  // What was read but would better be written otherwise (an old key name), each naming
  // file:line or the --set; the commands print them, the case still runs.
  std::vector<std::string> notes;
};

// Reads, applies `overrides` ("key=value", value in TOML syntax or a bare word for a
// string; "obstacle.0.radius=0.2" indexes arrays of tables), validates. Throws CaseError.
Case load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
Case parse_case(const std::string& toml_text, const std::string& source_name,
                const std::vector<std::string>& overrides = {});

// Peak memory of `mpapic run` on this case, estimated from the cell and particle counts.
std::uint64_t estimated_run_bytes(const Case& c);
// The machine's physical memory (0 if unknown).
std::uint64_t machine_memory_bytes();
// Well-formed UTF-8 (no overlong forms, surrogates or truncated sequences).
bool valid_utf8(const std::string& s);

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace mpapic
