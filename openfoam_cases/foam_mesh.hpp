#pragma once
// Meshes for the OpenFOAM reference: `matched` (blockMesh on the case grid, obstacle cells
// removed by topoSet + subsetMesh with the solver's fluid_cell rule) and `bodyfitted`
// (an O-grid of blocks around one disc, graded towards the wall; in 3D the same O-grid
// extruded along a z-axis cylinder, or snappyHexMesh on a searchableSphere with layers).
// See foam_mesh.md.

#include <string>
#include <vector>

#include "data_formats/case_file.hpp"
#include "data_formats/foam_dictionary.hpp"

namespace mpapic::openfoam {

// One obstacle-removal pass on the matched mesh: topoSetDict.<obstacle> selects the
// cells to keep, subsetMesh moves the exposed faces into the obstacle's patch.
struct ObstacleCut {
  std::string obstacle;
  FoamDictionary topo_set;
  std::size_t removed = 0;
};

struct MeshPlan {
  FoamDictionary block_mesh;
  std::vector<ObstacleCut> cuts;   // matched mesh only, one per obstacle with cells
  // bodyfitted sphere: snappyHexMesh carves it out of the blockMesh background (empty: no snappy step)
  FoamDictionary snappy;
  bool uses_snappy = false;
  double thickness = 0;            // 2D: z extent of the one-cell-thick mesh (the case's h)
  std::size_t cells = 0;           // expected cell count after all cuts; 0 when snappy decides it
  std::vector<std::string> patches;  // every patch name: sides, obstacles, frontAndBack (2D)
};

// snappyHexMesh around a sphere: the deepest refinement level and the prism layers on it.
inline constexpr int max_sphere_level = 4;
inline constexpr int sphere_layers = 3;
// The sphere's refinement level: the fewest halvings of h (at most max_sphere_level) that
// put at least openfoam.obstacle_faces cells around its equator.
int sphere_refinement_level(const Case& c, const ObstacleSpec& o);

// Name of the empty front/back patch pair of a 2D mesh.
inline const std::string front_and_back = "frontAndBack";

// The body-fitted mesh's sizes: from openfoam.obstacle_faces, wall_cell and far_cell, or
// with openfoam.far_field = "grid" (O-grid only) the box's cells at most h and the far field h.
struct OgridSizes {
  int faces = 0;    // cell faces around the obstacle, a quarter per ring block
  double box = 0;   // cell size along the O-grid's box
  double wall = 0;  // height of the first cell on the obstacle
  double far = 0;   // largest cell away from the box
};
OgridSizes ogrid_sizes(const Case& c);

// Throws CaseError naming the key when the mesh mode cannot be built for this case.
void check_mesh_mode(const Case& c, FoamMesh mesh);

MeshPlan plan_mesh(const Case& c, FoamMesh mesh);

// Cells of a graded edge: `cells`, and blockMesh's expansion ratio (last/first cell).
struct GradedEdge {
  int cells = 1;
  double expansion = 1;
};
// Cells over length L starting at size `first` and growing geometrically to at most
// `largest` by at most `max_ratio` per cell (the smallest count that keeps both).
GradedEdge graded_edge(double length, double first, double largest, double max_ratio);

// blockMesh's cell label of grid cell (i, j, k) in a single-block mesh (i fastest).
std::size_t block_cell_label(const DomainSpec& d, const std::array<int, 3>& cell);

}  // namespace mpapic::openfoam
