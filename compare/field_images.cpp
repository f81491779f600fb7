#include "compare/field_images.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkFreeTypeTools.h>
#include <vtkImageData.h>
#include <vtkImageMapToColors.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkStdString.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLImageDataWriter.h>

namespace mpapic::compare {

namespace {
// Text drawn into an RGB image with VTK's FreeType renderer (no display needed); x, y:
// the lower-left corner in image pixels (y up), anchor_x 0 / 0.5 / 1: left / centre / right.
void draw_text(vtkImageData* rgb, const std::string& text, int x, int y, double anchor_x) {
  vtkFreeTypeTools* ft = vtkFreeTypeTools::GetInstance();
  if (!ft || text.empty()) return;
  vtkNew<vtkTextProperty> tp;
  tp->SetFontFamilyToArial();
  tp->SetFontSize(12);
  tp->SetColor(0.1, 0.1, 0.1);
  tp->SetBackgroundOpacity(0.0);
  vtkNew<vtkImageData> img;
  int size[2] = {0, 0};
  if (!ft->RenderString(tp, vtkStdString(text), 72, img, size)) return;
  int tdims[3], dims[3];
  img->GetDimensions(tdims);
  rgb->GetDimensions(dims);
  int x0 = x - int(anchor_x * size[0]);
  x0 = std::clamp(x0, 0, std::max(0, dims[0] - size[0]));
  auto* dst = static_cast<unsigned char*>(rgb->GetScalarPointer());
  auto* src = static_cast<unsigned char*>(img->GetScalarPointer());
  int nsrc = img->GetNumberOfScalarComponents();
  for (int j = 0; j < std::min(size[1], tdims[1]); ++j)
    for (int i = 0; i < std::min(size[0], tdims[0]); ++i) {
      int X = x0 + i, Y = y + j;
      if (X < 0 || Y < 0 || X >= dims[0] || Y >= dims[1]) continue;
      const unsigned char* s = src + (std::size_t(j) * tdims[0] + i) * nsrc;
      double a = (nsrc == 4 ? s[3] : 255) / 255.0;
      unsigned char* d = dst + (std::size_t(Y) * dims[0] + X) * 3;
      for (int q = 0; q < 3; ++q) d[q] = static_cast<unsigned char>((1 - a) * d[q] + a * s[q]);
    }
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
}  // namespace

void write_panels_png(const std::filesystem::path& file, int nx, int ny, const std::vector<std::vector<double>>& panels,
                      double lo, double hi, const std::vector<std::string>& titles) {
  if (panels.empty() || nx <= 0 || ny <= 0) throw std::invalid_argument("write_panels_png: nothing to draw");
  if (!(hi > lo)) hi = lo + 1.0;
  const int s = std::clamp(int(std::ceil(240.0 / ny)), 1, 8);  // pixel scale
  const int gap = 6, bar = 18, sep = 6, text = 16;
  const int P = int(panels.size());
  const int W = std::max(P * nx * s + (P - 1) * gap, 160), H = text + bar + sep + ny * s + text;
  const double blank = std::numeric_limits<double>::max();  // gaps: drawn white (above range)
  vtkNew<vtkDoubleArray> v;
  v->SetNumberOfTuples(vtkIdType(W) * H);
  for (vtkIdType i = 0; i < vtkIdType(W) * H; ++i) v->SetValue(i, blank);
  // VTK images start at the bottom row: the colour bar first, the fields above it.
  for (int y = text; y < text + bar; ++y)
    for (int x = 0; x < W; ++x) v->SetValue(vtkIdType(y) * W + x, lo + (hi - lo) * (x + 0.5) / W);
  for (int p = 0; p < P; ++p) {
    if (panels[p].size() != std::size_t(nx) * ny) throw std::invalid_argument("write_panels_png: panel size");
    int x0 = p * (nx * s + gap);
    for (int j = 0; j < ny * s; ++j)
      for (int i = 0; i < nx * s; ++i)
        // Values beyond the range saturate at its ends (the above-range colour is the gaps'
        // white); NaN (masked) stays NaN, drawn grey.
        v->SetValue(vtkIdType(text + bar + sep + j) * W + x0 + i, std::clamp(panels[p][std::size_t(j / s) * nx + i / s], lo, hi));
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
  map->Update();
  vtkNew<vtkImageData> rgb;
  rgb->DeepCopy(map->GetOutput());
  // Labels: the scale under the colour bar, a title over each panel.
  draw_text(rgb, number_text(lo), 2, 2, 0.0);
  draw_text(rgb, number_text(0.5 * (lo + hi)), W / 2, 2, 0.5);
  draw_text(rgb, number_text(hi), W - 2, 2, 1.0);
  for (int p = 0; p < P && p < int(titles.size()); ++p)
    draw_text(rgb, titles[p], p * (nx * s + gap) + nx * s / 2, H - text + 2, 0.5);
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(rgb);
  writer->Write();
  if (writer->GetErrorCode() != 0) throw std::runtime_error(file.string() + ": could not write the PNG");
}

void write_volume_vti(const std::filesystem::path& file, const SampleGrid& grid,
                      const std::vector<std::pair<std::string, std::vector<float>>>& arrays) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(grid.n[0], grid.n[1], grid.n[2]);
  image->SetOrigin(grid.origin[0], grid.origin[1], grid.origin[2]);
  image->SetSpacing(grid.h, grid.h, grid.h);
  for (auto& [name, values] : arrays) {
    if (values.size() != grid.size()) throw std::invalid_argument("write_volume_vti: " + name + " does not match the grid");
    vtkNew<vtkFloatArray> a;
    a->SetName(name.c_str());
    a->SetNumberOfTuples(vtkIdType(values.size()));
    std::copy(values.begin(), values.end(), a->GetPointer(0));
    image->GetPointData()->AddArray(a);
  }
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) throw std::runtime_error(file.string() + ": could not write the VTK file");
}

}  // namespace mpapic::compare
