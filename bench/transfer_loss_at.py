#!/usr/bin/python3
"""The transfer phase's share of a Taylor-Green octant run's energy loss at time T, measured
and predicted (solver/apic_transfer.md "Damping per Fourier mode").

Usage: transfer_loss_at.py RUN T [KERNEL]    (RUN: an `mpapic run` folder of
cases/taylor_green_3d_re1600_octant.toml or a --set domain.cells of it; KERNEL: the factor
to predict with, quadratic (default) | linear | cubic)

Measured: each phase's rate of energy change at T from run.json's measured_change (central
differences over the frames either side of T), per unit mass, and its share of -dE/dt.
Predicted: the frame at T mirrored from the free-slip cell [0, pi]^3 into the periodic
[0, 2 pi]^3 cube (normal component odd across each mirror plane, tangential ones even), so
its FFT gives the exact modal energies; each component's cell-centred value is the mean of
its two faces along its own axis, a factor cos(theta_a / 2), divided back out so the energies
are the faces' (what run.json sums); then sum over modes of 2 e(k) (-ln G(k h)) x cycles per
unit time, with G the continuum factor of one G2P + P2G and the cycles counted from the
frames' step numbers around T (two per step with reflection)."""
import json
import math
import os
import sys
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

FACTORS = {  # per-axis continuum sums P (the value) and Q (the affine term), apic_transfer.md
    "quadratic": (lambda t: 11 / 20 + 13 / 30 * np.cos(t) + np.cos(2 * t) / 60,
                  lambda t: 43 / 140 - 17 / 70 * np.cos(t) - 9 / 140 * np.cos(2 * t)),
    "linear": (lambda t: (2 + np.cos(t)) / 3, lambda t: (1 - np.cos(t)) / 3),
    "cubic": (lambda t: 151 / 315 + 397 / 840 * np.cos(t) + np.cos(2 * t) / 21 + np.cos(3 * t) / 2520,
              lambda t: 491 / 1890 - 9 / 70 * np.cos(t) - 9 / 70 * np.cos(2 * t) - np.cos(3 * t) / 378),
}


def frame_file(run, t):
    for d in ET.parse(os.path.join(run, "fields.pvd")).getroot().iter("DataSet"):
        if abs(float(d.get("timestep")) - t) < 1e-9:
            return os.path.join(run, d.get("file"))
    sys.exit(f"{run}/fields.pvd: no frame at t = {t}")


def mirrored_cube(vti):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(vti)
    r.Update()
    img = r.GetOutput()
    n = img.GetDimensions()
    if not (n[0] == n[1] == n[2]):
        sys.exit(f"{vti}: expected a cube of cells, got {n}")
    n = n[0]
    u = np.transpose(vtk_to_numpy(img.GetPointData().GetArray("velocity")).reshape(n, n, n, 3), (2, 1, 0, 3))
    full = np.zeros((2 * n, 2 * n, 2 * n, 3))
    for sx in (1, -1):
        for sy in (1, -1):
            for sz in (1, -1):
                # Cell n + i of the cube mirrors cell n - 1 - i: the reversed block, each
                # component negated across its own axis' plane.
                block = u[::sx, ::sy, ::sz, :] * np.array([sx, sy, sz], dtype=float)
                sl = tuple(slice(0, n) if s == 1 else slice(n, 2 * n) for s in (sx, sy, sz))
                full[sl] = block
    return full


def main():
    run, t = sys.argv[1], float(sys.argv[2])
    kernel = sys.argv[3] if len(sys.argv) > 3 else "quadratic"
    rj = json.load(open(os.path.join(run, "run.json")))
    frames = rj["frames"]
    i = next(j for j, f in enumerate(frames) if abs(f["time"] - t) < 1e-9)
    if i == 0 or i + 1 >= len(frames):
        sys.exit("T needs a frame on each side")
    a, b = frames[i - 1], frames[i + 1]
    volume = math.pi ** 3
    span = b["time"] - a["time"]
    de = (b["kinetic_energy"] - a["kinetic_energy"]) / volume / span
    print(f"{run} at t = {t}: -dE/dt {-de:.5f} (per unit mass)")
    for phase in a["measured_change"]:
        r = (b["measured_change"][phase] - a["measured_change"][phase]) / volume / span
        if r != 0:
            print(f"  measured {phase:<11} {r:+.5f}  share {-r / -de:.3f}")
    splitting = tomllib.loads(rj["case_toml"]).get("apic", {}).get("splitting", "chorin")
    passes = 2 if splitting.endswith("reflection") else 1  # a transfer cycle per pass
    cycles = passes * (b["step"] - a["step"]) / span
    full = mirrored_cube(frame_file(run, t))
    N = full.shape[0]
    h = 2 * math.pi / N
    m = np.fft.fftfreq(N, d=1.0 / N)
    T = np.meshgrid(m * h, m * h, m * h, indexing="ij")
    P, Q = FACTORS[kernel]
    p, q = [P(x) for x in T], [Q(x) for x in T]
    G = p[0] * p[1] * p[2] + q[0] * p[1] * p[2] + p[0] * q[1] * p[2] + p[0] * p[1] * q[2]
    rate = -np.log(np.maximum(G, 1e-300)) * cycles
    energy = loss = 0.0
    for c in range(3):
        e = 0.5 * np.abs(np.fft.fftn(full[..., c]) / N ** 3) ** 2
        face = np.cos(T[c] / 2) ** 2
        e = np.where(face > 1e-3, e / np.maximum(face, 1e-3), 0.0)
        energy += e.sum()
        loss += (2 * rate * e).sum()
    print(f"  faces' energy from the mirrored cube {energy:.5f} (run.json {frames[i]['kinetic_energy'] / volume:.5f}); "
          f"{cycles:.1f} transfer cycles per unit time")
    print(f"  predicted transfer loss ({kernel} factor) {-loss:+.5f}  share {loss / -de:.3f}")


if __name__ == "__main__":
    main()
