#!/usr/bin/python3
"""Render one array of mpapic .vti frames (VTK XML ImageData, as
data_formats/grid_frame_vtk.cpp writes it) to PNG: read with VTK's own reader
(python3-vtk9), drawn with matplotlib.

usage: render_vti.py FRAME.vti [FRAME.vti ...] --array vorticity --component 2 --out DIR
       [--limit 20] [--title TEXT]
"""
import argparse
import os
import sys

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLImageDataReader  # noqa: E402


def read_vti(path):
    """(dims, origin, spacing, {name: array [z, y, x, component]}) of the point data."""
    if not os.path.isfile(path):
        raise SystemExit(f"error: {path}: no such file")
    reader = vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    if image is None or image.GetNumberOfPoints() == 0:
        raise SystemExit(f"error: {path}: not a VTK ImageData file with points")
    dims = image.GetDimensions()
    pd = image.GetPointData()
    arrays = {}
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(i)
        values = vtk_to_numpy(a).astype(float)
        arrays[a.GetName()] = values.reshape(dims[2], dims[1], dims[0], a.GetNumberOfComponents())
    return dims, image.GetOrigin(), image.GetSpacing(), arrays


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("frames", nargs="+")
    ap.add_argument("--array", default="vorticity")
    ap.add_argument("--component", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--limit", type=float, default=0.0, help="symmetric colour limit (0: the 99.5th percentile of |value|)")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for f in args.frames:
        dims, origin, spacing, arrays = read_vti(f)
        if args.array not in arrays:
            sys.exit(f"error: {f}: no point array '{args.array}' (has: {', '.join(arrays)})")
        a = arrays[args.array]
        comp = min(args.component, a.shape[3] - 1)
        field = a[dims[2] // 2, :, :, comp].copy()
        if "solid" in arrays:
            field[arrays["solid"][dims[2] // 2, :, :, 0] > 0.5] = np.nan
        lim = args.limit or float(np.nanpercentile(np.abs(field), 99.5)) or 1.0
        x0, y0 = origin[0] - spacing[0] / 2, origin[1] - spacing[1] / 2
        extent = [x0, x0 + dims[0] * spacing[0], y0, y0 + dims[1] * spacing[1]]
        fig, ax = plt.subplots(figsize=(10, 10 * dims[1] / dims[0] + 0.8))
        cmap = plt.get_cmap("RdBu_r").copy()
        cmap.set_bad("0.6")
        im = ax.imshow(np.ma.masked_invalid(field), origin="lower", extent=extent, cmap=cmap, vmin=-lim, vmax=lim)
        fig.colorbar(im, ax=ax, shrink=0.8, label=f"{args.array}[{comp}]")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_title(args.title or os.path.basename(f))
        name = os.path.splitext(os.path.basename(f))[0] + "_" + args.array + ".png"
        fig.savefig(os.path.join(args.out, name), dpi=100, bbox_inches="tight")
        plt.close(fig)
        print(os.path.join(args.out, name))


if __name__ == "__main__":
    main()
