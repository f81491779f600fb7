#!/usr/bin/python3
"""Benchmark numbers from an mpapic forces.csv: Strouhal number from the lift signal,
c_D max / mean, c_L max, over t >= --from. APIC forces carry step-to-step particle noise
(the pressure of each projection also removes the transfer's divergence), so the extrema
are also given after a centred moving average over --window time units, short against the
shedding period (it shrinks a sinusoid of period T by sinc(window / T)).

usage: force_summary.py RUN/forces.csv [--obstacle cylinder] [--from 4] [--window 0.02]
       [--length 0.1] [--velocity 1.0] [--force shared|surface|cv]

--force: which columns. shared (default): <o>_cd, <o>_cl, what both solvers write (for APIC the
measurement apic.force selects); surface / cv: the APIC solver's surface force
(<o>_cd_surface; <o>_cd in files that lack it) or its control-volume force (<o>_cd_cv:
solver/control_volume_force.md).
"""
import argparse
import csv

import numpy as np


def moving_average(t, y, window):
    out = np.empty_like(y)
    j0 = j1 = 0
    s = 0.0
    for i in range(len(t)):  # centred window [t_i - w/2, t_i + w/2], uneven steps
        while j1 < len(t) and t[j1] <= t[i] + window / 2:
            s += y[j1]
            j1 += 1
        while t[j0] < t[i] - window / 2:
            s -= y[j0]
            j0 += 1
        out[i] = s / (j1 - j0)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("forces")
    ap.add_argument("--obstacle", default="cylinder")
    ap.add_argument("--from", dest="t0", type=float, default=4.0)
    ap.add_argument("--window", type=float, default=0.02)
    ap.add_argument("--length", type=float, default=0.1)
    ap.add_argument("--velocity", type=float, default=1.0)
    ap.add_argument("--force", choices=["shared", "surface", "cv"], default="shared")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.forces)))
    t = np.array([float(r["time"]) for r in rows])
    suffix = {"shared": "", "cv": "_cv", "surface": "_surface"}[a.force]
    if suffix and a.obstacle + "_cd" + suffix not in rows[0]:
        if a.force != "surface":
            raise SystemExit("%s: no column %s_cd%s" % (a.forces, a.obstacle, suffix))
        suffix = ""  # a run from before the APIC solver wrote both: <o>_cd is the surface force
    cd = np.array([float(r[a.obstacle + "_cd" + suffix]) for r in rows])
    cl = np.array([float(r[a.obstacle + "_cl" + suffix]) for r in rows])
    cd_f, cl_f = moving_average(t, cd, a.window), moving_average(t, cl, a.window)
    m = t >= a.t0
    tm, clm = t[m], cl_f[m]
    # Strouhal: mean period between upward zero crossings of the filtered lift (minus its mean).
    s = clm - clm.mean()
    up = [tm[i] + (tm[i + 1] - tm[i]) * (-s[i]) / (s[i + 1] - s[i]) for i in range(len(s) - 1) if s[i] < 0 <= s[i + 1]]
    period = np.diff(up).mean() if len(up) > 2 else float("nan")
    st = a.length / (a.velocity * period)
    print("samples %d, t in [%.3f, %.3f], %d lift periods" % (m.sum(), tm[0], tm[-1], max(len(up) - 1, 0)))
    print("St            %.4f" % st)
    print("c_D max       raw %.4f   filtered %.4f" % (cd[m].max(), cd_f[m].max()))
    print("c_D mean      %.4f   (raw std %.4f, filtered std %.4f)" % (cd[m].mean(), cd[m].std(), cd_f[m].std()))
    print("c_L max       raw %.4f   filtered %.4f" % (cl[m].max(), cl_f[m].max()))
    print("c_L amplitude filtered %.4f" % (0.5 * (cl_f[m].max() - cl_f[m].min())))


if __name__ == "__main__":
    main()
