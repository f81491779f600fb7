#include "solver/grid_constraints.hpp"

#include <cmath>
#include <limits>

#include "data_formats/case_geometry.hpp"

namespace mpapic {
namespace {

// Obstacle with the smallest signed distance at x (-1 without obstacles).
int nearest_obstacle(const Case& c, const Vec3d& x, double& distance) {
  int best = -1;
  distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < c.obstacles.size(); ++k) {
    const double d = obstacle_distance(c.obstacles[k], c.domain.dim, x);
    if (d < distance) {
      distance = d;
      best = static_cast<int>(k);
    }
  }
  return best;
}

// Fraction of the face (axis a, centre x) outside every obstacle, by the midpoint rule on
// a lattice of sample points; faces farther than a cell from a surface are all one side.
template <int Dim>
double open_area_fraction(const Case& c, const GridShape<Dim>& g, int a, const Vec3d& x, double dist) {
  if (dist > g.h) return 1.0;
  if (dist < -g.h) return 0.0;
  const int m = Dim == 2 ? 64 : 12;
  int open = 0, total = 0;
  for (int s = 0; s < m; ++s)
    for (int t = 0; t < (Dim == 3 ? m : 1); ++t) {
      Vec3d y = x;
      int k = 0;
      for (int b = 0; b < Dim; ++b) {
        if (b == a) continue;
        const int idx = k++ == 0 ? s : t;
        y[b] += ((idx + 0.5) / m - 0.5) * g.h;
      }
      open += solid_distance(c, y) > 0 ? 1 : 0;
      ++total;
    }
  return static_cast<double>(open) / total;
}

}  // namespace

template <int Dim>
GridConstraints<Dim> build_constraints(const Case& c, const GridShape<Dim>& g) {
  GridConstraints<Dim> k;
  for (int s = 0; s < 2 * Dim; ++s) {
    k.sides.type[s] = c.domain.boundary[s];
    k.sides.wall_velocity[s] = c.domain.wall_velocity[s];
  }
  k.face_value = make_face_velocity<Dim>(g);
  k.face_distance = make_face_velocity<Dim>(g, std::numeric_limits<double>::infinity());
  k.open_fraction = make_face_velocity<Dim>(g, 1.0);
  k.closing_velocity = make_face_velocity<Dim>(g, 0.0);
  const bool voxels = c.pressure.solids == SolidMethod::voxels;
  for (int a = 0; a < Dim; ++a) {
    const auto& f = k.face_value[a];
    k.face_fixed[a].assign(f.size(), 0);
    k.face_solid[a].assign(f.size(), -1);
    k.face_obstacle[a].assign(f.size(), -1);
    for (std::size_t l = 0; l < f.size(); ++l) {
      const Index<Dim> i = GridShape<Dim>::unlinear(f.dims, l);
      const Vec3d x = to_vec3<Dim>(g.position(f.stagger, i));
      double dist;
      const int ob = nearest_obstacle(c, x, dist);
      k.face_distance[a].data[l] = dist;
      bool solid = dist <= 0;
      if (voxels && ob >= 0) {
        // The shared fluid-cell rule: a face is solid when a cell beside it is.
        std::array<int, 3> lo{0, 0, 0}, hi{0, 0, 0};
        for (int b = 0; b < Dim; ++b) lo[b] = hi[b] = i[b];
        lo[a] -= 1;
        const bool lo_in = g.periodic[a] || lo[a] >= 0, hi_in = g.periodic[a] || hi[a] < g.n[a];
        if (g.periodic[a]) lo[a] = (lo[a] + g.n[a]) % g.n[a];
        solid = (lo_in && !fluid_cell(c, lo)) || (hi_in && !fluid_cell(c, hi));
      }
      k.face_obstacle[a][l] = ob;
      if (ob >= 0) {
        k.closing_velocity[a].data[l] = obstacle_velocity(c.obstacles[ob], x)[a];
        k.open_fraction[a].data[l] = voxels ? (solid ? 0.0 : 1.0) : open_area_fraction<Dim>(c, g, a, x, dist);
      }
      if (solid && ob >= 0) {
        k.face_fixed[a][l] = 1;
        k.face_solid[a][l] = ob;
        k.face_value[a].data[l] = obstacle_velocity(c.obstacles[ob], x)[a];
        k.any_solid = true;
      }
      // Faces on a non-periodic side normal to a: walls and inflow prescribe them.
      if (!g.periodic[a] && (i[a] == 0 || i[a] == g.n[a])) {
        const int side = 2 * a + (i[a] == 0 ? 0 : 1);
        const SideType t = k.sides.type[side];
        if (t == SideType::no_slip || t == SideType::free_slip) {
          k.face_fixed[a][l] = 1;
          k.face_value[a].data[l] = 0.0;
        } else if (t == SideType::inflow) {
          k.face_fixed[a][l] = 1;
          k.face_value[a].data[l] = inflow_velocity(c, side, x)[a];
        }
        if (t != SideType::outflow) {
          k.open_fraction[a].data[l] = 0.0;
          k.closing_velocity[a].data[l] = k.face_value[a].data[l];
          k.face_obstacle[a][l] = -1;
        }
      }
    }
  }
  auto w = make_microrotation<Dim>(g);
  for (int r = 0; r < GridConstraints<Dim>::NW; ++r) {
    k.rot_fixed[r].assign(w[r].size(), 0);
    k.rot_solid[r].assign(w[r].size(), -1);
    for (std::size_t l = 0; l < w[r].size(); ++l) {
      const Index<Dim> i = GridShape<Dim>::unlinear(w[r].dims, l);
      const Vec3d x = to_vec3<Dim>(g.position(w[r].stagger, i));
      double dist;
      const int ob = nearest_obstacle(c, x, dist);
      if (ob >= 0 && dist <= 0) {
        k.rot_fixed[r][l] = 1;
        k.rot_solid[r][l] = ob;
      }
      for (int b = 0; b < Dim; ++b) {
        if (g.periodic[b] || w[r].stagger[b]) continue;
        if (i[b] != 0 && i[b] != g.n[b]) continue;
        const int side = 2 * b + (i[b] == 0 ? 0 : 1);
        // no-slip: the wall rule; free-slip: a flat slip wall carries no vorticity (and so no w).
        if (k.sides.type[side] == SideType::no_slip || k.sides.type[side] == SideType::free_slip) k.rot_fixed[r][l] = 1;
      }
    }
  }
  for (int a = 0; a < Dim; ++a)
    for (std::size_t l = 0; l < k.face_fixed[a].size(); ++l)
      if (k.face_fixed[a][l]) k.fixed_faces[a].push_back(l);
  return k;
}

template GridConstraints<2> build_constraints<2>(const Case&, const GridShape<2>&);
template GridConstraints<3> build_constraints<3>(const Case&, const GridShape<3>&);

}  // namespace mpapic
