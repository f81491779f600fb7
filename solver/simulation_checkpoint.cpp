// Simulation state into and out of a Checkpoint (data_formats/checkpoint.hpp), for exact
// restart. What is stored is what a later step reads and the constructor cannot rebuild
// from the case: the particles in their order (sums run in particle order), the grid
// fields (P2G leaves unreached faces to extrapolation from them), the pressure and the
// projection's warm start (the CG stops at a tolerance, so its start point shows in the
// bits), the RNG (inflow reseeding), the P2G count (sorting cadence), the energy budget,
// and whether the particles' transport is still to come (it opens the next step).
#include <algorithm>
#include <random>
#include <sstream>
#include <stdexcept>

#include "data_formats/checkpoint.hpp"
#include "solver/pressure_projection.hpp"
#include "solver/simulation.hpp"

namespace mpapic {
namespace {

const std::vector<double>& array_of(const Checkpoint& c, const std::string& name, std::size_t expected) {
  const auto it = c.arrays.find(name);
  if (it == c.arrays.end()) throw std::runtime_error("no array '" + name + "' (not a checkpoint of mpapic run?)");
  if (it->second.size() != expected)
    throw std::runtime_error("array '" + name + "' holds " + std::to_string(it->second.size()) + " values, this case needs " +
                             std::to_string(expected) + " (written for other domain.cells or another dimension?)");
  return it->second;
}

std::int64_t integer_of(const Checkpoint& c, const std::string& name) {
  const auto it = c.integers.find(name);
  if (it == c.integers.end() || it->second.size() != 1)
    throw std::runtime_error("no integer '" + name + "' (not a checkpoint of mpapic run?)");
  return it->second[0];
}

}  // namespace

template <int Dim>
void Simulation<Dim>::save_state(Checkpoint& c) const {
  constexpr int C = Particle<Dim>::channels;
  const std::size_t n = particles_.size();
  std::vector<double> x(n * Dim), q(n * C), g(n * C * Dim);
  for (std::size_t p = 0; p < n; ++p) {
    const Particle<Dim>& pt = particles_[p];
    for (int a = 0; a < Dim; ++a) x[p * Dim + a] = pt.x[a];
    for (int k = 0; k < C; ++k) {
      q[p * C + k] = pt.q[k];
      for (int a = 0; a < Dim; ++a) g[(p * C + k) * Dim + a] = pt.c[k][a];
    }
  }
  c.arrays["particles/x"] = std::move(x);
  c.arrays["particles/q"] = std::move(q);
  c.arrays["particles/c"] = std::move(g);
  for (int a = 0; a < Dim; ++a) c.arrays["grid/velocity_" + std::to_string(a)] = v_[a].data;
  for (int r = 0; r < NW; ++r) c.arrays["grid/microrotation_" + std::to_string(r)] = w_[r].data;
  c.arrays["grid/pressure"] = pressure_.data;
  c.arrays["grid/projection_warm_start"] = projection_->phi().data;
  if (!other_pass_warm_start_.empty()) c.arrays["grid/projection_warm_start_other_pass"] = other_pass_warm_start_;
  for (int k = 0; k < 2; ++k)
    if (!pass_pressure_[k].empty()) c.arrays["grid/pass_pressure_" + std::to_string(k)] = pass_pressure_[k];
  c.arrays["budget/values"] = {budget_.kinetic, budget_.microrotation, budget_.injection, budget_.dissipation};
  c.arrays["budget/change"] = std::vector<double>(budget_.change.begin(), budget_.change.end());
  c.arrays["phase_seconds"] = std::vector<double>(seconds_.begin(), seconds_.end());
  c.arrays["scalars"] = {time_, energy_end_, speed2_max_};
  c.integers["step"] = {step_};
  c.integers["p2g_calls"] = {p2g_calls_};
  c.integers["transport_pending"] = {transport_pending_ ? 1 : 0};
  c.integers["dimension"] = {Dim};
  std::ostringstream rng;
  rng << rng_.engine();
  c.attributes["rng"] = rng.str();
}

template <int Dim>
void Simulation<Dim>::restore_state(const Checkpoint& c) {
  constexpr int C = Particle<Dim>::channels;
  if (integer_of(c, "dimension") != Dim)
    throw std::runtime_error("written by a " + std::to_string(integer_of(c, "dimension")) + "D run, this case is " +
                             std::to_string(Dim) + "D");
  const auto xs = c.arrays.find("particles/x");
  if (xs == c.arrays.end() || xs->second.size() % Dim != 0) throw std::runtime_error("no array 'particles/x' of " + std::to_string(Dim) + "-vectors");
  const std::size_t n = xs->second.size() / Dim;
  const auto& q = array_of(c, "particles/q", n * C);
  const auto& g = array_of(c, "particles/c", n * C * Dim);
  std::vector<Particle<Dim>> restored(n);
  for (std::size_t p = 0; p < n; ++p) {
    Particle<Dim>& pt = restored[p];
    for (int a = 0; a < Dim; ++a) pt.x[a] = xs->second[p * Dim + a];
    for (int k = 0; k < C; ++k) {
      pt.q[k] = q[p * C + k];
      for (int a = 0; a < Dim; ++a) pt.c[k][a] = g[(p * C + k) * Dim + a];
    }
  }
  for (int a = 0; a < Dim; ++a) v_[a].data = array_of(c, "grid/velocity_" + std::to_string(a), v_[a].size());
  for (int r = 0; r < NW; ++r) w_[r].data = array_of(c, "grid/microrotation_" + std::to_string(r), w_[r].size());
  pressure_.data = array_of(c, "grid/pressure", pressure_.size());
  projection_->warm_start() = array_of(c, "grid/projection_warm_start", projection_->phi().size());
  // Written by reflection runs after their first step; absent, the next solve starts cold.
  other_pass_warm_start_.clear();
  if (c.arrays.count("grid/projection_warm_start_other_pass"))
    other_pass_warm_start_ = array_of(c, "grid/projection_warm_start_other_pass", projection_->phi().size());
  // Written by reflection runs with a predictor after their first step; absent, the predictor starts from p = 0.
  for (int k = 0; k < 2; ++k) {
    const std::string key = "grid/pass_pressure_" + std::to_string(k);
    pass_pressure_[k].clear();
    if (c.arrays.count(key)) pass_pressure_[k] = array_of(c, key, pressure_.size());
  }
  const auto& b = array_of(c, "budget/values", 4);
  budget_.kinetic = b[0];
  budget_.microrotation = b[1];
  budget_.injection = b[2];
  budget_.dissipation = b[3];
  const auto& ch = array_of(c, "budget/change", budget_.change.size());
  std::copy(ch.begin(), ch.end(), budget_.change.begin());
  const auto& sec = array_of(c, "phase_seconds", seconds_.size());
  std::copy(sec.begin(), sec.end(), seconds_.begin());
  const auto& s = array_of(c, "scalars", 3);
  const auto rng = c.attributes.find("rng");
  if (rng == c.attributes.end()) throw std::runtime_error("no attribute 'rng'");
  std::istringstream in(rng->second);
  std::mt19937_64 engine;
  in >> engine;
  if (!in) throw std::runtime_error("attribute 'rng' is not a mt19937_64 state");
  particles_ = std::move(restored);
  time_ = s[0];
  energy_end_ = s[1];
  speed2_max_ = s[2];
  step_ = integer_of(c, "step");
  p2g_calls_ = integer_of(c, "p2g_calls");
  // Checkpoints from before the transport opened the pass hold particles already moved.
  const auto pending = c.integers.find("transport_pending");
  transport_pending_ = pending != c.integers.end() && !pending->second.empty() && pending->second[0] != 0;
  rng_.engine() = engine;
  rotation_decided_ = false;
  slab_keys_ = 0;
}

template void Simulation<2>::save_state(Checkpoint&) const;
template void Simulation<3>::save_state(Checkpoint&) const;
template void Simulation<2>::restore_state(const Checkpoint&);
template void Simulation<3>::restore_state(const Checkpoint&);

}  // namespace mpapic
