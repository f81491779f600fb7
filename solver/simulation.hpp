#pragma once
// The micropolar APIC solver: state, one time step, and the measurements the run writes.
// The step (Simulation::advance) reads top to bottom as DESIGN.md "Discretization" says.

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "data_formats/case_file.hpp"
#include "solver/apic_transfer.hpp"
#include "solver/control_volume_force.hpp"
#include "solver/grid_constraints.hpp"
#include "solver/implicit_viscosity.hpp"
#include "solver/micropolar_exchange.hpp"
#include "solver/mimetic_curl.hpp"
#include "solver/particles.hpp"

namespace mpapic {

template <int Dim>
class PressureProjection;
struct Checkpoint;  // data_formats/checkpoint.hpp

// NaN/Inf or a CFL far over its limit: names the step, the time and the phase.
class BlowUp : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Phase { transfer, body_force, exchange, viscosity, projection, advection, boundary, count };
inline constexpr std::array<const char*, 7> phase_names = {"transfer", "body_force", "exchange", "viscosity",
                                                           "projection", "advection", "boundary"};

// Energies (per unit density, integrated over the domain) and the exchange's predicted terms.
struct EnergyBudget {
  double kinetic = 0;        // 1/2 |v|^2 on the grid after projection
  double microrotation = 0;  // Theta/2 |w|^2
  double injection = 0;      // sum over steps of (nu_t/2)|curl v|^2 dt
  double dissipation = 0;    // sum over steps of (nu_t/2)|curl v - 2w|^2 dt
  // Measured change of E = kinetic + microrotation in each phase, summed over steps.
  std::array<double, static_cast<int>(Phase::count)> change{};
};

struct StepReport {
  double dt = 0;
  int pressure_iterations = 0;
  int viscosity_iterations = 0;
  double max_divergence = 0;  // after projection, max |div v| h / max |v|
  double cfl = 0;             // max |v| dt / h measured after the step
  std::vector<Vec3d> force;   // per obstacle: force on the solid (pressure + viscous), times density
  // The same force from the momentum balance of a box around each obstacle
  // (solver/control_volume_force.md), times density: a second measurement, not on the wall.
  std::vector<Vec3d> force_control_volume;
};

template <int Dim>
class Simulation {
 public:
  static constexpr int NW = MicropolarLayout<Dim>::rotation_components;
  static constexpr long sort_interval = 8;  // P2Gs between sorts of the particles by cell
  // Sorts move the particles into a second array up to this size (a copy each, in parallel);
  // larger sets (128^3 at 8 a cell: 3.6 GB) are permuted in place, one swap chain at a time.
  static constexpr std::size_t sort_copy_bytes = std::size_t{1} << 30;
  explicit Simulation(const Case& c);
  ~Simulation();

  // dt from CFL and max_dt, shortened to land exactly on `next_output`.
  double choose_dt(double next_output) const;
  // One full step: G2P, advection and boundary fix-up over dt (the transport the last
  // step left pending; none on the first), P2G, body force, exchange, viscosity,
  // projection; with apic.splitting = reflection twice over dt/2, the first projection
  // followed by a reflection. After it the grid holds the step's end and the particles
  // wait to be moved by the next step's dt. Throws BlowUp.
  StepReport advance(double dt);

  // The phases, public so tests can run a step with one of them left out.
  void exchange_particles(double dt);       // exchange_on = particle: before P2G
  void transfer_to_grid();                  // P2G + prescribed values + extrapolation
  void apply_body_force(double dt);
  // A body force given in space and time, beside the case's gravity: the rates dv/dt and
  // dw/dt it adds at (x, t), applied by apply_body_force at the middle of each substep.
  // For manufactured solutions (tests/unit/solver/test_manufactured_solution.cpp); not
  // checkpointed. An empty function adds nothing.
  using SourceField = std::function<Vec3d(const Vec3d& x, double t)>;
  void set_body_force(SourceField velocity, SourceField microrotation = {}) {
    velocity_source_ = std::move(velocity);
    rotation_source_ = std::move(microrotation);
    rotation_decided_ = false;
  }
  void exchange_grid(double dt);            // exchange_on = grid
  void apply_viscosity(double dt, StepReport& r);
  void project(double dt, StepReport& r);
  void transfer_to_particles();             // G2P
  void advect(double dt);
  void fix_boundaries();                    // per-particle fix-up, removal, inflow reseeding
  // G2P, advection and the per-particle boundary fix-up (with removal) in one pass over
  // the particles; the same as transfer_to_particles(); advect(dt); and fix_boundaries()
  // without its reseeding. `carrier`: the velocity the particles are advected in (default
  // the grid velocity G2P reads).
  void move_particles(double dt, const FaceVelocity<Dim>* carrier = nullptr);
  void seed_inflow();                       // refills the first cell layer of inflow sides
  // max |v_p| over the particles (kept from move_particles when nothing changed since).
  double particle_speed_max() const;
  double particle_speed2_max() const;  // its square

  // Grid energy E = 1/2 |v|^2 + Theta/2 |w|^2 (fluid faces; wall faces weigh 1/2).
  double kinetic_energy() const;
  double microrotation_energy() const;

  // Exact restart (solver/simulation_checkpoint.cpp): every piece of state a later step
  // reads (particles, grid fields, the pressure warm start, RNG, step counters, budget),
  // so a restored run continues bit for bit. restore_state throws std::runtime_error naming
  // what does not fit this case.
  void save_state(Checkpoint& c) const;
  void restore_state(const Checkpoint& c);

  const Case& spec() const { return case_; }
  const GridShape<Dim>& grid() const { return grid_; }
  const GridConstraints<Dim>& constraints() const { return constraints_; }
  FaceVelocity<Dim>& velocity() { return v_; }
  const FaceVelocity<Dim>& velocity() const { return v_; }
  Microrotation<Dim>& microrotation() {
    rotation_decided_ = false;  // the caller may set values: decided again when asked
    return w_;
  }
  const Microrotation<Dim>& microrotation() const { return w_; }
  const StaggeredField<Dim>& pressure() const { return pressure_; }  // kinematic, phi / dt
  std::vector<Particle<Dim>>& particles() {
    speed2_max_ = -1;  // the caller may change velocities (and microrotations, positions)
    rotation_decided_ = false;
    slab_keys_ = 0;
    return particles_;
  }
  const std::vector<Particle<Dim>>& particles() const { return particles_; }
  const EnergyBudget& budget() const { return budget_; }
  // The channels P2G and G2P carry: Dim velocity components, and the microrotation's
  // unless it is dormant (zero at nu_t = 0 with no source: it stays zero).
  int transfer_channels() const { return carries_microrotation() ? Particle<Dim>::channels : Dim; }
  const std::array<double, static_cast<int>(Phase::count)>& phase_seconds() const { return seconds_; }
  double time() const { return time_; }
  long step_index() const { return step_; }
  // Face open fraction the projection uses (1 fluid, 0 closed).
  const FaceVelocity<Dim>& face_fraction() const { return fraction_; }

 private:
  void substep(double h_t, bool reflect, double dt, StepReport& report);
  // The control-volume force of a step of length dt, given the momentum in each box and
  // the convective flux out of it at the start of the step.
  std::vector<Vec3d> control_volume_force(double dt, const std::vector<Vec3d>& momentum_start,
                                          const std::vector<Vec3d>& convection_start) const;
  void seed_particles();
  void seed_cell(const Index<Dim>& cell, bool inflow, int side);
  void extrapolate_empty_faces(const std::vector<StaggeredField<Dim>>& mass);
  template <class K>
  void particle_pass(double dt, const FaceVelocity<Dim>* carrier, bool g2p, bool boundary);
  // Inlined into the particle pass's AVX2 loop (kernels.hpp); the rare push out of a
  // solid is a call. false: remove it.
  MPAPIC_INLINE inline bool fix_particle(Particle<Dim>& p, double inv_h) const;  // inv_h = 1 / h
  void push_out_of_solid(Particle<Dim>& p) const;
  bool incremental_splitting() const { return case_.apic.predictor != PressurePredictor::none; }
  bool reflection_splitting() const { return case_.apic.splitting == Splitting::reflection; }
  bool may_remove() const;  // some side's fix-up removes particles (inflow, outflow)
  void remove_flagged();
  void sort_particles();
  void build_transfer_tables();
  double energy_of(Phase p);  // E = kinetic + microrotation, and the finiteness check
  void check_finite(Phase p) const;
  // The phase's time and energy change; acted = false: it left the grid as it was (its
  // change is 0 without a sum over the grid).
  void record(Phase p, double& energy_before, bool acted = true);
  bool body_forced() const;  // gravity or a source: apply_body_force acts
  bool viscous() const;      // a viscosity solve: apply_viscosity acts
  // The channels P2G and G2P carry: velocity, and microrotation unless it is dormant.
  std::vector<StaggeredField<Dim>*> channels();
  // !microrotation_dormant(), decided once and again after anything that may change w.
  bool carries_microrotation() const;
  bool microrotation_dormant() const;

  Case case_;
  GridShape<Dim> grid_;
  GridConstraints<Dim> constraints_;
  FaceVelocity<Dim> v_;
  Microrotation<Dim> w_;
  StaggeredField<Dim> pressure_;
  StaggeredField<Dim> pressure_sum_;  // the step's pressure impulse / dt, summed over its projections
  std::vector<double> rotational_;     // predictor "rotational": -nu div v* before the projection (reused)
  std::vector<double> other_pass_warm_start_;  // splitting "reflection": the other pass's last phi
  // reflection with a predictor: each pass's pressure of the last step, its predictor's
  std::array<std::vector<double>, 2> pass_pressure_;
  FaceVelocity<Dim> fraction_, solid_velocity_;
  ExchangeWorkspace<Dim> exchange_work_;  // the grid exchange's arrays, kept across steps
  std::vector<Particle<Dim>> particles_;
  // Transfer state kept across steps: P2G masses, slab bins, the cells near solids
  // (G2P general path; boundary fix-up calls solid_distance only there), removal flags.
  std::vector<StaggeredField<Dim>> mass_;
  ParticleSlabs slabs_;
  SolidReach<Dim> solid_reach_;
  std::vector<std::uint8_t> cell_near_solid_, keep_;
  std::vector<std::uint32_t> sort_order_;  // sort_particles scratch
  std::vector<Particle<Dim>> sorted_;      // sort_particles' destination where it is small enough
  std::vector<std::size_t> sort_start_, sort_counts_;
  mutable double speed2_max_ = -1;  // max |v_p|^2, < 0: unknown
  long p2g_calls_ = 0;               // particles are sorted by cell every sort_interval P2Gs
  std::size_t slab_keys_ = 0;        // leading particles whose slabs_ key the particle pass set
  // false: the microrotation is zero and stays so (microrotation_dormant); decided again
  // by carries_microrotation() after anything that may change it.
  mutable bool rotation_carried_ = true, rotation_decided_ = false;
  // Energy weights per sample: 0 inside solids, 1/2 per wall the sample sits on.
  std::array<std::vector<double>, Dim> kinetic_weight_;
  std::array<std::vector<double>, NW> rotation_weight_;
  // extrapolate_empty_faces scratch
  std::vector<std::uint8_t> known_;
  std::vector<std::size_t> unknown_, fresh_;
  std::vector<double> fresh_value_;
  UniformStream rng_;
  std::unique_ptr<PressureProjection<Dim>> projection_;
  std::unique_ptr<ImplicitViscosity<Dim>> viscosity_;
  std::unique_ptr<ControlVolumeForce<Dim>> control_volume_;  // null without obstacles
  EnergyBudget budget_;
  std::array<double, static_cast<int>(Phase::count)> seconds_{};
  double time_ = 0;
  long step_ = 0;
  double energy_end_ = 0;  // grid energy at the end of the previous step (after projection)
  // The particles' G2P + advection of the last pass waits for the next pass's h_t
  // (substep); after a reflection (the second pass of a reflection step) they carry v_
  // (reflected) in divergence_free_. before_projection_: the reflection's u*.
  bool transport_pending_ = false;
  FaceVelocity<Dim> divergence_free_, before_projection_;
  StepReport* current_ = nullptr;
  SourceField velocity_source_, rotation_source_;  // set_body_force
  std::chrono::steady_clock::time_point mark_;
};

}  // namespace mpapic
