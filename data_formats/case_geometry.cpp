#include "data_formats/case_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace mpapic {
namespace {

double dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Maps x into TG coordinates: (a, b) are the in-plane coordinates, n the normal axis index.
struct Plane { int a, b; };
Plane tg_plane(const std::string& p) {
  if (p == "yz") return {1, 2};
  if (p == "zx") return {2, 0};
  return {0, 1};
}

}  // namespace

Vec3d initial_velocity(const Case& c, const Vec3d& x) {
  const auto& in = c.initial;
  const auto& d = c.domain;
  switch (in.type) {
    case InitialType::rest: return {0, 0, 0};
    case InitialType::uniform:
      return {in.velocity * in.direction[0], in.velocity * in.direction[1], in.velocity * in.direction[2]};
    case InitialType::taylor_green: {
      // v = A (sin a cos b, -cos a sin b) in the chosen plane; exact with w = B sin a sin b.
      Plane p = tg_plane(in.plane);
      Vec3d v{0, 0, 0};
      v[p.a] = in.velocity * std::sin(x[p.a]) * std::cos(x[p.b]);
      v[p.b] = -in.velocity * std::cos(x[p.a]) * std::sin(x[p.b]);
      return v;
    }
    case InitialType::abc: {
      const double A = in.abc[0], B = in.abc[1], C = in.abc[2];
      return {A * std::sin(x[2]) + C * std::cos(x[1]), B * std::sin(x[0]) + A * std::cos(x[2]),
              C * std::sin(x[1]) + B * std::cos(x[0])};
    }
    case InitialType::taylor_green_vortex:
      // The 3D Taylor & Green (1937) vortex, u = V0 (sin x cos y cos z, -cos x sin y cos z, 0):
      // divergence-free, periodic on [0, 2 pi]^3, and not a steady or self-similar solution in 3D
      // (vortex stretching makes it turbulent; at Re = V0 L / nu = 1600 its dissipation peaks near t = 9).
      return {in.velocity * std::sin(x[0]) * std::cos(x[1]) * std::cos(x[2]),
              -in.velocity * std::cos(x[0]) * std::sin(x[1]) * std::cos(x[2]), 0};
    case InitialType::shear_layer: {
      // u = U tanh((y - yc)/delta); v = eps U sin(2 pi m x / Lx) exp(-((y - yc)/(4 delta))^2).
      const double yc = d.origin[1] + 0.5 * d.size[1];
      const double eta = (x[1] - yc) / in.thickness;
      const double kx = 2 * std::numbers::pi * in.modes / d.size[0];
      const double bump = std::exp(-std::pow((x[1] - yc) / (4 * in.thickness), 2));
      // 3D: the same wave modulated by (1 + cos(kz z)) / 2, which seeds the oblique modes
      // (kx, +-kz) beside the 2D Kelvin-Helmholtz mode (kx, 0); modes_z = 0 leaves it 2D.
      const double kz = 2 * std::numbers::pi * in.modes_z / d.size[2];
      const double span = in.modes_z == 0 ? 1.0 : 0.5 * (1 + std::cos(kz * (x[2] - d.origin[2])));
      return {in.velocity * std::tanh(eta), in.perturbation * in.velocity * std::sin(kx * (x[0] - d.origin[0])) * bump * span, 0};
    }
    case InitialType::double_shear_layer: {
      // Bell, Colella & Glaz 1989: u = U tanh((y - Ly/4)/delta) below Ly/2, U tanh((3Ly/4 - y)/delta)
      // above; v = eps U sin(2 pi m x / Lx). Exactly divergence-free (u(y), v(x)).
      const double s = (x[1] - d.origin[1]) / d.size[1];
      const double eta = (s <= 0.5 ? s - 0.25 : 0.75 - s) * d.size[1] / in.thickness;
      const double kx = 2 * std::numbers::pi * in.modes / d.size[0];
      return {in.velocity * std::tanh(eta), in.perturbation * in.velocity * std::sin(kx * (x[0] - d.origin[0])), 0};
    }
  }
  return {0, 0, 0};
}

Vec3d initial_microrotation(const Case& c, const Vec3d& x) {
  const auto& in = c.initial;
  if (in.type != InitialType::taylor_green) return {0, 0, 0};
  Plane p = tg_plane(in.plane);
  Vec3d w{0, 0, 0};
  // The rotation axis is the plane normal, oriented so that (a, b, normal) is right-handed.
  int n = 3 - p.a - p.b;
  w[n] = in.microrotation * std::sin(x[p.a]) * std::sin(x[p.b]);
  return w;
}

double obstacle_distance(const ObstacleSpec& o, int dim, const Vec3d& x) {
  Vec3d r = sub(x, o.center);
  if (dim == 2) r[2] = 0;
  switch (o.shape) {
    case ObstacleShape::disc:
    case ObstacleShape::sphere: return std::sqrt(dot(r, r)) - o.radius;
    case ObstacleShape::cylinder: {
      double along = dot(r, o.axis);
      Vec3d perp{r[0] - along * o.axis[0], r[1] - along * o.axis[1], r[2] - along * o.axis[2]};
      return std::sqrt(dot(perp, perp)) - o.radius;
    }
    case ObstacleShape::box: {
      double outside = 0, inside = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < dim; ++a) {
        double q = std::abs(r[a]) - 0.5 * o.size[a];
        outside += std::pow(std::max(q, 0.0), 2);
        inside = std::max(inside, q);
      }
      return outside > 0 ? std::sqrt(outside) : inside;
    }
  }
  return std::numeric_limits<double>::infinity();
}

double solid_distance(const Case& c, const Vec3d& x) {
  double d = std::numeric_limits<double>::infinity();
  for (auto& o : c.obstacles) d = std::min(d, obstacle_distance(o, c.domain.dim, x));
  return d;
}

Vec3d obstacle_velocity(const ObstacleSpec& o, const Vec3d& x) {
  Vec3d omega{o.angular_velocity * o.axis[0], o.angular_velocity * o.axis[1], o.angular_velocity * o.axis[2]};
  return cross(omega, sub(x, o.center));
}

Vec3d cell_center(const DomainSpec& d, const std::array<int, 3>& cell) {
  const double h = d.h();
  Vec3d x{0, 0, 0};
  for (int a = 0; a < d.dim; ++a) x[a] = d.origin[a] + (cell[a] + 0.5) * h;
  return x;
}

bool fluid_cell(const Case& c, const std::array<int, 3>& cell) {
  return solid_distance(c, cell_center(c.domain, cell)) > 0;
}

double inflow_mean_speed(const Case& c) {
  if (c.inflow.profile != InflowProfile::parabolic) return c.inflow.max_velocity;
  const int transverse = c.domain.dim - 1;
  return c.inflow.max_velocity * std::pow(2.0, transverse) / std::pow(3.0, transverse);
}

Vec3d inflow_velocity(const Case& c, int side, const Vec3d& x) {
  const auto& d = c.domain;
  const int axis = side / 2;
  const double sign = (side % 2 == 0) ? 1.0 : -1.0;  // into the domain
  double speed = c.inflow.max_velocity;
  if (c.inflow.profile == InflowProfile::parabolic) {
    // Product of 4 s (1 - s) over the transverse axes: U_max at the centre, 0 on the walls.
    for (int a = 0; a < d.dim; ++a) {
      if (a == axis) continue;
      double s = (x[a] - d.origin[a]) / d.size[a];
      speed *= 4 * s * (1 - s);
    }
  }
  Vec3d v{0, 0, 0};
  v[axis] = sign * speed;
  return v;
}

}  // namespace mpapic
