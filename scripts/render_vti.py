#!/usr/bin/python3
"""Render one array of mpapic .vti frames (VTK XML ImageData, zlib-compressed appended raw
data, as data_formats/grid_frame_vtk.cpp writes it) to PNG with matplotlib.

usage: render_vti.py FRAME.vti [FRAME.vti ...] --array vorticity --component 2 --out DIR
       [--limit 20] [--mask-solid]
"""
import argparse
import os
import re
import struct
import zlib

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read_vti(path):
    data = open(path, "rb").read()
    start = data.index(b"<AppendedData")
    header = data[:start].decode()
    raw = data[data.index(b"_", start) + 1:]
    ext = [int(v) for v in re.search(r'WholeExtent="([^"]+)"', header).group(1).split()]
    dims = [ext[1] - ext[0] + 1, ext[3] - ext[2] + 1, ext[5] - ext[4] + 1]
    origin = [float(v) for v in re.search(r'Origin="([^"]+)"', header).group(1).split()]
    spacing = [float(v) for v in re.search(r'Spacing="([^"]+)"', header).group(1).split()]
    arrays = {}
    for m in re.finditer(r'<DataArray([^>]*)/?>', header):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        if "offset" not in attrs:
            continue
        off = int(attrs["offset"])
        nblocks, _, _ = struct.unpack_from("<III", raw, off)
        sizes = struct.unpack_from("<%dI" % nblocks, raw, off + 12)
        pos = off + 12 + 4 * nblocks
        chunks = []
        for s in sizes:
            chunks.append(zlib.decompress(raw[pos:pos + s]))
            pos += s
        values = np.frombuffer(b"".join(chunks), dtype="<f8")
        comps = int(attrs.get("NumberOfComponents", "1"))
        arrays[attrs["Name"]] = values.reshape(dims[2], dims[1], dims[0], comps)
    return dims, origin, spacing, arrays


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("frames", nargs="+")
    ap.add_argument("--array", default="vorticity")
    ap.add_argument("--component", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--limit", type=float, default=0.0, help="symmetric colour limit (0: from the data)")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for f in args.frames:
        dims, origin, spacing, arrays = read_vti(f)
        field = arrays[args.array][0, :, :, args.component].copy()
        if "solid" in arrays:
            field[arrays["solid"][0, :, :, 0] > 0.5] = np.nan
        lim = args.limit or np.nanmax(np.abs(field))
        x0, y0 = origin[0] - spacing[0] / 2, origin[1] - spacing[1] / 2
        extent = [x0, x0 + dims[0] * spacing[0], y0, y0 + dims[1] * spacing[1]]
        fig, ax = plt.subplots(figsize=(10, 10 * dims[1] / dims[0] + 0.8))
        im = ax.imshow(field, origin="lower", extent=extent, cmap="RdBu_r", vmin=-lim, vmax=lim)
        fig.colorbar(im, ax=ax, shrink=0.8, label=args.array)
        ax.set_title(args.title or os.path.basename(f))
        name = os.path.splitext(os.path.basename(f))[0] + "_" + args.array + ".png"
        fig.savefig(os.path.join(args.out, name), dpi=100, bbox_inches="tight")
        plt.close(fig)
        print(os.path.join(args.out, name))


if __name__ == "__main__":
    main()
