# ParaView: the APIC run and the OpenFOAM case side by side at one time, one colour map
# and one range. mpapic compare writes this file beside its outputs with the comparison's
# paths and time filled in below (the lines between the markers).
#   pvpython side_by_side.py                    # opens a window with the two views
#   pvbatch side_by_side.py --png views.png     # off-screen, one picture of both views
#   ParaView GUI: View > Python Shell > Run Script
# Options: --time T, --array velocity|vorticity (colour by |v| or by w_z), --range=LO,HI,
# --png FILE.
# OpenFOAM is read as it is (ParaView's reader; a decomposed case as "Decomposed Case"),
# the APIC run from its fields.pvd with its solid points left out; a 3D pair is shown on
# the mid z plane. The range is the union of both runs' ranges at that time, so equal
# colours mean equal values.
import argparse
import os

# --- filled in by mpapic compare ---
APIC = "@APIC@"
OPENFOAM = "@OPENFOAM@"
DECOMPOSED = @DECOMPOSED@
TIME = @TIME@
OPENFOAM_VELOCITY = "@VELOCITY@"
# --- end ---

from paraview.simple import (AssignViewToLayout, Calculator, ColorBy, CreateLayout, CreateView, GetColorTransferFunction,
                             Interact, OpenFOAMReader, PVDReader, Render, SaveScreenshot, Show, Slice, Text, Threshold)


def options():
    p = argparse.ArgumentParser(description="APIC and OpenFOAM side by side in ParaView")
    p.add_argument("--time", type=float, default=TIME, help="the time shown (default: compare's last comparison time)")
    p.add_argument("--array", choices=["velocity", "vorticity"], default="velocity",
                   help="velocity: |v|; vorticity: its z component (2D: the scalar vorticity)")
    p.add_argument("--range", type=lambda text: [float(v) for v in text.split(",")], metavar="LO,HI",
                   help="the colour range, e.g. --range=-10,10 (default: the union of both runs' ranges at that time)")
    p.add_argument("--png", help="write one picture of both views here (pvbatch) instead of opening a window")
    return p.parse_args()


def open_openfoam():
    # The reader takes the case's controlDict (ParaView's GUI asks for a *.foam file; the
    # reader behind it needs neither), so nothing is written into the case.
    r = OpenFOAMReader(FileName=os.path.join(OPENFOAM, "system", "controlDict"))
    r.CaseType = "Decomposed Case" if DECOMPOSED else "Reconstructed Case"
    r.MeshRegions = ["internalMesh"]
    r.CellArrays = [OPENFOAM_VELOCITY, "vorticity"]
    r.Createcelltopointfiltereddata = 0  # the cells' own values, as compare reads them
    r.SkipZeroTime = 0
    r.UpdatePipelineInformation()
    return r


def open_apic():
    # The solver's solid points (array 'solid' != 0) left out, as compare masks them.
    pvd = PVDReader(FileName=os.path.join(APIC, "fields.pvd"))
    pvd.UpdatePipelineInformation()
    pvd.UpdatePipeline(TIME)
    if pvd.GetPointDataInformation().GetArray("solid") is None:
        return pvd
    return Threshold(Input=pvd, Scalars=["POINTS", "solid"], LowerThreshold=-0.5, UpperThreshold=0.5)


def shown(source, association, function):
    # The one scalar both views show, under one name, so one colour map serves both.
    attribute = "Cell Data" if association == "CELLS" else "Point Data"
    return Calculator(Input=source, AttributeType=attribute, ResultArrayName=SHOWN, Function=function)


def value_range(source, association):
    source.UpdatePipeline(args.time)
    info = source.GetCellDataInformation() if association == "CELLS" else source.GetPointDataInformation()
    return info.GetArray(SHOWN).GetRange(0)


def mid_plane(source, z):
    # 3D: both runs cut at one z plane (the APIC grid's middle), their values on the cut.
    cut = Slice(Input=source)
    cut.SliceType = "Plane"
    cut.SliceType.Origin = [0.0, 0.0, z]
    cut.SliceType.Normal = [0.0, 0.0, 1.0]
    return cut


args = options()
apic_data = open_apic()
openfoam_data = open_openfoam()
apic_data.UpdatePipeline(args.time)
z_lo, z_hi = apic_data.GetDataInformation().GetBounds()[4:6]
if z_hi > z_lo:  # a 3D run (a 2D run's points lie in one plane)
    apic_data, openfoam_data = mid_plane(apic_data, 0.5 * (z_lo + z_hi)), mid_plane(openfoam_data, 0.5 * (z_lo + z_hi))
# velocity: |v|. vorticity: w_z; OpenFOAM's vorticity function object writes a vector,
# APIC's 2D vorticity is the scalar w_z, its 3D one a vector.
SHOWN = "|v|" if args.array == "velocity" else "w_z"
if args.array == "velocity":
    apic_function, openfoam_function = "mag(velocity)", f"mag({OPENFOAM_VELOCITY})"
else:
    apic_data.UpdatePipeline(args.time)
    components = apic_data.GetPointDataInformation().GetArray("vorticity").GetNumberOfComponents()
    apic_function, openfoam_function = ("vorticity" if components == 1 else "vorticity_Z"), "vorticity_Z"
sources = {"POINTS": shown(apic_data, "POINTS", apic_function), "CELLS": shown(openfoam_data, "CELLS", openfoam_function)}

lo, hi = float("inf"), -float("inf")
for association, source in sources.items():
    r = value_range(source, association)
    lo, hi = min(lo, r[0]), max(hi, r[1])
if args.array == "vorticity":  # signed: symmetric about 0
    lo, hi = -max(abs(lo), abs(hi)), max(abs(lo), abs(hi))
if args.range:
    lo, hi = args.range

lut = GetColorTransferFunction("mpapic_side_by_side")
lut.ApplyPreset("Cool to Warm" if args.array == "vorticity" else "Viridis (matplotlib)", True)
lut.AutomaticRescaleRangeMode = "Never"
lut.RescaleTransferFunction(lo, hi)
lut.ScalarRangeInitialized = 1

layout = CreateLayout("APIC | OpenFOAM")
views = []
for hint, (association, title) in enumerate([("POINTS", "APIC: " + APIC), ("CELLS", "OpenFOAM: " + OPENFOAM)], start=1):
    view = CreateView("RenderView")
    AssignViewToLayout(view=view, layout=layout, hint=hint)
    view.ViewTime = args.time
    view.OrientationAxesVisibility = 0
    display = Show(sources[association], view)
    ColorBy(display, (association, SHOWN))
    display.LookupTable = lut  # the one colour map and range of both views
    display.Ambient, display.Diffuse = 1.0, 0.0  # unlit: a colour is the map's, in both views
    display.SetScalarBarVisibility(view, True)
    label = Text(Text=f"{title}\nt = {args.time:g}, {args.array}, range [{lo:.4g}, {hi:.4g}]")
    label_display = Show(label, view)
    label_display.FontSize = 12
    label_display.WindowLocation = "Upper Center"
    view.InteractionMode = "2D"
    view.ResetCamera()
    views.append(view)
# One camera for both: the same region at the same zoom.
views[1].CameraPosition = views[0].CameraPosition
views[1].CameraFocalPoint = views[0].CameraFocalPoint
views[1].CameraViewUp = views[0].CameraViewUp
views[1].CameraParallelScale = views[0].CameraParallelScale
for v in views:
    Render(v)

if args.png:
    SaveScreenshot(args.png, layout, ImageResolution=[1600, 500])
    print(f"side_by_side.py: wrote {args.png} (t = {args.time:g}, {args.array} range [{lo:.4g}, {hi:.4g}])")
else:
    Interact(views[0])
