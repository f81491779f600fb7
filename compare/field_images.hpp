#pragma once
// PNG pictures of scalar fields through VTK's image pipeline (vtkLookupTable +
// vtkImageMapToColors + vtkPNGWriter): no display, no render window.

#include <filesystem>
#include <vector>

namespace mpapic::compare {

// Panels (each nx * ny values, x fastest, NaN = masked, drawn grey) side by side on one
// diverging blue-white-red scale [lo, hi], with a colour bar from lo (left) to hi (right)
// along the bottom. Small grids are enlarged by whole pixels.
void write_panels_png(const std::filesystem::path& file, int nx, int ny,
                      const std::vector<std::vector<double>>& panels, double lo, double hi);

}  // namespace mpapic::compare
