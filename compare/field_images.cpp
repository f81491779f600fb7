#include "compare/field_images.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkImageMapToColors.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>

namespace mpapic::compare {

void write_panels_png(const std::filesystem::path& file, int nx, int ny, const std::vector<std::vector<double>>& panels,
                      double lo, double hi) {
  if (panels.empty() || nx <= 0 || ny <= 0) throw std::invalid_argument("write_panels_png: nothing to draw");
  if (!(hi > lo)) hi = lo + 1.0;
  const int s = std::clamp(int(std::ceil(240.0 / ny)), 1, 8);  // pixel scale
  const int gap = 6, bar = 18, sep = 6;
  const int P = int(panels.size());
  const int W = P * nx * s + (P - 1) * gap, H = bar + sep + ny * s;
  const double blank = std::numeric_limits<double>::max();  // gaps: drawn white (above range)
  vtkNew<vtkDoubleArray> v;
  v->SetNumberOfTuples(vtkIdType(W) * H);
  for (vtkIdType i = 0; i < vtkIdType(W) * H; ++i) v->SetValue(i, blank);
  // VTK images start at the bottom row: the colour bar first, the fields above it.
  for (int y = 0; y < bar; ++y)
    for (int x = 0; x < W; ++x) v->SetValue(vtkIdType(y) * W + x, lo + (hi - lo) * (x + 0.5) / W);
  for (int p = 0; p < P; ++p) {
    if (panels[p].size() != std::size_t(nx) * ny) throw std::invalid_argument("write_panels_png: panel size");
    int x0 = p * (nx * s + gap);
    for (int j = 0; j < ny * s; ++j)
      for (int i = 0; i < nx * s; ++i)
        v->SetValue(vtkIdType(bar + sep + j) * W + x0 + i, panels[p][std::size_t(j / s) * nx + i / s]);
  }
  vtkNew<vtkImageData> image;
  image->SetDimensions(W, H, 1);
  v->SetName("value");
  image->GetPointData()->SetScalars(v);

  // Diverging map (Moreland's cool-warm end points through a light grey-white middle).
  vtkNew<vtkLookupTable> lut;
  const int n = 256;
  lut->SetNumberOfTableValues(n);
  lut->SetTableRange(lo, hi);
  const double a[3] = {0.230, 0.299, 0.754}, m[3] = {0.965, 0.965, 0.965}, b[3] = {0.706, 0.016, 0.150};
  for (int i = 0; i < n; ++i) {
    double t = double(i) / (n - 1);
    double c[3];
    for (int q = 0; q < 3; ++q) c[q] = t < 0.5 ? a[q] + (m[q] - a[q]) * (2 * t) : m[q] + (b[q] - m[q]) * (2 * t - 1);
    lut->SetTableValue(i, c[0], c[1], c[2], 1.0);
  }
  lut->SetNanColor(0.55, 0.55, 0.55, 1.0);
  lut->UseAboveRangeColorOn();
  lut->SetAboveRangeColor(1.0, 1.0, 1.0, 1.0);
  lut->UseBelowRangeColorOff();
  lut->Build();
  vtkNew<vtkImageMapToColors> map;
  map->SetInputData(image);
  map->SetLookupTable(lut);
  map->SetOutputFormatToRGB();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputConnection(map->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0) throw std::runtime_error(file.string() + ": could not write the PNG");
}

}  // namespace mpapic::compare
