#pragma once
// PNG pictures of scalar fields through VTK's image pipeline (vtkLookupTable +
// vtkImageMapToColors + vtkPNGWriter): no display, no render window.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "compare/sampled_field.hpp"

namespace mpapic::compare {

// Panels (each nx * ny values, x fastest, NaN = masked, drawn grey) side by side on one
// diverging blue-white-red scale [lo, hi], with a colour bar from lo (left) to hi (right)
// along the bottom, its end and middle values printed under it, and `titles` over the
// panels (text by VTK's FreeType renderer). Small grids are enlarged by whole pixels.
void write_panels_png(const std::filesystem::path& file, int nx, int ny,
                      const std::vector<std::vector<double>>& panels, double lo, double hi,
                      const std::vector<std::string>& titles = {});

// Scalar point arrays on the comparison grid (its cell centres) as VTK ImageData, Float32,
// zlib-compressed (for the report's Q isosurfaces; ParaView opens it as it is).
void write_volume_vti(const std::filesystem::path& file, const SampleGrid& grid,
                      const std::vector<std::pair<std::string, std::vector<float>>>& arrays);

}  // namespace mpapic::compare
