#pragma once
// Which grid values the boundary conditions fix, and to what: wall-normal and inflow faces,
// faces inside solids (the obstacle's rigid velocity Omega x r), microrotation on no-slip
// walls and inside solids (wall_microrotation). Also the signed distance at each face, for
// the fractional wall distance of the implicit viscosity next to a curved solid.

#include <cstdint>
#include <vector>

#include "data_formats/case_file.hpp"
#include "solver/mimetic_curl.hpp"

namespace mpapic {

template <int Dim>
struct GridConstraints {
  static constexpr int NW = MicropolarLayout<Dim>::rotation_components;
  SideConditions<Dim> sides;
  std::array<std::vector<std::uint8_t>, Dim> face_fixed;  // 1: value prescribed
  std::array<std::vector<int>, Dim> face_solid;           // obstacle index, -1: none
  FaceVelocity<Dim> face_value;                           // the prescribed value
  FaceVelocity<Dim> face_distance;                        // signed distance to solids
  std::array<std::vector<std::uint8_t>, NW> rot_fixed;
  std::array<std::vector<int>, NW> rot_solid;  // obstacle index, -1: a wall
  // For the projection (Batty et al. 2007): open area fraction of each face (1 fluid, 0
  // closed by a wall, inflow or solid) and the velocity of what closes it.
  FaceVelocity<Dim> open_fraction;
  FaceVelocity<Dim> closing_velocity;
  std::array<std::vector<int>, Dim> face_obstacle;  // nearest obstacle (-1: none)
  bool any_solid = false;

  std::array<std::vector<std::size_t>, Dim> fixed_faces;  // the faces face_fixed marks, in order

  // Imposes the prescribed face values on v (through the list: a scan of every face would
  // also pull v into the calling thread's cache each step).
  void impose(FaceVelocity<Dim>& v) const {
    for (int a = 0; a < Dim; ++a)
      for (std::size_t i : fixed_faces[a]) v[a].data[i] = face_value[a].data[i];
  }
};

// Builds the constraints of a case on grid g.
template <int Dim>
GridConstraints<Dim> build_constraints(const Case& c, const GridShape<Dim>& g);

// Grid shape of a case.
template <int Dim>
GridShape<Dim> case_grid(const Case& c) {
  GridShape<Dim> g;
  g.h = c.domain.h();
  for (int a = 0; a < Dim; ++a) {
    g.n[a] = c.domain.cells[a];
    g.origin[a] = c.domain.origin[a];
    g.periodic[a] = c.domain.periodic(a);
  }
  return g;
}

template <int Dim>
Vec3d to_vec3(const std::array<double, Dim>& x) {
  Vec3d y{0, 0, 0};
  for (int a = 0; a < Dim; ++a) y[a] = x[a];
  return y;
}

}  // namespace mpapic
