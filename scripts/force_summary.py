#!/usr/bin/python3
"""Benchmark numbers from an mpapic forces.csv: Strouhal number from the lift signal,
c_D max / mean, c_L max, over --from <= t <= --to. APIC forces carry step-to-step particle
noise (the pressure of each projection also removes the transfer's divergence), so the
extrema are also given after a centred moving average over --window time units, short
against the shedding period (it shrinks a sinusoid of period T by sinc(window / T)).

The lift's noise floor: the one-sided power spectral density of the raw c_L over the same
window (interpolated linearly onto as many uniform times as there are samples, mean and
linear trend removed, a Kaiser window with beta 14 (side lobes below 1e-13 of the peak, so
the shedding line's leakage stays under OpenFOAM's floor), one periodogram,
sum PSD df = variance), summarised above the third harmonic: the median and the mean PSD
over 3.5 f_L <= f <= --psd-fmax (f_L = 1 / the zero-crossing period), and the median in
octave bands from there (`lift_psd`).

usage: force_summary.py RUN/forces.csv [--obstacle cylinder] [--from 4] [--to T] [--window 0.02]
       [--length 0.1] [--velocity 1.0] [--force shared|surface|cv] [--psd-fmax 100]
       force_summary.py --self-test   (the PSD's normalisation and leakage on synthetic signals)

--force: which columns. shared (default): <o>_cd, <o>_cl, what both solvers write (for APIC the
measurement apic.force selects); surface / cv: the APIC solver's surface force
(<o>_cd_surface; <o>_cd in files that lack it) or its control-volume force (<o>_cd_cv:
solver/control_volume_force.md).
"""
import argparse
import csv
import sys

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


KAISER_BETA = 14.0


def lift_psd(t, y):
    """(f, PSD) of y(t): linear interpolation onto len(t) uniform times, mean and linear trend
    removed, Kaiser window (beta 14), one-sided, normalised so sum PSD df = the windowed
    variance (A^2 / 2 for a sine of amplitude A)."""
    n = len(t)
    tu = np.linspace(t[0], t[-1], n)
    dt = tu[1] - tu[0]
    yu = np.interp(tu, t, y)
    yu = yu - np.polyval(np.polyfit(tu - tu[0], yu, 1), tu - tu[0])
    w = np.kaiser(n, KAISER_BETA)
    spec = np.fft.rfft(yu * w)
    psd = 2.0 * dt * np.abs(spec) ** 2 / np.sum(w * w)
    psd[0] /= 2.0
    if n % 2 == 0:
        psd[-1] /= 2.0
    return np.fft.rfftfreq(n, dt), psd


def psd_summary(f, psd, f_lift, f_max):
    """Lines: the PSD above the third harmonic, 3.5 f_L <= f <= f_max, and by octave bands."""
    lo = 3.5 * f_lift
    f_max = min(f_max, f[-1])
    band = (f >= lo) & (f <= f_max)
    if not band.any():
        return ["c_L PSD above 3.5 f_L: no bins in [%.4g, %.4g]" % (lo, f_max)]
    lines = ["c_L PSD >3.5fL f %.4g..%.4g, %d bins: median %.3e   mean %.3e   variance %.3e"
             % (lo, f_max, band.sum(), np.median(psd[band]), psd[band].mean(), psd[band].sum() * (f[1] - f[0]))]
    a = lo
    while a < f_max:
        b = min(2 * a, f_max)
        m = (f >= a) & (f < b) if b < f_max else (f >= a) & (f <= b)
        if m.any():
            lines.append("c_L PSD band  f %8.4g..%-8.4g (%5.3g..%-5.3g f_L): median %.3e" % (a, b, a / f_lift, b / f_lift, np.median(psd[m])))
        a = b
    return lines


def self_test():
    """The PSD measures what it claims: white noise of variance s^2 sampled every dt (uneven
    steps, like the APIC solver's) has PSD 2 s^2 dt, so the band mean must come out within
    10 % of it (the linear interpolation from uneven steps smooths it by ~7 % below 50); and a clean shedding signal (c_L amplitude 1 at f_L = 2.95 with a third
    harmonic of 0.02, sampled at OpenFOAM's rate) must leave the band above 3.5 f_L below
    1e-13 (the window's leakage is not what separates the solvers)."""
    rng = np.random.default_rng(1)
    f_l, dt, sigma = 2.95, 0.0023, 0.01
    means = []
    for _ in range(8):  # 8 realisations: the band mean's scatter is then ~3 %
        t = np.cumsum(dt * (1 + 0.1 * rng.uniform(-1, 1, 4000)))
        t = t[(t >= 3) & (t <= 6)]
        f, p = lift_psd(t, np.sin(2 * np.pi * f_l * t) + sigma * rng.standard_normal(len(t)))
        band = (f >= 3.5 * f_l) & (f <= 50)
        means.append(p[band].mean())
    ratio = np.mean(means) / (2 * sigma ** 2 * dt)
    t2 = np.arange(3, 6, 2.1e-4)
    clean = np.sin(2 * np.pi * f_l * t2 + 0.3) + 0.02 * np.sin(2 * np.pi * 3 * f_l * t2)
    f2, p2 = lift_psd(t2, clean)
    band2 = (f2 >= 3.5 * f_l) & (f2 <= 100)
    leak = np.median(p2[band2])
    ok = abs(ratio - 1) < 0.1 and leak < 1e-13
    print("white noise: band mean PSD / (2 s^2 dt) = %.3f (want 1 +- 0.1)" % ratio)
    print("clean shedding: band median PSD %.2e (want < 1e-13)" % leak)
    print("self-test", "passed" if ok else "FAILED")
    return 0 if ok else 1


def main():
    if sys.argv[1:] == ["--self-test"]:
        raise SystemExit(self_test())
    ap = argparse.ArgumentParser()
    ap.add_argument("forces")
    ap.add_argument("--obstacle", default="cylinder")
    ap.add_argument("--from", dest="t0", type=float, default=4.0)
    ap.add_argument("--to", dest="t1", type=float, default=float("inf"))
    ap.add_argument("--window", type=float, default=0.02)
    ap.add_argument("--length", type=float, default=0.1)
    ap.add_argument("--velocity", type=float, default=1.0)
    ap.add_argument("--force", choices=["shared", "surface", "cv"], default="shared")
    ap.add_argument("--psd-fmax", type=float, default=100.0, help="top of the lift PSD's band (1 / time)")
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
    m = (t >= a.t0) & (t <= a.t1)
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
    f, psd = lift_psd(tm, cl[m])
    print("c_L PSD       %d samples, uniform dt %.4g, df %.4g, Nyquist %.4g, Kaiser beta %g periodogram"
          % (m.sum(), (tm[-1] - tm[0]) / (m.sum() - 1), f[1] - f[0], f[-1], KAISER_BETA))
    if np.isfinite(period):
        print("\n".join(psd_summary(f, psd, 1.0 / period, a.psd_fmax)))


if __name__ == "__main__":
    main()
