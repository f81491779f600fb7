#pragma once
// The force on each obstacle from the momentum balance of a box around it, independent of
// how the wall is discretised (solver/control_volume_force.md):
//   F = rho [ -d/dt int_V u dV - oint_dV Pi n dS + g |V_fluid| ],
//   Pi = u u + p I - nu_v (grad u + grad u^T) - nu_t eps . w   (momentum flux per unit density),
// V the box minus the solid, its surface a set of grid planes away from the body. A second
// measurement beside the surface force (pressure on the cut cells plus the viscosity's wall
// links), so that a bias of either shows as their difference.

#include <algorithm>
#include <cmath>
#include <vector>

#include "data_formats/case_file.hpp"
#include "data_formats/case_geometry.hpp"
#include "solver/apic_transfer.hpp"
#include "solver/grid_constraints.hpp"
#include "solver/mimetic_curl.hpp"

namespace mpapic {

template <int Dim>
class ControlVolumeForce {
 public:
  static constexpr int NW = MicropolarLayout<Dim>::rotation_components;

  // One box per obstacle: its bounding box grown on every side by margin_scale times
  // max(L / 2, 3 h) (L the reference length: the radius for a disc), rounded out to whole
  // cells. Along a periodic axis it reaches over, the box spans the whole period (no planes
  // there: their fluxes cancel). Where it comes within a cell of a wall side (no-slip or
  // free-slip) it reaches the wall, whose stress on the fluid joins the balance (a cylinder
  // spanning a walled channel, a body near a wall); other sides keep it a cell clear.
  // The box holds whatever lies inside it: another obstacle in it adds its force.
  ControlVolumeForce(const Case& c, const GridShape<Dim>& g, double margin_scale = 1.0) : g_(g) {
    for (int s = 0; s < 2 * Dim; ++s) {
      side_[s] = c.domain.boundary[s];
      for (int a = 0; a < Dim; ++a) wall_velocity_[s][a] = c.domain.wall_velocity[s][a];
    }
    for (const auto& o : c.obstacles) {
      const double margin = margin_scale * std::max(0.5 * o.reference_length, 3 * g.h);
      Box b;
      for (int a = 0; a < Dim; ++a) {
        double lo = o.center[a] - o.radius, hi = o.center[a] + o.radius;
        if (o.shape == ObstacleShape::box) {
          lo = o.center[a] - 0.5 * o.size[a];
          hi = o.center[a] + 0.5 * o.size[a];
        } else if (o.shape == ObstacleShape::cylinder && std::abs(o.axis[a]) > 1e-12) {
          lo = g.origin[a];  // a cylinder spans the domain along its axis
          hi = g.origin[a] + g.n[a] * g.h;
        }
        // (a bound on a face plane stays there despite rounding)
        const int clo = static_cast<int>(std::floor((lo - margin - g.origin[a]) / g.h + 1e-9));
        const int chi = static_cast<int>(std::ceil((hi + margin - g.origin[a]) / g.h - 1e-9));
        if (g.periodic[a] && (clo < 0 || chi > g.n[a])) {
          b.lo[a] = 0;
          b.hi[a] = g.n[a];
          continue;  // no planes, no walls
        }
        b.wall[a][0] = clo < 1 && is_wall(side_[2 * a]);
        b.wall[a][1] = chi > g.n[a] - 1 && is_wall(side_[2 * a + 1]);
        b.lo[a] = b.wall[a][0] ? 0 : std::clamp(clo, 1, g.n[a] - 1);
        b.hi[a] = b.wall[a][1] ? g.n[a] : std::clamp(chi, b.lo[a] + 1, g.n[a] - 1);
        b.plane[a] = {!b.wall[a][0], !b.wall[a][1]};
      }
      // Cells of the box with fluid in them and their fluid fraction: the momentum
      // integral and |V_fluid|.
      Index<Dim> d;
      for (int a = 0; a < Dim; ++a) d[a] = b.hi[a] - b.lo[a];
      for (std::size_t l = 0; l < GridShape<Dim>::count(d); ++l) {
        Index<Dim> i = GridShape<Dim>::unlinear(d, l);
        for (int a = 0; a < Dim; ++a) i[a] += b.lo[a];
        const auto x = g.position(GridShape<Dim>::cell_staggering(), i);
        const double fraction = fluid_fraction(c, g, x);
        if (fraction > 0) b.fluid_cells.push_back({x, fraction});
      }
      boxes_.push_back(std::move(b));
    }
    nu_v_ = c.micropolar.nu_v(c.fluid.nu);
    nu_t_ = c.micropolar.nu_t;
    for (int a = 0; a < Dim; ++a) gravity_[a] = c.fluid.gravity[a];
  }

  // int_V u dV per obstacle (per unit density).
  std::vector<Vec3d> momentum(const FaceVelocity<Dim>& v) const {
    std::vector<Vec3d> m(boxes_.size(), Vec3d{0, 0, 0});
    const double hd = std::pow(g_.h, Dim);
    for (std::size_t k = 0; k < boxes_.size(); ++k)
      for (const auto& cell : boxes_[k].fluid_cells)
        for (int a = 0; a < Dim; ++a) m[k][a] += sample_linear<Dim>(g_, v[a], cell.centre) * cell.fraction * hd;
    return m;
  }

  // oint Pi n dS per obstacle, the terms chosen by the flags: `convective` u u,
  // `pressure` p I (p kinematic), `stress` the viscous and micropolar stresses.
  std::vector<Vec3d> flux(const FaceVelocity<Dim>& v, const Microrotation<Dim>& w, const StaggeredField<Dim>& p,
                          bool convective, bool pressure, bool stress) const {
    std::vector<Vec3d> f(boxes_.size(), Vec3d{0, 0, 0});
    const double area = std::pow(g_.h, Dim - 1), half = 0.5 * g_.h;
    for (std::size_t k = 0; k < boxes_.size(); ++k) {
      const Box& bx = boxes_[k];
      for (int b = 0; b < Dim; ++b) {
        Index<Dim> d;
        for (int a = 0; a < Dim; ++a) d[a] = bx.hi[a] - bx.lo[a];
        d[b] = 1;
        for (int side = 0; side < 2; ++side) {
          if (!bx.plane[b][side] && !bx.wall[b][side]) continue;
          const double normal = side == 0 ? -1.0 : 1.0;
          for (std::size_t l = 0; l < GridShape<Dim>::count(d); ++l) {
            Index<Dim> i = GridShape<Dim>::unlinear(d, l);
            for (int a = 0; a < Dim; ++a) i[a] += bx.lo[a];
            i[b] = side == 0 ? bx.lo[b] : bx.hi[b];
            auto st = GridShape<Dim>::cell_staggering();
            st[b] = false;
            const auto x = g_.position(st, i);  // centre of a b-face on the plane
            if (bx.wall[b][side]) {
              add_wall_flux(f[k], v, w, p, x, b, 2 * b + side, normal, pressure, stress, area);
              continue;
            }
            std::array<double, Dim> u;
            for (int a = 0; a < Dim; ++a) u[a] = sample_linear<Dim>(g_, v[a], x);
            // grad[a][c] = d u_a / d x_c over one cell centred on x: on the MAC grid the
            // compact difference of neighbouring faces (across the plane) or their means.
            std::array<std::array<double, Dim>, Dim> grad{};
            if (stress)
              for (int c = 0; c < Dim; ++c) {
                auto xp = x, xm = x;
                xp[c] += half;
                xm[c] -= half;
                for (int a = 0; a < Dim; ++a)
                  grad[a][c] = (sample_linear<Dim>(g_, v[a], xp) - sample_linear<Dim>(g_, v[a], xm)) / g_.h;
              }
            std::array<double, 3> wx{0, 0, 0};
            if (stress && nu_t_ > 0)
              for (int r = 0; r < NW; ++r) wx[rotation_axis<Dim>(r)] = sample_linear<Dim>(g_, w[r], x);
            const double px = pressure ? sample_linear<Dim>(g_, p, x) : 0.0;
            for (int a = 0; a < Dim; ++a) {
              double pi = 0;
              if (convective) pi += u[a] * u[b];
              if (a == b) pi += px;
              if (stress) {
                pi -= nu_v_ * (grad[a][b] + grad[b][a]);
                for (int c = 0; c < 3; ++c) pi -= nu_t_ * levi_civita(a, b, c) * wx[c];
              }
              f[k][a] += normal * pi * area;
            }
          }
        }
      }
    }
    return f;
  }

  // g |V_fluid| per obstacle: gravity's force on the fluid in the box.
  std::vector<Vec3d> body_force() const {
    std::vector<Vec3d> f(boxes_.size(), Vec3d{0, 0, 0});
    const double hd = std::pow(g_.h, Dim);
    for (std::size_t k = 0; k < boxes_.size(); ++k) {
      double volume = 0;
      for (const auto& cell : boxes_[k].fluid_cells) volume += cell.fraction * hd;
      for (int a = 0; a < Dim; ++a) f[k][a] = gravity_[a] * volume;
    }
    return f;
  }

 private:
  static bool is_wall(SideType t) { return t == SideType::no_slip || t == SideType::free_slip; }

  // Pi n on a wall face at x (normal axis b, outward `normal`): no flow through it, so no
  // convective flux; the pressure of the cell next to it (its zero-gradient condition); the
  // shear nu (u_a - u_wall) / (h / 2) of a no-slip wall, the link the viscous solve uses
  // (solver/implicit_viscosity.hpp), so the balance takes out what the step took out.
  void add_wall_flux(Vec3d& f, const FaceVelocity<Dim>& v, const Microrotation<Dim>& w, const StaggeredField<Dim>& p,
                     const std::array<double, Dim>& x, int b, int side, double normal, bool pressure, bool stress,
                     double area) const {
    auto inside = x;
    inside[b] -= normal * 0.5 * g_.h;  // the centre of the cell next to the wall
    if (pressure) f[b] += normal * sample_linear<Dim>(g_, p, inside) * area;
    if (!stress) return;
    if (side_[side] == SideType::no_slip)
      for (int a = 0; a < Dim; ++a)
        if (a != b) f[a] += nu_v_ * (sample_linear<Dim>(g_, v[a], inside) - wall_velocity_[side][a]) / (0.5 * g_.h) * area;
    if (nu_t_ > 0) {
      std::array<double, 3> wx{0, 0, 0};
      for (int r = 0; r < NW; ++r) wx[rotation_axis<Dim>(r)] = sample_linear<Dim>(g_, w[r], x);
      for (int a = 0; a < Dim; ++a)
        for (int c = 0; c < 3; ++c) f[a] -= normal * nu_t_ * levi_civita(a, b, c) * wx[c] * area;
    }
  }

  struct FluidCell {
    std::array<double, Dim> centre;
    double fraction;  // of the cell's volume outside every solid
  };
  struct Box {
    Index<Dim> lo{}, hi{};                       // cells [lo, hi)
    std::array<std::array<bool, 2>, Dim> plane{};  // a flux plane on the low / high side
    std::array<std::array<bool, 2>, Dim> wall{};   // the side is a domain wall
    std::vector<FluidCell> fluid_cells;
  };

  // Volume fraction of the cell centred at x outside every solid: midpoint rule on 16^2
  // (8^3) sub-cells where a surface may cross the cell, else all one side.
  static double fluid_fraction(const Case& c, const GridShape<Dim>& g, const std::array<double, Dim>& x) {
    const double dist = solid_distance(c, to_vec3<Dim>(x));
    if (dist > g.h) return 1.0;
    if (dist < -g.h) return 0.0;
    const int m = Dim == 2 ? 16 : 8;
    Index<Dim> sub;
    sub.fill(m);
    int open = 0;
    for (std::size_t l = 0; l < GridShape<Dim>::count(sub); ++l) {
      const Index<Dim> j = GridShape<Dim>::unlinear(sub, l);
      Vec3d y = to_vec3<Dim>(x);
      for (int a = 0; a < Dim; ++a) y[a] += ((j[a] + 0.5) / m - 0.5) * g.h;
      open += solid_distance(c, y) > 0 ? 1 : 0;
    }
    return static_cast<double>(open) / static_cast<double>(GridShape<Dim>::count(sub));
  }

  GridShape<Dim> g_;
  std::array<SideType, 2 * Dim> side_{};
  std::array<std::array<double, Dim>, 2 * Dim> wall_velocity_{};
  std::vector<Box> boxes_;
  double nu_v_ = 0, nu_t_ = 0;
  std::array<double, Dim> gravity_{};
};

}  // namespace mpapic
