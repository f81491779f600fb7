#!/usr/bin/env python3
"""Q-criterion isosurfaces of mpapic compare's 3D runs, rendered off-screen with VTK.

    render_q.py OUT.png TITLE FILE.vti:LABEL:THRESHOLD [FILE.vti:LABEL:THRESHOLD ...]

Each FILE.vti (compare's images/q_<label>_t<T>.vti: point arrays `q` and `valid`) gets one
viewport, side by side, the same camera: the surface Q = THRESHOLD (the run's own vortex
threshold, compare/vortex_statistics.md) coloured by height z, the domain's outline, and
the masked points (solids) as a grey surface. Run by report.py in a child process (under
xvfb-run when there is no display: Debian's VTK renders through X), so a failing OpenGL
context costs the picture, never the report. Exit 0 written, 1 failed.
"""
import sys

import vtk


def viewport_actors(path, label, threshold):
    reader = vtk.vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    img = reader.GetOutput()
    if img.GetPointData().GetArray("q") is None:
        raise RuntimeError(f"{path}: no point array q")
    actors = []
    img.GetPointData().SetActiveScalars("q")
    contour = vtk.vtkFlyingEdges3D()
    contour.SetInputData(img)
    contour.SetValue(0, threshold)
    contour.ComputeNormalsOn()
    contour.ComputeScalarsOff()
    contour.Update()
    surf = contour.GetOutput()
    elev = vtk.vtkElevationFilter()
    elev.SetInputData(surf)
    b = img.GetBounds()
    elev.SetLowPoint(0, 0, b[4])
    elev.SetHighPoint(0, 0, b[5])
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(elev.GetOutputPort())
    lut = vtk.vtkLookupTable()
    lut.SetHueRange(0.62, 0.0)
    lut.SetSaturationRange(0.75, 0.75)
    lut.SetValueRange(0.95, 0.95)
    lut.Build()
    mapper.SetLookupTable(lut)
    mapper.SetScalarRange(0, 1)
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    actor.GetProperty().SetSpecular(0.25)
    actors.append(actor)
    solid_inside = False
    # Masked points (solids, outside the reference mesh): the 0.5 surface of `valid`.
    valid = img.GetPointData().GetArray("valid")
    if valid is not None and valid.GetRange()[0] < 0.5:
        img2 = vtk.vtkImageData()
        img2.ShallowCopy(img)
        img2.GetPointData().SetActiveScalars("valid")
        solid = vtk.vtkFlyingEdges3D()
        solid.SetInputData(img2)
        solid.SetValue(0, 0.5)
        sm = vtk.vtkPolyDataMapper()
        sm.SetInputConnection(solid.GetOutputPort())
        sm.ScalarVisibilityOff()
        sa = vtk.vtkActor()
        sa.SetMapper(sm)
        sa.GetProperty().SetColor(0.3, 0.3, 0.34)
        actors.append(sa)
        solid_inside = True
    if solid_inside:
        actor.GetProperty().SetOpacity(0.55)  # so the solids inside the vortices show
    outline = vtk.vtkOutlineFilter()
    outline.SetInputData(img)
    om = vtk.vtkPolyDataMapper()
    om.SetInputConnection(outline.GetOutputPort())
    oa = vtk.vtkActor()
    oa.SetMapper(om)
    oa.GetProperty().SetColor(0.1, 0.1, 0.1)
    actors.append(oa)
    axes = vtk.vtkCubeAxesActor()  # x, y, z on the box edges nearest the viewer (the box is the domain)
    axes.SetBounds(b)
    axes.SetXTitle("x")
    axes.SetYTitle("y")
    axes.SetZTitle("z")
    axes.SetFlyModeToClosestTriad()
    axes.XAxisLabelVisibilityOff()
    axes.YAxisLabelVisibilityOff()
    axes.ZAxisLabelVisibilityOff()
    axes.XAxisMinorTickVisibilityOff()
    axes.YAxisMinorTickVisibilityOff()
    axes.ZAxisMinorTickVisibilityOff()
    for i in range(3):
        axes.GetTitleTextProperty(i).SetColor(0.1, 0.1, 0.1)
        axes.GetLabelTextProperty(i).SetColor(0.1, 0.1, 0.1)
    axes.GetXAxesLinesProperty().SetColor(0.1, 0.1, 0.1)
    axes.GetYAxesLinesProperty().SetColor(0.1, 0.1, 0.1)
    axes.GetZAxesLinesProperty().SetColor(0.1, 0.1, 0.1)
    title = vtk.vtkTextActor()
    title.SetInput(f"{label}: Q = {threshold:.3g} ({surf.GetNumberOfCells()} triangles)")
    tp = title.GetTextProperty()
    tp.SetFontSize(15)
    tp.SetColor(0.1, 0.1, 0.1)
    title.SetPosition(8, 8)
    return actors, axes, title, b


def main(argv):
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 1
    out, heading, specs = argv[1], argv[2], argv[3:]
    n = len(specs)
    ncol = min(n, 3)
    nrow = (n + ncol - 1) // ncol
    size = 420
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetAlphaBitPlanes(1)
    win.SetMultiSamples(0)
    win.SetSize(size * ncol, size * nrow + 30)
    camera = None
    for i, spec in enumerate(specs):
        path, label, threshold = spec.rsplit(":", 2)
        actors, axes, title, b = viewport_actors(path, label, float(threshold))
        r, c = divmod(i, ncol)
        ren = vtk.vtkRenderer()
        h = size * nrow + 30  # a 30-pixel heading on top, then rows of size x size viewports
        ren.SetViewport(c / ncol, (h - 30 - (r + 1) * size) / h, (c + 1) / ncol, (h - 30 - r * size) / h)
        ren.SetBackground(1, 1, 1)
        ren.SetUseDepthPeeling(1)  # translucent Q surfaces over the solids, sorted per pixel
        ren.SetMaximumNumberOfPeels(8)
        for a in actors:
            ren.AddActor(a)
        axes.SetCamera(ren.GetActiveCamera())
        ren.AddActor(axes)
        ren.AddActor2D(title)
        if camera is None:
            ren.ResetCamera(b)
            cam = ren.GetActiveCamera()
            cam.Azimuth(35)
            cam.Elevation(25)
            cam.Zoom(0.85)
            ren.ResetCameraClippingRange()
            camera = cam
        else:
            ren.SetActiveCamera(camera)
            axes.SetCamera(camera)
        win.AddRenderer(ren)
    head = vtk.vtkRenderer()
    head.SetViewport(0, 1 - 30 / (size * nrow + 30), 1, 1)
    head.SetBackground(1, 1, 1)
    t = vtk.vtkTextActor()
    t.SetInput(heading)
    t.GetTextProperty().SetFontSize(16)
    t.GetTextProperty().SetColor(0, 0, 0)
    t.SetPosition(8, 6)
    head.AddActor2D(t)
    win.AddRenderer(head)
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(out)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except Exception as e:  # noqa: BLE001  the parent reports why there is no picture
        print(f"render_q: {e}", file=sys.stderr)
        sys.exit(1)
