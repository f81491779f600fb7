#include "openfoam_cases/foam_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "data_formats/case_geometry.hpp"

namespace mpapic::openfoam {

namespace {

// Outward faces of a hex (v0..v7) in blockMesh's local numbering: x-, x+, y-, y+, z-, z+.
constexpr int hex_faces[6][4] = {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}};

using Hex = std::array<int, 8>;

FoamValue face_of(const Hex& h, int face) {
  std::vector<FoamValue> ids;
  for (int v : hex_faces[face]) ids.emplace_back(h[v]);
  return foam::list(ids);
}

FoamValue hex_block(const Hex& h, const std::array<int, 3>& cells, const std::array<double, 3>& grading) {
  return foam::join({"hex", foam::list({h.begin(), h.end()}), foam::list({cells.begin(), cells.end()}), "simpleGrading",
                     foam::list({grading.begin(), grading.end()})});
}

// Patch types per side: cyclic pairs, walls, or plain patches for inflow/outflow.
FoamDictionary side_patch(const Case& c, int side, std::vector<FoamValue> faces) {
  FoamDictionary p;
  switch (c.domain.boundary[side]) {
    case SideType::periodic:
      p.set("type", "cyclic").set("neighbourPatch", side_names[side ^ 1]);
      break;
    case SideType::no_slip:
    case SideType::free_slip: p.set("type", "wall"); break;
    case SideType::inflow:
    case SideType::outflow: p.set("type", "patch"); break;
  }
  p.set("faces", foam::list(std::move(faces), true));
  return p;
}

FoamDictionary wall_patch(std::vector<FoamValue> faces) {
  FoamDictionary p;
  p.set("type", "wall").set("faces", foam::list(std::move(faces), true));
  return p;
}

FoamDictionary empty_patch(std::vector<FoamValue> faces) {
  FoamDictionary p;
  p.set("type", "empty").set("faces", foam::list(std::move(faces), true));
  return p;
}

double thickness_of(const Case& c) { return c.domain.dim == 2 ? c.domain.h() : 0.0; }

// Lower and upper z of the mesh: the domain in 3D, one cell of the case grid in 2D.
std::pair<double, double> z_range(const Case& c) {
  if (c.domain.dim == 3) return {c.domain.origin[2], c.domain.origin[2] + c.domain.size[2]};
  return {0.0, thickness_of(c)};
}

// One blockMesh block on the case grid with a patch per side (frontAndBack in 2D) and,
// when `obstacle_patches`, an empty wall patch per obstacle for subsetMesh to fill.
void case_grid_block(const Case& c, MeshPlan& plan, bool obstacle_patches) {
  const auto& d = c.domain;
  plan.thickness = thickness_of(c);
  auto [z0, z1] = z_range(c);
  const double x0 = d.origin[0], x1 = d.origin[0] + d.size[0];
  const double y0 = d.origin[1], y1 = d.origin[1] + d.size[1];
  std::vector<FoamValue> vertices;
  for (double z : {z0, z1})
    for (auto [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) vertices.push_back(foam::vector({x, y, z}));
  Hex h{0, 1, 2, 3, 4, 5, 6, 7};
  std::array<int, 3> n{d.cells[0], d.cells[1], d.dim == 3 ? d.cells[2] : 1};
  auto& bm = plan.block_mesh;
  bm.set("scale", 1);
  bm.set("vertices", foam::list(vertices, true));
  bm.set("blocks", foam::list({hex_block(h, n, {1, 1, 1})}, true));
  bm.set("edges", foam::list({}));
  std::vector<FoamValue> boundary;
  for (int s = 0; s < 2 * d.dim; ++s) {
    boundary.push_back(foam::named(side_names[s], side_patch(c, s, {face_of(h, s)})));
    plan.patches.push_back(side_names[s]);
  }
  if (d.dim == 2) {
    boundary.push_back(foam::named(front_and_back, empty_patch({face_of(h, 4), face_of(h, 5)})));
    plan.patches.push_back(front_and_back);
  }
  // Obstacle patches start empty; subsetMesh fills them with the faces it exposes.
  if (obstacle_patches)
    for (auto& o : c.obstacles) {
      boundary.push_back(foam::named(o.name, wall_patch({})));
      plan.patches.push_back(o.name);
    }
  bm.set("boundary", foam::list(boundary, true));
  plan.cells = static_cast<std::size_t>(n[0]) * n[1] * n[2];
}

MeshPlan matched_plan(const Case& c) {
  const auto& d = c.domain;
  MeshPlan plan;
  case_grid_block(c, plan, true);
  std::array<int, 3> n{d.cells[0], d.cells[1], d.dim == 3 ? d.cells[2] : 1};

  // The fluid set is fluid_cell (the solver's rule); each solid cell goes to the first
  // obstacle that contains its centre, so each cut exposes that obstacle's faces only.
  const std::size_t total = static_cast<std::size_t>(n[0]) * n[1] * n[2];
  std::vector<char> fluid(total, 1);
  std::vector<int> owner(total, -1);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        std::array<int, 3> cell{i, j, k};
        if (fluid_cell(c, cell)) continue;
        std::size_t l = block_cell_label(d, cell);
        fluid[l] = 0;
        Vec3d x = cell_center(d, cell);
        for (std::size_t o = 0; o < c.obstacles.size(); ++o)
          if (obstacle_distance(c.obstacles[o], d.dim, x) <= 0) { owner[l] = static_cast<int>(o); break; }
        if (owner[l] < 0) owner[l] = 0;  // unreachable: a solid cell lies in some obstacle
      }
  plan.cells = static_cast<std::size_t>(std::count(fluid.begin(), fluid.end(), 1));
  // subsetMesh keeps cells in their old order, so a cell's label in the current mesh is
  // its rank among the cells still present.
  std::vector<char> present(total, 1);
  for (std::size_t o = 0; o < c.obstacles.size(); ++o) {
    ObstacleCut cut;
    cut.obstacle = c.obstacles[o].name;
    std::vector<FoamValue> labels;
    long rank = 0;
    for (std::size_t l = 0; l < total; ++l) {
      if (!present[l]) continue;
      if (owner[l] == static_cast<int>(o)) {
        labels.emplace_back(rank);
        present[l] = 0;
      }
      ++rank;
    }
    if (labels.empty()) continue;
    cut.removed = labels.size();
    FoamDictionary select, invert;
    select.set("name", "fluid").set("type", "cellSet").set("action", "new").set("source", "labelToCell");
    select.set("value", foam::list(std::move(labels)));
    invert.set("name", "fluid").set("type", "cellSet").set("action", "invert");
    cut.topo_set.set("actions", foam::list({foam::named("", select), foam::named("", invert)}, true));
    plan.cuts.push_back(std::move(cut));
  }
  return plan;
}

// The O-grid box half-width around the disc: twice the radius, or less when a side is near.
double ogrid_half_width(const Case& c, const ObstacleSpec& o) {
  double gap = 1e300;
  for (int a = 0; a < 2; ++a)
    gap = std::min({gap, o.center[a] - c.domain.origin[a], c.domain.origin[a] + c.domain.size[a] - o.center[a]});
  return std::min(2 * o.radius, o.radius + 0.5 * (gap - o.radius));
}

}  // namespace

OgridSizes ogrid_sizes(const Case& c) {
  const auto& f = c.openfoam;
  const ObstacleSpec& o = c.obstacles.front();
  const double a = ogrid_half_width(c, o);
  OgridSizes s;
  // far_field = "grid": the fewest arc cells that keep the box's cells at most h (4 at least:
  // obstacle_faces' floor of 16).
  s.faces = f.far_field_at_grid ? 4 * std::max(4, static_cast<int>(std::ceil(2 * a / c.domain.h() - 1e-9))) : f.obstacle_faces;
  s.box = 2 * a / (s.faces / 4);
  s.wall = f.wall_cell > 0 ? f.wall_cell : 0.25 * 2 * std::numbers::pi * o.radius / s.faces;
  s.far = f.far_field_at_grid ? c.domain.h() : f.far_cell > 0 ? f.far_cell : 5 * s.box;
  return s;
}

namespace {

MeshPlan bodyfitted_plan(const Case& c) {
  const auto& d = c.domain;
  const ObstacleSpec& o = c.obstacles.front();
  MeshPlan plan;
  plan.thickness = thickness_of(c);
  auto [z0, z1] = z_range(c);
  const double R = o.radius, a = ogrid_half_width(c, o);
  const double cx = o.center[0], cy = o.center[1];
  const OgridSizes sizes = ogrid_sizes(c);
  const int nq = sizes.faces / 4;  // cells along each ring block's arc
  const double ds = sizes.box, wall = sizes.wall, far = sizes.far;

  // 4 x 4 lattice of box and domain corners per z layer, then 4 points on the circle.
  const std::array<double, 4> xs{d.origin[0], cx - a, cx + a, d.origin[0] + d.size[0]};
  const std::array<double, 4> ys{d.origin[1], cy - a, cy + a, d.origin[1] + d.size[1]};
  std::vector<FoamValue> vertices;
  const double diag = R / std::numbers::sqrt2;
  const std::array<std::array<double, 2>, 4> circle{{{diag, diag}, {-diag, diag}, {-diag, -diag}, {diag, -diag}}};
  for (double z : {z0, z1}) {
    for (int iy = 0; iy < 4; ++iy)
      for (int ix = 0; ix < 4; ++ix) vertices.push_back(foam::vector({xs[ix], ys[iy], z}));
    for (auto& p : circle) vertices.push_back(foam::vector({cx + p[0], cy + p[1], z}));
  }
  auto lattice = [](int ix, int iy, int layer) { return layer * 20 + iy * 4 + ix; };
  auto on_circle = [](int q, int layer) { return layer * 20 + 16 + q; };  // q: 45, 135, 225, 315 deg
  const std::array<std::array<int, 2>, 4> corner_of{{{2, 2}, {1, 2}, {1, 1}, {2, 1}}};
  auto corner = [&](int q, int layer) { return lattice(corner_of[q][0], corner_of[q][1], layer); };

  // Outer columns/rows: uniform at the box, growing to `far` away from it.
  // Growth of at most 1 % per cell keeps the near wake resolved (and short gaps uniform).
  auto away = [&](double length) { return graded_edge(length, ds, far, 1.01); };
  const GradedEdge left = away(xs[1] - xs[0]), right = away(xs[3] - xs[2]);
  const GradedEdge below = away(ys[1] - ys[0]), above = away(ys[3] - ys[2]);
  const std::array<int, 3> ncol{left.cells, nq, right.cells}, nrow{below.cells, nq, above.cells};
  // Expansion is last/first in the block's x or y direction: cells shrink towards the box.
  const std::array<double, 3> gcol{1 / left.expansion, 1, right.expansion};
  const std::array<double, 3> grow{1 / below.expansion, 1, above.expansion};
  const GradedEdge radial = graded_edge(a - R, wall, ds, 1.2);
  // 3D: the O-grid extruded along the cylinder's z axis through the whole domain, in
  // uniform layers of about ds (the cells next to the O-grid box are then near cubes).
  const int nz = d.dim == 3 ? std::max(1, static_cast<int>(std::lround((z1 - z0) / ds))) : 1;

  std::vector<FoamValue> blocks;
  // sides[4], sides[5]: the z faces, the empty frontAndBack pair in 2D, z_min/z_max in 3D.
  std::vector<FoamValue> sides[6], wall_faces;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) {
      if (r == 1 && col == 1) continue;
      Hex h{lattice(col, r, 0), lattice(col + 1, r, 0), lattice(col + 1, r + 1, 0), lattice(col, r + 1, 0),
            lattice(col, r, 1), lattice(col + 1, r, 1), lattice(col + 1, r + 1, 1), lattice(col, r + 1, 1)};
      blocks.push_back(hex_block(h, {ncol[col], nrow[r], nz}, {gcol[col], grow[r], 1}));
      if (col == 0) sides[0].push_back(face_of(h, 0));
      if (col == 2) sides[1].push_back(face_of(h, 1));
      if (r == 0) sides[2].push_back(face_of(h, 2));
      if (r == 2) sides[3].push_back(face_of(h, 3));
      sides[4].push_back(face_of(h, 4));
      sides[5].push_back(face_of(h, 5));
    }
  // Ring blocks: local x runs out from the circle (graded), local y along the arc (CCW),
  // so every block sees the same radial grading on the shared diagonal edges.
  std::vector<FoamValue> edges;
  for (int qa : {2, 3, 0, 1}) {
    int qb = (qa + 1) % 4;
    Hex h{on_circle(qa, 0), corner(qa, 0), corner(qb, 0), on_circle(qb, 0),
          on_circle(qa, 1), corner(qa, 1), corner(qb, 1), on_circle(qb, 1)};
    blocks.push_back(hex_block(h, {radial.cells, nq, nz}, {radial.expansion, 1, 1}));
    wall_faces.push_back(face_of(h, 0));
    sides[4].push_back(face_of(h, 4));
    sides[5].push_back(face_of(h, 5));
    double mid = std::numbers::pi / 4 * (2 * qa + 2);  // halfway between the two circle points
    for (int layer = 0; layer < 2; ++layer) {
      double z = layer == 0 ? z0 : z1;
      edges.push_back(foam::join({"arc", on_circle(qa, layer), on_circle(qb, layer),
                                  foam::vector({cx + R * std::cos(mid), cy + R * std::sin(mid), z})}));
    }
  }
  auto& bm = plan.block_mesh;
  bm.set("scale", 1);
  bm.set("vertices", foam::list(vertices, true));
  bm.set("blocks", foam::list(blocks, true));
  bm.set("edges", foam::list(edges, true));
  std::vector<FoamValue> boundary;
  for (int s = 0; s < 2 * d.dim; ++s) {
    boundary.push_back(foam::named(side_names[s], side_patch(c, s, sides[s])));
    plan.patches.push_back(side_names[s]);
  }
  if (d.dim == 2) {
    std::vector<FoamValue> front_back;  // each block's front then back face, as blockMesh got them before 3D
    for (std::size_t b = 0; b < sides[4].size(); ++b) front_back.insert(front_back.end(), {sides[4][b], sides[5][b]});
    boundary.push_back(foam::named(front_and_back, empty_patch(front_back)));
    plan.patches.push_back(front_and_back);
  }
  boundary.push_back(foam::named(o.name, wall_patch(wall_faces)));
  plan.patches.push_back(o.name);
  bm.set("boundary", foam::list(boundary, true));
  bm.set("mergePatchPairs", foam::list({}));

  std::size_t cells = 4ul * radial.cells * nq;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col)
      if (!(r == 1 && col == 1)) cells += static_cast<std::size_t>(ncol[col]) * nrow[r];
  plan.cells = cells * static_cast<std::size_t>(nz);
  return plan;
}

// 3D sphere: the case grid as blockMesh background, snappyHexMesh cuts out the analytic
// sphere (searchableSphere, no STL), refines the cells it crosses to sphere_level, snaps
// onto it and adds `sphere_layers` prism layers (foam_mesh.md).
MeshPlan snappy_sphere_plan(const Case& c) {
  const auto& d = c.domain;
  const ObstacleSpec& o = c.obstacles.front();
  MeshPlan plan;
  case_grid_block(c, plan, false);
  plan.patches.push_back(o.name);
  plan.cells = 0;  // snappy decides
  plan.uses_snappy = true;
  const int level = sphere_refinement_level(c, o);
  const double h = d.h();

  FoamDictionary& s = plan.snappy;
  s.set("castellatedMesh", "true").set("snap", "true").set("addLayers", "true");
  s.sub("geometry").sub(o.name).set("type", "searchableSphere").set("centre", foam::vector(o.center)).set("radius", o.radius);

  FoamDictionary& cm = s.sub("castellatedMeshControls");
  cm.set("maxLocalCells", 2000000).set("maxGlobalCells", 20000000).set("minRefinementCells", 0);
  cm.set("maxLoadUnbalance", 0.1).set("nCellsBetweenLevels", 3);
  cm.set("features", foam::list({}));
  FoamDictionary& surface = cm.sub("refinementSurfaces").sub(o.name);
  surface.set("level", foam::list({level, level}));
  surface.sub("patchInfo").set("type", "wall");
  cm.set("resolveFeatureAngle", 30);
  cm.sub("refinementRegions");
  // A point in the fluid that lies on no face of any refinement level: inside the first
  // background cell, off its centre by irrational-looking fractions (load_case keeps the
  // sphere clear of every side).
  cm.set("locationInMesh", foam::vector({d.origin[0] + 0.5371 * h, d.origin[1] + 0.5617 * h,
                                         d.origin[2] + 0.5239 * h}));
  cm.set("allowFreeStandingZoneFaces", "true");

  FoamDictionary& sn = s.sub("snapControls");
  sn.set("nSmoothPatch", 3).set("tolerance", 2.0).set("nSolveIter", 30).set("nRelaxIter", 5);
  sn.set("nFeatureSnapIter", 10).set("implicitFeatureSnap", "false").set("explicitFeatureSnap", "false");
  sn.set("multiRegionFeatureSnap", "false");

  FoamDictionary& al = s.sub("addLayersControls");
  al.set("relativeSizes", "true");
  al.sub("layers").sub(o.name).set("nSurfaceLayers", sphere_layers);
  // Layers grow by 1.2 from the wall; the outermost is 0.4 of the refined cell next to it.
  al.set("expansionRatio", 1.2).set("finalLayerThickness", 0.4).set("minThickness", 0.1).set("nGrow", 0);
  al.set("featureAngle", 60).set("slipFeatureAngle", 30).set("nRelaxIter", 3).set("nSmoothSurfaceNormals", 1);
  al.set("nSmoothNormals", 3).set("nSmoothThickness", 10).set("maxFaceThicknessRatio", 0.5);
  al.set("maxThicknessToMedialRatio", 0.3).set("minMedialAxisAngle", 90).set("nBufferCellsNoExtrude", 0);
  al.set("nLayerIter", 50);

  // OpenFOAM's own defaults (etc/caseDicts/mesh/generation/meshQualityDict.cfg), written out.
  FoamDictionary& q = s.sub("meshQualityControls");
  q.set("maxNonOrtho", 65).set("maxBoundarySkewness", 20).set("maxInternalSkewness", 4).set("maxConcave", 80);
  q.set("minVol", 1e-13).set("minTetQuality", 1e-15).set("minArea", -1).set("minTwist", 0.02);
  q.set("minDeterminant", 0.001).set("minFaceWeight", 0.05).set("minVolRatio", 0.01).set("minTriangleTwist", -1);
  q.set("nSmoothScale", 4).set("errorReduction", 0.75);
  q.sub("relaxed").set("maxNonOrtho", 75);
  s.set("mergeTolerance", 1e-6);
  return plan;
}

bool along_z(const ObstacleSpec& o) { return std::abs(o.axis[2]) > 0.999; }

}  // namespace

int sphere_refinement_level(const Case& c, const ObstacleSpec& o) {
  const double around = 2 * std::numbers::pi * o.radius / c.domain.h();
  int level = 0;
  while (level < max_sphere_level && around * (1 << level) < c.openfoam.obstacle_faces) ++level;
  return level;
}

GradedEdge graded_edge(double length, double first, double largest, double max_ratio) {
  if (length <= first * 1.5) return {1, 1};
  // Uniform cells of `first` when they already end below `largest` growth is not needed.
  const int n_max = static_cast<int>(std::ceil(length / first - 1e-9));
  const int n_min = std::max(1, static_cast<int>(std::ceil(length / std::max(largest, first) - 1e-9)));
  GradedEdge best{n_max, 1.0};
  if (largest <= first * 1.0001) return {static_cast<int>(std::lround(length / first)), 1.0};
  for (int n = n_max; n >= n_min; --n) {
    // Ratio r of successive cells with first * (r^n - 1) / (r - 1) = length (bisection, r >= 1).
    double lo = 1.0, hi = 2.0;
    auto sum = [&](double r) { return r == 1.0 ? first * n : first * (std::pow(r, n) - 1) / (r - 1); };
    if (sum(1.0) > length) continue;  // n cells of `first` overshoot: too many cells
    while (sum(hi) < length) hi *= 2;
    for (int it = 0; it < 200; ++it) {
      double mid = 0.5 * (lo + hi);
      (sum(mid) < length ? lo : hi) = mid;
    }
    double r = 0.5 * (lo + hi);
    double last = first * std::pow(r, n - 1);
    if (last > largest * 1.0001 || r > max_ratio) break;  // fewer cells would need bigger ones or faster growth
    best = {n, std::pow(r, n - 1)};
  }
  return best;
}

std::size_t block_cell_label(const DomainSpec& d, const std::array<int, 3>& cell) {
  return static_cast<std::size_t>(cell[0]) +
         static_cast<std::size_t>(d.cells[0]) * (cell[1] + static_cast<std::size_t>(d.cells[1]) * (d.dim == 3 ? cell[2] : 0));
}

void check_mesh_mode(const Case& c, FoamMesh mesh) {
  if (mesh == FoamMesh::matched) return;
  const std::string where = c.source.string() + ": openfoam.mesh: ";
  const bool one = c.obstacles.size() == 1;
  const ObstacleShape shape = one ? c.obstacles[0].shape : ObstacleShape::box;
  if (c.domain.dim == 2 && !(one && shape == ObstacleShape::disc))
    throw CaseError(where + "\"bodyfitted\" needs exactly one [[obstacle]] with shape = \"disc\", the case has " +
                    std::to_string(c.obstacles.size()) + " obstacle(s)" + (one ? " of another shape" : ""));
  if (c.domain.dim == 3) {
    if (!one || (shape != ObstacleShape::cylinder && shape != ObstacleShape::sphere))
      throw CaseError(where + "\"bodyfitted\" in 3D needs exactly one [[obstacle]] with shape = \"cylinder\" (axis z: the "
                      "O-grid extruded) or \"sphere\" (snappyHexMesh), the case has " + std::to_string(c.obstacles.size()) +
                      " obstacle(s)" + (one ? " of another shape" : "") + "; or use \"matched\"");
    if (shape == ObstacleShape::cylinder && !along_z(c.obstacles[0]))
      throw CaseError(c.source.string() + ": obstacle[0].axis: expected [0, 0, 1] for the bodyfitted O-grid (it is extruded "
                      "along z), or openfoam.mesh = \"matched\"");
  }
  const auto& o = c.obstacles[0];
  if (shape == ObstacleShape::sphere && c.openfoam.far_field_at_grid)
    throw CaseError(c.source.string() + ": openfoam.far_field: expected \"graded\" for the sphere (\"grid\" sizes the "
                    "O-grid of a disc or cylinder; snappyHexMesh's background is the case grid already)");
  if (shape == ObstacleShape::sphere) {
    // snappy needs background cells between the sphere and every side to refine and snap in.
    for (int a = 0; a < 3; ++a) {
      const double gap = std::min(o.center[a] - o.radius - c.domain.origin[a],
                                  c.domain.origin[a] + c.domain.size[a] - o.center[a] - o.radius);
      if (gap < 2 * c.domain.h())
        throw CaseError(c.source.string() + ": obstacle[0].center: expected at least 2 cells (h = " + std::to_string(c.domain.h()) +
                        ") between the sphere and every side for the snappyHexMesh mesh (or use openfoam.mesh = \"matched\")");
    }
    return;
  }
  if (ogrid_half_width(c, o) < 1.2 * o.radius)
    throw CaseError(c.source.string() + ": obstacle[0].center: expected at least 0.4 radius of fluid between the " +
                    (c.domain.dim == 2 ? "disc" : "cylinder") + " and every side "
                    "for the bodyfitted O-grid (or use openfoam.mesh = \"matched\")");
}

MeshPlan plan_mesh(const Case& c, FoamMesh mesh) {
  check_mesh_mode(c, mesh);
  if (mesh == FoamMesh::matched) return matched_plan(c);
  if (c.obstacles[0].shape == ObstacleShape::sphere) return snappy_sphere_plan(c);
  return bodyfitted_plan(c);
}

}  // namespace mpapic::openfoam
