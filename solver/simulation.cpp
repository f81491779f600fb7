#include "solver/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "data_formats/case_geometry.hpp"
#include "solver/apic_transfer.hpp"
#include "solver/implicit_exchange.hpp"
#include "solver/pressure_projection.hpp"

namespace mpapic {
namespace {

using Clock = std::chrono::steady_clock;

template <int Dim>
std::array<double, Dim> from_vec3(const Vec3d& x) {
  std::array<double, Dim> y;
  for (int a = 0; a < Dim; ++a) y[a] = x[a];
  return y;
}

}  // namespace

template <int Dim>
Simulation<Dim>::Simulation(const Case& c)
    : case_(c), grid_(case_grid<Dim>(c)), constraints_(build_constraints<Dim>(c, grid_)),
      v_(make_face_velocity<Dim>(grid_)), w_(make_microrotation<Dim>(grid_)),
      pressure_(grid_, GridShape<Dim>::cell_staggering()), pressure_sum_(pressure_), rng_(c.apic.seed) {
  if (c.domain.dim != Dim) throw std::invalid_argument("Simulation<" + std::to_string(Dim) + "> given a " + std::to_string(c.domain.dim) + "D case");
  ProjectionSetup<Dim> setup;
  setup.grid = grid_;
  setup.face_fraction = constraints_.open_fraction;
  for (int a = 0; a < Dim; ++a)
    for (int s = 0; s < 2; ++s) setup.dirichlet[a][s] = !grid_.periodic[a] && c.domain.side(a, s == 1) == SideType::outflow;
  projection_ = std::make_unique<PressureProjection<Dim>>(setup);
  if (c.micropolar.nu_v(c.fluid.nu) > 0) viscosity_ = std::make_unique<ImplicitViscosity<Dim>>(grid_, constraints_);
  if (!c.obstacles.empty()) control_volume_ = std::make_unique<ControlVolumeForce<Dim>>(c, grid_);
  build_transfer_tables();
  seed_particles();
  transfer_to_grid();
  energy_end_ = kinetic_energy() + microrotation_energy();
}

template <int Dim>
Simulation<Dim>::~Simulation() = default;

// ---------------------------------------------------------------------------------------
// The time step.

template <int Dim>
StepReport Simulation<Dim>::advance(double dt) {
  // A zero step would divide the projection's phi by 0 (a NaN pressure), a negative one run back.
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("Simulation::advance: dt = " + std::to_string(dt) + ", expected a finite dt > 0");
  StepReport report;
  report.dt = dt;
  report.force.assign(case_.obstacles.size(), Vec3d{0, 0, 0});
  current_ = &report;
  mark_ = Clock::now();
  std::fill(pressure_sum_.data.begin(), pressure_sum_.data.end(), 0.0);
  std::vector<Vec3d> momentum_start, convection_start;
  if (control_volume_) {
    momentum_start = control_volume_->momentum(v_);
    convection_start = control_volume_->flux(v_, w_, pressure_, true, false, false);
  }
  if (reflection_splitting()) {
    // Advection-reflection (solver/advection_reflection.md): the first half step's pressure
    // impulse is applied twice (projection, then reflection), so it weighs 2 in the step's
    // force and pressure; the second half's once.
    substep(0.5 * dt, true, dt, report);
    substep(0.5 * dt, false, dt, report);
  } else {
    substep(dt, false, dt, report);
  }
  if (control_volume_) report.force_control_volume = control_volume_force(dt, momentum_start, convection_start);

  report.cfl = particle_speed_max() * dt / grid_.h;
  if (!(report.cfl <= case_.time.blowup_cfl)) {
    std::ostringstream m;
    m << "blow-up at step " << step_ << ", t = " << time_ << ", phase advection: measured CFL " << report.cfl
      << " above time.blowup_cfl = " << case_.time.blowup_cfl;
    throw BlowUp(m.str());
  }
  current_ = nullptr;
  return report;
}

// One transport-projection pass of length h_t: G2P, advection and boundary fix-up over
// h_t (the transport the last pass left pending), P2G, body force, exchange, viscosity,
// projection (and with `reflect` the reflection 2 P u* - u* the particles carry next).
// The transport opens the pass rather than closing the previous one, so every increment
// the projection removes was made over this pass's h_t: the pressure phi / h_t and the
// control volume's momentum change are rates of one interval even when dt changes.
// Forces and pressure are added to `report` as impulses over the full step dt.
template <int Dim>
void Simulation<Dim>::substep(double h_t, bool reflect, double dt, StepReport& report) {
  const bool exchange = case_.micropolar.nu_t > 0;  // nu_t = 0: plain APIC, bit for bit
  const bool on_particles = case_.micropolar.exchange_on == ExchangeOn::particle;
  const bool last = !reflect;
  double energy = energy_end_;
  StepReport part;
  part.force.assign(case_.obstacles.size(), Vec3d{0, 0, 0});

  if (transport_pending_) {
    // After a reflection (a reflection step's second pass follows its first) the reflected
    // field is carried (G2P of v_), the projected one carries.
    const bool reflected = reflection_splitting() && !reflect;
    move_particles(h_t, reflected ? &divergence_free_ : nullptr);
    if (reflected) v_ = divergence_free_;  // P2G extrapolates unreached faces from v_
    transport_pending_ = false;
    record(Phase::advection, energy);
    seed_inflow();
    record(Phase::boundary, energy);
  }
  if (exchange && on_particles) exchange_particles(h_t);  // the seed's form, before P2G
  transfer_to_grid();
  record(Phase::transfer, energy);
  apply_body_force(h_t);
  record(Phase::body_force, energy, body_forced());
  if (exchange && !on_particles) exchange_grid(h_t);
  record(Phase::exchange, energy, exchange && !on_particles);
  // The two passes of a reflection step solve different problems (pressures of opposite
  // signs, advection_reflection.md): with a predictor each predicts with its own of the last step.
  const bool pass_pressures = reflection_splitting() && incremental_splitting();
  std::vector<double>& pass_pressure = pass_pressure_[reflect ? 0 : 1];
  if (pass_pressures) {
    if (pass_pressure.size() != pressure_.size()) pass_pressure.assign(pressure_.size(), 0.0);
    pressure_.data = pass_pressure;
  }
  if (incremental_splitting()) {
    // The predictor carries the last step's pressure, so the viscous solve's no-slip is
    // not undone by a projection that would otherwise apply all of it afterwards.
    projection_->subtract_gradient(v_, constraints_.closing_velocity, pressure_.data, h_t);
    record(Phase::projection, energy);
  }
  apply_viscosity(h_t, part);
  record(Phase::viscosity, energy, viscous());
  const std::vector<Vec3d> viscous = part.force;
  if (reflect) {
    before_projection_ = v_;  // the same sizes every step: no reallocation
    // The reflection turns the pass's whole impulse, the predictor's dt grad p too:
    // u* + dt grad p is the field before any pressure acted.
    if (pass_pressures) projection_->subtract_gradient(before_projection_, constraints_.closing_velocity, pressure_.data, -h_t);
  }
  project(h_t, part);
  if (pass_pressures) pass_pressure = pressure_.data;
  // The projection's impulse phi, applied once more by the reflection.
  const double weight = (reflect ? 2.0 : 1.0) * h_t / dt;
  if (reflect) {
    divergence_free_ = v_;
    for (int a = 0; a < Dim; ++a)
      for (std::size_t l = 0; l < v_[a].size(); ++l) v_[a].data[l] = 2 * v_[a].data[l] - before_projection_[a].data[l];
  }
  record(Phase::projection, energy);  // with `reflect`, projection and reflection together
  const double share = h_t / dt;
  for (std::size_t k = 0; k < report.force.size(); ++k)
    for (int a = 0; a < Dim; ++a)
      report.force[k][a] += part.force[k][a] * share + (part.force[k][a] - viscous[k][a]) * (weight - share);
  for (std::size_t l = 0; l < pressure_.size(); ++l) pressure_sum_.data[l] += weight * pressure_.data[l];
  report.pressure_iterations += part.pressure_iterations;
  report.viscosity_iterations += part.viscosity_iterations;
  report.max_divergence = part.max_divergence;
  energy_end_ = energy;
  if (last) {
    pressure_.data = pressure_sum_.data;
    budget_.kinetic = kinetic_energy();
    budget_.microrotation = microrotation_energy();
  }

  transport_pending_ = true;  // the next pass opens with it, over its own h_t
  time_ += h_t;
  if (last) ++step_;
}

// F = rho [ -(M_end - M_start) / dt - oint (u u)_start n - oint (p I - stress)_end n + g |V_fluid| ]:
// the convective flux of the velocity the particles were advected in, pressure (the step's
// impulse / dt) and stresses of the projected end-of-step field (control_volume_force.md).
template <int Dim>
std::vector<Vec3d> Simulation<Dim>::control_volume_force(double dt, const std::vector<Vec3d>& momentum_start,
                                                         const std::vector<Vec3d>& convection_start) const {
  const std::vector<Vec3d> momentum_end = control_volume_->momentum(v_);
  const std::vector<Vec3d> surface_end = control_volume_->flux(v_, w_, pressure_, false, true, true);
  const std::vector<Vec3d> gravity = control_volume_->body_force();
  std::vector<Vec3d> f(momentum_end.size(), Vec3d{0, 0, 0});
  for (std::size_t k = 0; k < f.size(); ++k)
    for (int a = 0; a < Dim; ++a)
      f[k][a] = case_.fluid.density * (-(momentum_end[k][a] - momentum_start[k][a]) / dt - convection_start[k][a] -
                                       surface_end[k][a] + gravity[k][a]);
  return f;
}

template <int Dim>
double Simulation<Dim>::choose_dt(double next_output) const {
  double vmax = particle_speed2_max();
  for (int a = 0; a < Dim; ++a)
    for (std::size_t l : constraints_.fixed_faces[a]) vmax = std::max(vmax, v_[a].data[l] * v_[a].data[l]);
  for (int side = 0; side < 2 * Dim; ++side)  // a lid moves the fluid next to it
    if (constraints_.sides.type[side] == SideType::no_slip)
      for (double u : constraints_.sides.wall_velocity[side]) vmax = std::max(vmax, u * u);
  vmax = std::sqrt(vmax);
  double dt = vmax > 0 ? case_.time.cfl * grid_.h / vmax : case_.time.output_interval;
  if (case_.time.max_dt > 0) dt = std::min(dt, case_.time.max_dt);
  dt = std::min(dt, case_.time.output_interval);
  const double left = next_output - time_;
  // Land exactly on the output time with equal steps: a short last step would divide the
  // projection's transfer-noise part of phi by a small dt and spike the pressure (forces).
  const double steps = std::ceil(left / dt * (1 - 1e-9));
  dt = left / std::max(steps, 1.0);
  return dt;
}

// ---------------------------------------------------------------------------------------
// Phases.

template <int Dim>
std::vector<StaggeredField<Dim>*> Simulation<Dim>::channels() {
  std::vector<StaggeredField<Dim>*> ch;
  for (int a = 0; a < Dim; ++a) ch.push_back(&v_[a]);
  if (carries_microrotation())
    for (int r = 0; r < NW; ++r) ch.push_back(&w_[r]);
  return ch;
}

template <int Dim>
bool Simulation<Dim>::carries_microrotation() const {
  if (!rotation_decided_) {
    rotation_carried_ = !microrotation_dormant();
    rotation_decided_ = true;
  }
  return rotation_carried_;
}

// At nu_t = 0 no phase couples the microrotation to the flow or changes it on the grid:
// the transfers alone carry it. Zero on every particle and on the grid with no source, it
// stays zero, so P2G and G2P leave its channels out (a third of the 2D transfer work, half
// of the 3D one); the particles' and the grid's values stay the zeros they hold.
template <int Dim>
bool Simulation<Dim>::microrotation_dormant() const {
  bool zero = case_.micropolar.nu_t == 0 && !rotation_source_;
  for (int r = 0; r < NW && zero; ++r)
    zero = std::all_of(w_[r].data.begin(), w_[r].data.end(), [](double x) { return x == 0; });
  for (std::size_t pi = 0; pi < particles_.size() && zero; ++pi)
    for (int k = Dim; k < Particle<Dim>::channels; ++k) {
      zero = zero && particles_[pi].q[k] == 0;
      for (int a = 0; a < Dim; ++a) zero = zero && particles_[pi].c[k][a] == 0;
    }
  return zero;
}

template <int Dim>
void Simulation<Dim>::exchange_particles(double dt) {
  speed2_max_ = -1;
  exchange_on_particles<Dim>(case_.micropolar, dt, particles_);
}

template <int Dim>
void Simulation<Dim>::transfer_to_grid() {
  // Cell order keeps each thread's stencils in cache; every few P2Gs is enough as
  // particles move under a cell per step.
  if (p2g_calls_++ % sort_interval == 0) sort_particles();
  if (case_.apic.kernel == Kernel::linear)
    particles_to_grid<Dim, LinearKernel>(grid_, particles_, channels(), mass_, &slabs_, slab_keys_);
  else
    particles_to_grid<Dim, QuadraticKernel>(grid_, particles_, channels(), mass_, &slabs_, slab_keys_);
  constraints_.impose(v_);
  extrapolate_empty_faces(mass_);
}

// Values no particle reached (next to walls, inflow, solids) from their reached
// neighbours, layer by layer, so that G2P and the curls see smooth fields.
template <int Dim>
void Simulation<Dim>::extrapolate_empty_faces(const std::vector<StaggeredField<Dim>>& mass) {
  auto ch = channels();
  for (std::size_t c = 0; c < ch.size(); ++c) {
    StaggeredField<Dim>& f = *ch[c];
    std::vector<std::uint8_t>& known = known_;
    known.resize(f.size());
    unknown_.clear();
    const double* m = mass[c].data.data();
    const std::uint8_t* fixed = c < static_cast<std::size_t>(Dim) ? constraints_.face_fixed[c].data() : nullptr;
    // The scan in parallel (each thread its own rows: a serial one would pull the masses
    // into one core's cache), the list only where a face is missing (walls, solids, inflow).
    const auto n = static_cast<std::ptrdiff_t>(f.size());
    std::ptrdiff_t missing = 0;
#pragma omp parallel for schedule(static) reduction(+ : missing) if (n > cg_vector::parallel_threshold)
    for (std::ptrdiff_t l = 0; l < n; ++l) {
      known[l] = m[l] > 0 || (fixed && fixed[l]);
      missing += !known[l];
    }
    if (missing == 0) continue;
    for (std::size_t l = 0; l < f.size(); ++l)
      if (!known[l]) unknown_.push_back(l);
    for (int layer = 0; layer < 4 && !unknown_.empty(); ++layer) {
      fresh_.clear();
      fresh_value_.clear();
      std::size_t still = 0;  // unknown_ compacted in place to what stays unknown
      for (std::size_t u = 0; u < unknown_.size(); ++u) {
        const std::size_t l = unknown_[u];
        const Index<Dim> i = GridShape<Dim>::unlinear(f.dims, l);
        double sum = 0;
        int count = 0;
        for (int b = 0; b < Dim; ++b)
          for (int d = -1; d <= 1; d += 2) {
            Index<Dim> nb = i;
            nb[b] += d;
            if (grid_.periodic[b]) nb[b] = (nb[b] + grid_.n[b]) % grid_.n[b];
            else if (nb[b] < 0 || nb[b] >= f.dims[b]) continue;
            const std::size_t ln = GridShape<Dim>::linear(f.dims, nb);
            if (known[ln]) {
              sum += f.data[ln];
              ++count;
            }
          }
        if (count > 0) {
          fresh_.push_back(l);
          fresh_value_.push_back(sum / count);
        } else {
          unknown_[still++] = l;
        }
      }
      if (fresh_.empty()) break;
      for (std::size_t e = 0; e < fresh_.size(); ++e) {
        f.data[fresh_[e]] = fresh_value_[e];
        known[fresh_[e]] = 1;
      }
      unknown_.resize(still);
    }
  }
}

template <int Dim>
bool Simulation<Dim>::body_forced() const {
  bool g = false;
  for (int a = 0; a < Dim; ++a) g = g || case_.fluid.gravity[a] != 0;
  return g || velocity_source_ || rotation_source_;
}

template <int Dim>
void Simulation<Dim>::apply_body_force(double dt) {
  for (int a = 0; a < Dim; ++a) {
    const double g = case_.fluid.gravity[a];
    if (g == 0) continue;
    for (std::size_t l = 0; l < v_[a].size(); ++l)
      if (!constraints_.face_fixed[a][l]) v_[a].data[l] += dt * g;
  }
  const double t = time_ + 0.5 * dt;  // the substep's midpoint
  auto at = [&](const StaggeredField<Dim>& f, std::size_t l) {
    return to_vec3<Dim>(grid_.position(f.stagger, GridShape<Dim>::unlinear(f.dims, l)));
  };
  if (velocity_source_)
    for (int a = 0; a < Dim; ++a)
      for (std::size_t l = 0; l < v_[a].size(); ++l)
        if (!constraints_.face_fixed[a][l]) v_[a].data[l] += dt * velocity_source_(at(v_[a], l), t)[a];
  if (rotation_source_)
    for (int r = 0; r < NW; ++r)
      for (std::size_t l = 0; l < w_[r].size(); ++l)
        if (!constraints_.rot_fixed[r][l]) w_[r].data[l] += dt * rotation_source_(at(w_[r], l), t)[rotation_axis<Dim>(r)];
}

template <int Dim>
void Simulation<Dim>::exchange_grid(double dt) {
  // Coupled schemes also carry the eringen model's micropolar viscosity and its force on solids.
  std::vector<Vec3d> impulse(case_.obstacles.size(), Vec3d{0, 0, 0});
  const ExchangeBudget b = grid_exchange<Dim>(grid_, constraints_, case_.obstacles, case_.micropolar, viscosity_.get(),
                                              dt, 1e-10, v_, w_, &impulse, &exchange_work_);
  if (!b.converged) {
    std::ostringstream m;
    m << "blow-up at step " << step_ + 1 << ", t = " << time_ << ", phase exchange: the coupled solve stopped at relative residual "
      << b.relative_residual << " after " << b.iterations
      << " iterations (dt near the scheme's pole, dt lambda+ = 1 / implicit weight: solver/implicit_exchange.md)";
    throw BlowUp(m.str());
  }
  if (current_)
    for (std::size_t k = 0; k < impulse.size() && k < current_->force.size(); ++k)
      for (int a = 0; a < Dim; ++a) current_->force[k][a] += case_.fluid.density * impulse[k][a] / dt;
  budget_.injection += b.injection;
  budget_.dissipation += b.dissipation;
}

template <int Dim>
bool Simulation<Dim>::viscous() const {
  return viscosity_ && viscosity_phase_nu(case_.micropolar, case_.fluid.nu) > 0;
}

template <int Dim>
void Simulation<Dim>::apply_viscosity(double dt, StepReport& r) {
  if (!viscous()) return;
  const double nu_v = viscosity_phase_nu(case_.micropolar, case_.fluid.nu);
  const auto res = viscosity_->solve(nu_v * dt, case_.viscosity.tolerance, v_, case_.obstacles.size());
  r.viscosity_iterations = res.iterations;
  for (std::size_t k = 0; k < r.force.size(); ++k)
    for (int a = 0; a < Dim; ++a) r.force[k][a] += case_.fluid.density * res.impulse_on_solids[k][a] / dt;
}

template <int Dim>
void Simulation<Dim>::project(double dt, StepReport& r) {
  // Rotational form: p^{n+1} = p^n + phi / dt - nu div u*, which keeps the pressure's wall
  // trace consistent with the viscous stress (Guermond, Minev & Shen 2006).
  const bool rotational = case_.apic.predictor == PressurePredictor::rotational;
  if (rotational) {
    projection_->divergence_into(v_, constraints_.closing_velocity, rotational_);
    const double nu_v = viscosity_phase_nu(case_.micropolar, case_.fluid.nu);
    for (double& d : rotational_) d *= -nu_v;
  }
  // Reflection's two projections a step solve different problems (the half step's and the
  // reflected field's): each warm-starts from its own pass of the last step, which the
  // other pass's solution is not (channel_2d D/30: 24.4 -> 21.0 iterations a step).
  if (reflection_splitting()) {
    if (other_pass_warm_start_.size() != projection_->phi().size()) other_pass_warm_start_.assign(projection_->phi().size(), 0.0);
    std::swap(projection_->warm_start(), other_pass_warm_start_);
  }
  const ProjectionStats st = projection_->project(v_, constraints_.closing_velocity, case_.pressure.tolerance,
                                                  case_.pressure.max_iterations);
  r.pressure_iterations = st.iterations;
  const auto& phi = projection_->phi();
  // These loops in parallel, each thread on its own rows (as the projection's): serial ones
  // would pull the fields into one core's cache for the next phase's threads to fetch back.
  const bool incremental = incremental_splitting();  // pressure_ holds the previous step's, which the predictor applied
  const auto cells = static_cast<std::ptrdiff_t>(pressure_.size());
#pragma omp parallel for schedule(static) if (cells > cg_vector::parallel_threshold)
  for (std::ptrdiff_t l = 0; l < cells; ++l) {
    if (incremental) pressure_.data[l] += phi.data[l] / dt + (rotational ? rotational_[l] : 0.0);
    else pressure_.data[l] = phi.data[l] / dt;
  }
  double vmax = 0;
  for (int a = 0; a < Dim; ++a) {
    const double* u = v_[a].data.data();
    const auto n = static_cast<std::ptrdiff_t>(v_[a].size());
#pragma omp parallel for simd schedule(static) reduction(max : vmax) if (n > cg_vector::parallel_threshold)
    for (std::ptrdiff_t l = 0; l < n; ++l) vmax = std::max(vmax, std::abs(u[l]));
  }
  r.max_divergence = vmax > 0 ? st.max_divergence_after * grid_.h / vmax : 0.0;
  if (case_.obstacles.empty()) return;
  // Pressure force on each solid: p times the closed part of each cut cell's faces,
  // sum_f p_c (1 - frac_f) n_f h^(Dim-1) (the vector area of the cell's solid surface).
  const double area = std::pow(grid_.h, Dim - 1);
  for (int a = 0; a < Dim; ++a) {
    const auto& frac = constraints_.open_fraction[a];
    for (std::size_t l = 0; l < frac.size(); ++l) {
      const int ob = constraints_.face_obstacle[a][l];
      if (ob < 0 || frac.data[l] >= 1) continue;
      const Index<Dim> i = GridShape<Dim>::unlinear(frac.dims, l);
      Index<Dim> lo = i;
      lo[a] -= 1;
      if (grid_.periodic[a] && lo[a] < 0) lo[a] += grid_.n[a];
      Index<Dim> hi = i;
      if (grid_.periodic[a] && hi[a] >= grid_.n[a]) hi[a] -= grid_.n[a];
      auto cell_open = [&](const Index<Dim>& cidx) {
        for (int b = 0; b < Dim; ++b) {
          Index<Dim> up = cidx;
          up[b] += 1;
          if (grid_.periodic[b] && up[b] >= grid_.n[b]) up[b] = 0;
          if (constraints_.open_fraction[b](cidx) > 0 || constraints_.open_fraction[b](up) > 0) return true;
        }
        return false;
      };
      const double closed = (1 - frac.data[l]) * area * case_.fluid.density;
      if (lo[a] >= 0 && cell_open(lo)) r.force[ob][a] += pressure_(lo) * closed;
      if (hi[a] < grid_.n[a] && cell_open(hi)) r.force[ob][a] -= pressure_(hi) * closed;
    }
  }
}

template <int Dim>
void Simulation<Dim>::transfer_to_particles() {
  if (case_.apic.kernel == Kernel::linear) particle_pass<LinearKernel>(0, nullptr, true, false);
  else particle_pass<QuadraticKernel>(0, nullptr, true, false);
}

template <int Dim>
void Simulation<Dim>::advect(double dt) {
  particle_pass<QuadraticKernel>(dt, &v_, false, false);
}

template <int Dim>
void Simulation<Dim>::fix_boundaries() {
  particle_pass<QuadraticKernel>(0, nullptr, false, true);
  seed_inflow();
}

template <int Dim>
void Simulation<Dim>::move_particles(double dt, const FaceVelocity<Dim>* carrier) {
  if (!carrier) carrier = &v_;
  if (case_.apic.kernel == Kernel::linear) particle_pass<LinearKernel>(dt, carrier, true, true);
  else particle_pass<QuadraticKernel>(dt, carrier, true, true);
}

// Periodic wrap, walls (back onto the wall), inflow / outflow (false: removed; the first
// cell layer of an inflow side is reseeded), solids (pushed out along the distance gradient).
template <int Dim>
bool Simulation<Dim>::fix_particle(Particle<Dim>& p, double inv_h) const {
  const double h = grid_.h;
  std::array<double, Dim> position = p.x;  // a local: its stores do not alias grid_ (no reloads)
  for (int a = 0; a < Dim; ++a) {
    const double lo = grid_.origin[a], hi = lo + grid_.n[a] * h;
    double& x = position[a];
    if (grid_.periodic[a]) {
      const double len = hi - lo;
      if (x < lo) x += len;
      else if (x >= hi) x -= len;
      if (x < lo || x >= hi) {  // more than one period away (a blow-up in the making)
        x = lo + std::fmod(x - lo, len);
        if (x < lo) x += len;
      }
      if (x >= hi) x = lo;
      continue;
    }
    for (int s = 0; s < 2; ++s) {
      const int side = 2 * a + s;
      const SideType t = constraints_.sides.type[side];
      if (t == SideType::inflow && (s == 0 ? x < lo + h : x > hi - h)) return false;  // reseeded
      const bool out = s == 0 ? x < lo : x > hi;
      if (!out) continue;
      if (t == SideType::outflow) return false;
      x = s == 0 ? lo + 1e-6 * h : hi - 1e-6 * h;  // walls: back onto the wall
    }
  }
  p.x = position;
  if (cell_near_solid_.empty()) return true;
  // Only particles in cells within reach of a solid can be inside one (the distance is
  // 1-Lipschitz and cell_near_solid_ marks cells whose centre lies within a cell diagonal;
  // a particle on a cell boundary lies in both cells, so either floor may pick its cell).
  std::size_t l = 0;
  for (int a = Dim - 1; a >= 0; --a) {
    const int c = std::clamp(floor_to_int((position[a] - grid_.origin[a]) * inv_h), 0, grid_.n[a] - 1);
    l = l * static_cast<std::size_t>(grid_.n[a]) + static_cast<std::size_t>(c);
  }
  if (cell_near_solid_[l]) push_out_of_solid(p);
  return true;
}

template <int Dim>
bool Simulation<Dim>::may_remove() const {
  for (int side = 0; side < 2 * Dim; ++side) {
    const SideType t = constraints_.sides.type[side];
    if (!grid_.periodic[side / 2] && (t == SideType::inflow || t == SideType::outflow)) return true;
  }
  return false;
}

// Solids: a particle inside one is pushed out along the distance gradient (fix_particle
// calls it for particles in the cells near a solid).
template <int Dim>
void Simulation<Dim>::push_out_of_solid(Particle<Dim>& p) const {
  const double h = grid_.h;
  const Vec3d x = to_vec3<Dim>(p.x);
  const double d = solid_distance(case_, x);
  if (d < 0) {  // pushed back out along the distance gradient
    std::array<double, Dim> n{};
    double norm = 0;
    for (int a = 0; a < Dim; ++a) {
      Vec3d xp = x, xm = x;
      xp[a] += 1e-3 * h;
      xm[a] -= 1e-3 * h;
      n[a] = solid_distance(case_, xp) - solid_distance(case_, xm);
      norm += n[a] * n[a];
    }
    norm = std::sqrt(norm);
    if (norm > 0)
      for (int a = 0; a < Dim; ++a) p.x[a] += (-d + 0.05 * h) * n[a] / norm;
  }
}

// The per-particle work of G2P (kernel K), advection in `carrier` (RK2 / RK3 in its
// linear interpolation) and the boundary fix-up, each optional, in one parallel pass:
// a particle's steps only read the grid and its own state, so fusing them changes no bit.
template <int Dim>
template <class K>
void Simulation<Dim>::particle_pass(double dt, const FaceVelocity<Dim>* carrier, bool g2p, bool boundary) {
  std::vector<const StaggeredField<Dim>*> fields;
  for (auto* f : channels()) fields.push_back(f);
  std::vector<const std::vector<int>*> solid;
  if (constraints_.any_solid) {
    for (int a = 0; a < Dim; ++a) solid.push_back(&constraints_.face_solid[a]);
    for (int r = 0; r < NW; ++r) solid.push_back(&constraints_.rot_solid[r]);
  }
  const GridChannels<Dim> ch(fields, solid);
  std::array<const StaggeredField<Dim>*, Dim> vel{};
  for (int a = 0; a < Dim; ++a) vel[a] = carrier ? &(*carrier)[a] : &v_[a];
  const VelocitySampler<Dim> carried(grid_, vel);
  const bool rk3 = case_.apic.advection == Advection::rk3;
  const double inv_h = 1.0 / grid_.h;
  const auto count = static_cast<long>(particles_.size());
  const bool removal = boundary && may_remove();
  if (removal) keep_.assign(particles_.size(), 1);
  // Each particle's P2G slab from its final position, while it is in cache.
  slabs_.shape(grid_);
  slabs_.keys().resize(particles_.size());
  std::uint32_t* slab_key = slabs_.keys().data();
  double speed2 = 0;
  // Blocks of particles, each through for_each_in (kernels.hpp: AVX2 where the CPU has it),
  // four particles at a time in lanes where all four are in the interior (FourWeights,
  // VelocitySampler::at on lanes: each lane the bits of the one-particle path).
  constexpr long block = 4096;
  const long blocks = (count + block - 1) / block;
#pragma omp parallel for schedule(static) reduction(max : speed2)
  for (long bi = 0; bi < blocks; ++bi) {
    auto gather_one = [&](Particle<Dim>& p) MPAPIC_INLINE {
      const WindowWeights<Dim, K> window(grid_, inv_h, p.x);
      if (window.inside && !solid_reach_.at(window.cell)) {
        if (window.wrapped)
          for (int c = 0; c < ch.size(); ++c) window.template gather<true>(ch.layout[c], ch.data[c], p.q[c], p.c[c]);
        else
          for (int c = 0; c < ch.size(); ++c) window.template gather<false>(ch.layout[c], ch.data[c], p.q[c], p.c[c]);
      } else {
        const KernelWeights<Dim, K> k(grid_, inv_h, p.x);
        grid_to_particle<Dim, K>(grid_, k, !k.cut && !solid_reach_.at(k.cell), ch, p);
      }
    };
    // RK2 / RK3 in the carrier's linear interpolation, for one position or four in lanes.
    auto advect = [&](auto& x, auto&& sample) MPAPIC_INLINE {
      const auto k1 = sample(x);
      auto y = x;
      for (int a = 0; a < Dim; ++a) y[a] = x[a] + 0.5 * dt * k1[a];
      const auto k2 = sample(y);
      if (!rk3) {
        for (int a = 0; a < Dim; ++a) x[a] += dt * k2[a];
      } else {
        for (int a = 0; a < Dim; ++a) y[a] = x[a] - dt * k1[a] + 2 * dt * k2[a];
        const auto k3 = sample(y);
        for (int a = 0; a < Dim; ++a) x[a] += dt / 6 * (k1[a] + 4.0 * k2[a] + k3[a]);
      }
    };
    auto finish = [&](std::size_t pi) MPAPIC_INLINE {
      Particle<Dim>& p = particles_[pi];
      if (boundary && !fix_particle(p, inv_h)) {  // false only where `removal`
        keep_[pi] = 0;
        return;
      }
      slab_key[pi] = slabs_.slab_of(p.x[Dim - 1]);
      double s = 0;
      for (int a = 0; a < Dim; ++a) s += p.q[a] * p.q[a];
      speed2 = std::max(speed2, s);
    };
    auto particle = [&](std::size_t pi) MPAPIC_INLINE {
      Particle<Dim>& p = particles_[pi];
      if (g2p) gather_one(p);
      if (carrier) advect(p.x, [&](const std::array<double, Dim>& y) MPAPIC_INLINE { return carried.at(y); });
      finish(pi);
    };
    auto four = [&](std::size_t pi) MPAPIC_INLINE {
      Particle<Dim>* p[4] = {&particles_[pi], &particles_[pi + 1], &particles_[pi + 2], &particles_[pi + 3]};
      std::array<Lanes4, Dim> x;
      for (int a = 0; a < Dim; ++a) x[a] = lanes_of(p[0]->x[a], p[1]->x[a], p[2]->x[a], p[3]->x[a]);
      if (g2p) {
        const FourWeights<Dim, K> k(grid_, inv_h, x);
        bool lanes = k.inside;
        for (int l = 0; l < 4; ++l) lanes = lanes && !solid_reach_.at(k.cell[l]);
        if (lanes) {
          for (int c = 0; c < ch.size(); ++c) {
            Lanes4 value;
            std::array<Lanes4, Dim> affine;
            k.gather(ch.layout[c], ch.data[c], value, affine);
            for (int l = 0; l < 4; ++l) {
              p[l]->q[c] = value[l];
              for (int a = 0; a < Dim; ++a) p[l]->c[c][a] = affine[a][l];
            }
          }
        } else {
          for (int l = 0; l < 4; ++l) gather_one(*p[l]);
        }
      }
      if (carrier) {
        advect(x, [&](const std::array<Lanes4, Dim>& y) MPAPIC_INLINE {
          std::array<Lanes4, Dim> u;
          if (!carried.at(y, u))
            for (int l = 0; l < 4; ++l) {
              std::array<double, Dim> yl;
              for (int a = 0; a < Dim; ++a) yl[a] = y[a][l];
              const auto ul = carried.at(yl);
              for (int a = 0; a < Dim; ++a) u[a][l] = ul[a];
            }
          return u;
        });
        for (int l = 0; l < 4; ++l)
          for (int a = 0; a < Dim; ++a) p[l]->x[a] = x[a][l];
      }
      for (int l = 0; l < 4; ++l) finish(pi + static_cast<std::size_t>(l));
    };
    const auto begin = static_cast<std::size_t>(bi * block), end = static_cast<std::size_t>(std::min(count, (bi + 1) * block));
    const std::size_t quads = (end - begin) / 4;
    auto quad = [&](std::size_t k) MPAPIC_INLINE { four(begin + 4 * k); };
    for_each_in(0, quads, quad);
    for_each_in(begin + 4 * quads, end, particle);
  }
  if (removal) remove_flagged();
  slab_keys_ = particles_.size();
  // The maximum holds for the particles as they are now only after G2P and removal.
  speed2_max_ = g2p && boundary ? speed2 : -1;
}

// Removes the particles keep_ flags 0: each is replaced by the last kept one (O(removed);
// the order is restored by the next sort).
template <int Dim>
void Simulation<Dim>::remove_flagged() {
  std::size_t end = particles_.size();
  for (std::size_t pi = particles_.size(); pi-- > 0;) {
    if (keep_[pi]) continue;
    --end;
    if (pi != end) {
      particles_[pi] = particles_[end];
      slabs_.keys()[pi] = slabs_.keys()[end];
    }
  }
  particles_.resize(end);
}

template <int Dim>
void Simulation<Dim>::seed_inflow() {
  std::array<bool, 2 * Dim> inflow{};
  for (int s = 0; s < 2 * Dim; ++s) inflow[s] = !grid_.periodic[s / 2] && constraints_.sides.type[s] == SideType::inflow;
  // Inflow: the first cell layer is refilled every step with particles of the profile.
  for (int s = 0; s < 2 * Dim; ++s) {
    if (!inflow[s]) continue;
    const int axis = s / 2;
    Index<Dim> dims = grid_.n;
    dims[axis] = 1;
    for (std::size_t l = 0; l < GridShape<Dim>::count(dims); ++l) {
      Index<Dim> cell = GridShape<Dim>::unlinear(dims, l);
      cell[axis] = s % 2 == 0 ? 0 : grid_.n[axis] - 1;
      seed_cell(cell, true, s);
    }
  }
}

template <int Dim>
double Simulation<Dim>::particle_speed2_max() const {
  if (speed2_max_ < 0) {
    double s2 = 0;
    for (const auto& p : particles_) {
      double s = 0;
      for (int a = 0; a < Dim; ++a) s += p.q[a] * p.q[a];
      s2 = std::max(s2, s);
    }
    speed2_max_ = s2;
  }
  return speed2_max_;
}

template <int Dim>
double Simulation<Dim>::particle_speed_max() const {
  return std::sqrt(particle_speed2_max());
}

// Stable counting sort by cell (x fastest), the permutation applied in place by cycles:
// no second particle array (a 128^3 run at 8 per cell holds 3.6 GB of particles).
template <int Dim>
void Simulation<Dim>::sort_particles() {
  slab_keys_ = 0;
  const std::size_t n = particles_.size(), cells = grid_.cell_count();
  if (n < 2) return;
  const double inv_h = 1.0 / grid_.h;
  std::vector<std::uint32_t>& order = sort_order_;
  order.resize(n);
  auto cell_of = [&](const Particle<Dim>& p) {
    std::size_t l = 0;
    for (int a = Dim - 1; a >= 0; --a) {
      const int c = std::clamp(floor_to_int((p.x[a] - grid_.origin[a]) * inv_h), 0, grid_.n[a] - 1);
      l = l * static_cast<std::size_t>(grid_.n[a]) + static_cast<std::size_t>(c);
    }
    return l;
  };
  const auto count = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (count > 32768)
  for (long i = 0; i < count; ++i) order[i] = static_cast<std::uint32_t>(cell_of(particles_[i]));
  // order[i] <- destination of particle i (its cell read before it is overwritten)
  stable_counting_sort(n, order.data(), cells, sort_start_, sort_counts_,
                       [&](std::size_t i, std::size_t position) { order[i] = static_cast<std::uint32_t>(position); });
  if (n * sizeof(Particle<Dim>) <= sort_copy_bytes) {
    // Each particle copied once to its place: no chain of dependent swaps.
    sorted_.resize(n);
#pragma omp parallel for schedule(static) if (count > 32768)
    for (long i = 0; i < count; ++i) sorted_[order[i]] = particles_[i];
    particles_.swap(sorted_);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    while (order[i] != i) {
      const std::uint32_t j = order[i];
      std::swap(particles_[i], particles_[j]);
      std::swap(order[i], order[j]);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Seeding.

template <int Dim>
void Simulation<Dim>::seed_particles() {
  speed2_max_ = -1;
  slab_keys_ = 0;
  particles_.clear();
  particles_.reserve(grid_.cell_count() * case_.apic.particles_per_cell);
  for (std::size_t l = 0; l < grid_.cell_count(); ++l) seed_cell(GridShape<Dim>::unlinear(grid_.n, l), false, -1);
}

template <int Dim>
void Simulation<Dim>::seed_cell(const Index<Dim>& cell, bool inflow, int side) {
  const auto offsets = jittered_offsets<Dim>(case_.apic.particles_per_cell, rng_);
  const double eps = 1e-4 * grid_.h;
  // Every channel at x: one evaluation of each initial (or inflow) field per point, shared
  // by all channels (seeding 128^3 at 8 per cell evaluates 16.8 M particles x 7 points).
  using Channels = std::array<double, Particle<Dim>::channels>;
  auto fields_at = [&](const Vec3d& x) {
    Channels q{};
    const Vec3d v = inflow ? inflow_velocity(case_, side, x) : initial_velocity(case_, x);
    for (int a = 0; a < Dim; ++a) q[a] = v[a];
    if (!inflow) {
      const Vec3d w = initial_microrotation(case_, x);
      for (int r = 0; r < NW; ++r) q[Dim + r] = w[rotation_axis<Dim>(r)];
    }
    return q;
  };
  for (const auto& o : offsets) {
    Particle<Dim> p;
    for (int a = 0; a < Dim; ++a) p.x[a] = grid_.origin[a] + (cell[a] + o[a]) * grid_.h;
    const Vec3d x = to_vec3<Dim>(p.x);
    if (!case_.obstacles.empty() && solid_distance(case_, x) <= 0) continue;
    const Channels q = fields_at(x);
    for (int ch = 0; ch < Particle<Dim>::channels; ++ch) p.q[ch] = q[ch];
    // Affine vectors from the initial field's gradient (central differences).
    for (int b = 0; b < Dim; ++b) {
      Vec3d xp = x, xm = x;
      xp[b] += eps;
      xm[b] -= eps;
      const Channels qp = fields_at(xp), qm = fields_at(xm);
      for (int ch = 0; ch < Particle<Dim>::channels; ++ch) p.c[ch][b] = (qp[ch] - qm[ch]) / (2 * eps);
    }
    particles_.push_back(p);
    if (speed2_max_ >= 0) {
      double s = 0;
      for (int a = 0; a < Dim; ++a) s += p.q[a] * p.q[a];
      speed2_max_ = std::max(speed2_max_, s);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Measurements.

namespace {

// sum_l weight_l f_l^2 in fixed blocks (the same bits on any thread count), in parallel:
// a serial sum would also pull every field into one core's cache after each phase, and the
// next phase's other thread would fetch its rows back from there.
inline double weighted_square_sum(const std::vector<double>& weight, const std::vector<double>& f) {
  const double* w = weight.data();
  const double* x = f.data();
  return cg_vector::blocked_sum(
      f.size(), [&](std::size_t l) MPAPIC_INLINE {
        const Lanes4 v = load_lanes(x + l);
        return load_lanes(w + l) * v * v;
      }, [&](std::size_t l) MPAPIC_INLINE { return w[l] * x[l] * x[l]; });
}

}  // namespace

template <int Dim>
double Simulation<Dim>::kinetic_energy() const {
  double e = 0;
  for (int a = 0; a < Dim; ++a) e += weighted_square_sum(kinetic_weight_[a], v_[a].data);
  return 0.5 * e * std::pow(grid_.h, Dim);
}

template <int Dim>
double Simulation<Dim>::microrotation_energy() const {
  if (!carries_microrotation()) return 0;  // dormant: zero everywhere
  double e = 0;
  for (int r = 0; r < NW; ++r) e += weighted_square_sum(rotation_weight_[r], w_[r].data);
  return 0.5 * case_.micropolar.theta * e * std::pow(grid_.h, Dim);
}

// The energy sums double as the finiteness check: a NaN or Inf anywhere (also where the
// weight is 0) makes them non-finite, and only then are the fields scanned.
template <int Dim>
double Simulation<Dim>::energy_of(Phase p) {
  const double e = kinetic_energy() + microrotation_energy();
  if (!std::isfinite(e)) check_finite(p);
  return e;
}

// Energy weights (fluid samples 1, 1/2 per wall the sample lies on, 0 inside solids),
// the cells near solids for G2P and for the boundary fix-up.
template <int Dim>
void Simulation<Dim>::build_transfer_tables() {
  for (int a = 0; a < Dim; ++a) {
    const auto& f = v_[a];
    auto& wt = kinetic_weight_[a];
    wt.assign(f.size(), 1.0);
    for (std::size_t l = 0; l < f.size(); ++l) {
      if (constraints_.face_solid[a][l] >= 0) {
        wt[l] = 0;
        continue;
      }
      if (!grid_.periodic[a]) {
        const Index<Dim> i = GridShape<Dim>::unlinear(f.dims, l);
        if (i[a] == 0 || i[a] == grid_.n[a]) wt[l] = 0.5;
      }
    }
  }
  for (int r = 0; r < NW; ++r) {
    const auto& f = w_[r];
    auto& wt = rotation_weight_[r];
    wt.assign(f.size(), 1.0);
    for (std::size_t l = 0; l < f.size(); ++l) {
      if (constraints_.rot_solid[r][l] >= 0) {
        wt[l] = 0;
        continue;
      }
      const Index<Dim> i = GridShape<Dim>::unlinear(f.dims, l);
      for (int b = 0; b < Dim; ++b)
        if (!grid_.periodic[b] && !f.stagger[b] && (i[b] == 0 || i[b] == grid_.n[b])) wt[l] *= 0.5;
    }
  }
  if (constraints_.any_solid) {
    std::vector<const StaggeredField<Dim>*> fields;
    std::vector<const std::vector<int>*> solid;
    for (int a = 0; a < Dim; ++a) {
      fields.push_back(&v_[a]);
      solid.push_back(&constraints_.face_solid[a]);
    }
    for (int r = 0; r < NW; ++r) {
      fields.push_back(&w_[r]);
      solid.push_back(&constraints_.rot_solid[r]);
    }
    solid_reach_ = SolidReach<Dim>(grid_, fields, solid);
  }
  cell_near_solid_.clear();
  if (!case_.obstacles.empty()) {
    cell_near_solid_.assign(grid_.cell_count(), 0);
    for (std::size_t l = 0; l < grid_.cell_count(); ++l) {
      const Index<Dim> c = GridShape<Dim>::unlinear(grid_.n, l);
      Vec3d x{0, 0, 0};
      for (int a = 0; a < Dim; ++a) x[a] = grid_.origin[a] + (c[a] + 0.5) * grid_.h;
      cell_near_solid_[l] = solid_distance(case_, x) <= grid_.h;  // > sqrt(Dim)/2 h: no point of the cell inside
    }
  }
}

template <int Dim>
void Simulation<Dim>::check_finite(Phase p) const {
  auto bad = [](const auto& fields) {
    for (const auto& f : fields)
      for (double x : f.data)
        if (!std::isfinite(x)) return true;
    return false;
  };
  if (bad(v_) || bad(w_)) {
    std::ostringstream m;
    m << "blow-up at step " << step_ + 1 << ", t = " << time_ << ", phase " << phase_names[static_cast<int>(p)]
      << ": non-finite velocity or microrotation";
    throw BlowUp(m.str());
  }
}

template <int Dim>
void Simulation<Dim>::record(Phase p, double& energy_before, bool acted) {
  const auto now = Clock::now();
  seconds_[static_cast<int>(p)] += std::chrono::duration<double>(now - mark_).count();
  const bool grid_phase = p != Phase::advection && p != Phase::boundary;
  if (grid_phase && acted) {
    const double e = energy_of(p);
    budget_.change[static_cast<int>(p)] += e - energy_before;
    energy_before = e;
  }
  mark_ = Clock::now();
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace mpapic
