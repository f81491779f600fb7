#include "compare/resample.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Dense>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkGenericCell.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkStaticCellLocator.h>
#include <vtkUnstructuredGrid.h>

namespace mpapic::compare {

namespace {
struct PointHash {
  std::size_t operator()(const std::array<double, 3>& x) const {
    std::size_t h = 0;
    for (double v : x) h = h * 1000003u ^ std::hash<double>{}(v);
    return h;
  }
};
}  // namespace

CellResampler::~CellResampler() = default;

CellResampler::CellResampler(vtkUnstructuredGrid* mesh, const SampleGrid& grid) : grid_(grid) {
  if (!mesh || mesh->GetNumberOfCells() == 0) throw std::runtime_error("resample: empty mesh");
  cells_ = mesh->GetNumberOfCells();
  points_ = mesh->GetNumberOfPoints();
  double b[6];
  mesh->GetBounds(b);
  // A 2D case's mesh is one cell thick in z: sample its mid-plane, reconstruct in x, y.
  rec_dim_ = grid.dim;
  double z2d = 0.5 * (b[4] + b[5]);

  // Connectivity once as flat arrays (VTK's per-cell accessors are slow in loops).
  std::vector<vtkIdType> conn_start(cells_ + 1, 0), conn;
  {
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < cells_; ++c) {
      mesh->GetCellPoints(c, ids);
      conn.insert(conn.end(), ids->GetPointer(0), ids->GetPointer(0) + ids->GetNumberOfIds());
      conn_start[c + 1] = conn.size();
    }
  }
  // Cell centres: the mean of the vertices (the centre of an affine cell; OpenFOAM's
  // volume centroid differs by O(h^2) on distorted cells, within the scheme's order).
  centre_.assign(3 * cells_, 0.0);
  for (vtkIdType c = 0; c < cells_; ++c) {
    double x[3], n = double(conn_start[c + 1] - conn_start[c]);
    for (vtkIdType q = conn_start[c]; q < conn_start[c + 1]; ++q) {
      mesh->GetPoint(conn[q], x);
      for (int a = 0; a < 3; ++a) centre_[3 * c + a] += x[a] / n;
    }
  }

  // A decomposed case read as one mesh repeats the points of its processor boundaries
  // (decomposePar copies them: equal coordinates). Each is linked as its first copy, so a
  // cell's vertex neighbours, and the reconstruction, are those of the reconstructed mesh.
  {
    std::unordered_map<std::array<double, 3>, vtkIdType, PointHash> first;
    first.reserve(points_);
    std::vector<vtkIdType> canonical(points_);
    for (vtkIdType p = 0; p < points_; ++p) {
      std::array<double, 3> x;
      mesh->GetPoint(p, x.data());
      canonical[p] = first.try_emplace(x, p).first->second;
    }
    for (vtkIdType& p : conn) p = canonical[p];
  }
  // Vertex neighbours through point -> cell links built here (CSR), so the mesh is not changed.
  std::vector<vtkIdType> pc_start(points_ + 1, 0), pc(conn.size());
  for (vtkIdType p : conn) ++pc_start[p + 1];
  for (vtkIdType p = 0; p < points_; ++p) pc_start[p + 1] += pc_start[p];
  {
    std::vector<vtkIdType> fill(pc_start.begin(), pc_start.end() - 1);
    for (vtkIdType c = 0; c < cells_; ++c)
      for (vtkIdType q = conn_start[c]; q < conn_start[c + 1]; ++q) pc[fill[conn[q]]++] = c;
  }
  nb_start_.assign(cells_ + 1, 0);
  nb_.reserve(conn.size() * 4);
  minv_.assign(9 * cells_, 0.0);
  std::vector<vtkIdType> local, seen(cells_, -1);  // seen[o] == c: o already listed for c
  for (vtkIdType c = 0; c < cells_; ++c) {
    local.clear();
    seen[c] = c;
    for (vtkIdType q = conn_start[c]; q < conn_start[c + 1]; ++q) {
      vtkIdType p = conn[q];
      for (vtkIdType e = pc_start[p]; e < pc_start[p + 1]; ++e)
        if (seen[pc[e]] != c) seen[pc[e]] = c, local.push_back(pc[e]);
    }
    // Weighted least squares, weights 1/|d|^2: M = sum w d d^T over the used axes.
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (vtkIdType o : local) {
      Eigen::Vector3d d;
      for (int a = 0; a < 3; ++a) d[a] = a < rec_dim_ ? centre_[3 * o + a] - centre_[3 * c + a] : 0.0;
      double w = 1.0 / std::max(d.squaredNorm(), 1e-300);
      m += w * d * d.transpose();
    }
    for (int a = rec_dim_; a < 3; ++a) m(a, a) = 1.0;  // unused axes: identity, gradient 0
    Eigen::Matrix3d inv = Eigen::Matrix3d::Zero();
    // Too few neighbours (an isolated cell): fall back to the cell value (gradient 0).
    if (local.size() >= std::size_t(rec_dim_) && std::abs(m.determinant()) > 1e-12 * std::pow(m.trace() / 3, 3))
      inv = m.inverse();
    for (int a = rec_dim_; a < 3; ++a) inv.row(a).setZero(), inv.col(a).setZero();
    std::copy(inv.data(), inv.data() + 9, minv_.begin() + 9 * c);
    nb_.insert(nb_.end(), local.begin(), local.end());
    nb_start_[c + 1] = nb_.size();
  }

  vtkNew<vtkStaticCellLocator> locator;
  locator->SetDataSet(mesh);
  locator->BuildLocator();
  vtkNew<vtkGenericCell> cell;
  cell_of_point_.assign(grid.size(), -1);
  inside_.assign(grid.size(), 0);
  double pcoords[3], weights[64];
  // (vtkStaticCellLocator 9.1 ignores tol2.)
  double tol2 = std::pow(1e-6 * grid.h, 2);
  // A point on a face (VTK's cells take points within 1e-3 of their parametric range)
  // lies in two or more cells, and the locator returns the first in the mesh's order: a
  // decomposed case orders its cells processor by processor. Of the cells holding the
  // point (the found one and its vertex neighbours) the nearest centre wins, a tie (1e-9 h)
  // the lowest centre in x, then y, then z: the same cell in any order.
  auto distance2 = [&](vtkIdType c, const std::array<double, 3>& x) {
    double d2 = 0;
    for (int a = 0; a < rec_dim_; ++a) d2 += (x[a] - centre_[3 * c + a]) * (x[a] - centre_[3 * c + a]);
    return d2;
  };
  auto preferred = [&](vtkIdType o, vtkIdType c, const std::array<double, 3>& x) {
    const double tie = 1e-9 * grid.h, dc = std::sqrt(distance2(c, x)), dn = std::sqrt(distance2(o, x));
    if (std::abs(dn - dc) > tie) return dn < dc;
    for (int a = 0; a < 3; ++a)
      if (std::abs(centre_[3 * o + a] - centre_[3 * c + a]) > tie) return centre_[3 * o + a] < centre_[3 * c + a];
    return false;
  };
  for (std::size_t p = 0; p < grid.size(); ++p) {
    auto x = grid.point(p);
    if (grid.dim == 2) x[2] = z2d;
    vtkIdType c = locator->FindCell(x.data(), tol2, cell, pcoords, weights);
    if (c < 0) continue;
    // A hexahedron's point well inside (parametric margin 0.002) is in no other cell.
    const bool interior = cell->GetCellType() == VTK_HEXAHEDRON &&
                          std::all_of(pcoords, pcoords + 3, [](double r) { return r > 0.002 && r < 0.998; });
    if (!interior) {
      const vtkIdType found = c;
      for (vtkIdType e = nb_start_[found]; e < nb_start_[found + 1]; ++e) {
        const vtkIdType o = nb_[e];
        double closest[3], d2, pc[3];
        int sub;
        mesh->GetCell(o, cell);
        if (cell->EvaluatePosition(x.data(), closest, sub, pc, d2, weights) == 1 && d2 <= tol2 && preferred(o, c, x)) c = o;
      }
    }
    cell_of_point_[p] = c;
    inside_[p] = 1;
  }
}

bool CellResampler::same_mesh(vtkUnstructuredGrid* mesh) const {
  return mesh && mesh->GetNumberOfCells() == cells_ && mesh->GetNumberOfPoints() == points_;
}

std::vector<double> CellResampler::sample(vtkUnstructuredGrid* mesh, const std::string& name, int& components) const {
  vtkDataArray* arr = mesh->GetCellData()->GetArray(name.c_str());
  if (!arr) throw std::runtime_error("no cell-data array '" + name + "'");
  if (arr->GetNumberOfTuples() != cells_) throw std::runtime_error("cell-data array '" + name + "' has the wrong length");
  components = arr->GetNumberOfComponents();
  const int nc = components;
  // One pass through VTK's (virtual) accessors, then plain arrays.
  std::vector<double> f(std::size_t(cells_) * nc);
  for (vtkIdType c = 0; c < cells_; ++c) arr->GetTuple(c, &f[std::size_t(c) * nc]);
  std::vector<double> out(grid_.size() * nc, 0.0);
  std::vector<double> rhs(3 * nc);
  for (std::size_t p = 0; p < grid_.size(); ++p) {
    vtkIdType c = cell_of_point_[p];
    if (c < 0) continue;
    auto x = grid_.point(p);
    double dx[3];
    for (int a = 0; a < 3; ++a) dx[a] = a < rec_dim_ ? x[a] - centre_[3 * c + a] : 0.0;
    const double* fc = &f[std::size_t(c) * nc];
    // value = f_c + dx . M^-1 sum_o w_o d_o (f_o - f_c)
    std::fill(rhs.begin(), rhs.end(), 0.0);
    for (vtkIdType e = nb_start_[c]; e < nb_start_[c + 1]; ++e) {
      vtkIdType o = nb_[e];
      double d[3], d2 = 0;
      for (int a = 0; a < 3; ++a) d[a] = a < rec_dim_ ? centre_[3 * o + a] - centre_[3 * c + a] : 0.0, d2 += d[a] * d[a];
      double w = 1.0 / std::max(d2, 1e-300);
      const double* fo = &f[std::size_t(o) * nc];
      for (int q = 0; q < nc; ++q) {
        double df = w * (fo[q] - fc[q]);
        for (int a = 0; a < 3; ++a) rhs[3 * q + a] += d[a] * df;
      }
    }
    const double* mi = &minv_[9 * c];  // column-major (Eigen)
    for (int q = 0; q < nc; ++q) {
      double v = fc[q];
      for (int a = 0; a < 3; ++a) {
        double g = 0;
        for (int b = 0; b < 3; ++b) g += mi[a + 3 * b] * rhs[3 * q + b];
        v += dx[a] * g;
      }
      out[p * nc + q] = v;
    }
  }
  return out;
}

std::string uncovered_domain(vtkUnstructuredGrid* mesh, const SampleGrid& grid) {
  double b[6];
  mesh->GetBounds(b);
  const double tol = 1e-3 * grid.h;
  std::string gaps;
  auto num = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return std::string(buf);
  };
  for (int a = 0; a < grid.dim; ++a) {
    const double lo = grid.origin[a] - 0.5 * grid.h, hi = lo + grid.length(a);
    const std::string axis(1, "xyz"[a]), spans = " (the mesh spans " + axis + " " + num(b[2 * a]) + " .. " + num(b[2 * a + 1]) + ")";
    if (b[2 * a] > lo + tol) gaps += (gaps.empty() ? "" : "; ") + axis + " from " + num(lo) + " to " + num(std::min(b[2 * a], hi)) + spans;
    if (b[2 * a + 1] < hi - tol) gaps += (gaps.empty() ? "" : "; ") + axis + " from " + num(std::max(b[2 * a + 1], lo)) + " to " + num(hi) + spans;
  }
  return gaps;
}

}  // namespace mpapic::compare
