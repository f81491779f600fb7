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
octave bands from there (`lift_psd`), and the median over the top half of the band below the
Nyquist frequency (a per-step white noise stays flat to it; a noise correlated over several
steps falls off).

Whether the noise is per-step, an odd-even (period-2) mode or correlated over several steps:
the lag-1 autocorrelation of the raw c_L high-passed above f_c = 3.5 f_L + 5 df (df = 1 / the
window; the 5 bins clear the Kaiser main lobe of the third harmonic), per step, not per time
(`lag1_autocorrelation`): the spectrum of the samples as a sequence (mean and trend removed,
the same Kaiser window) with the bins below f_c dropped, sum P_k cos(2 pi k / n) / sum P_k.
White noise gives the band's own value (printed beside it, near -f_c / f_Nyquist), a
period-2 mode -1, a differenced white measurement noise (dM / dt of a noisy M) -0.5, a noise
correlated over several steps a positive value.

usage: force_summary.py [LABEL=]RUN/forces.csv ... [--obstacle cylinder] [--from 4] [--to T]
       [--window 0.02] [--length 0.1] [--velocity 1.0] [--force shared|surface|cv]
       [--psd-fmax 100] [--plot FIGURE.png]
       force_summary.py --self-test   (the PSD's normalisation and leakage on synthetic signals)

--force: which columns. shared (default): <o>_cd, <o>_cl, what both solvers write (for APIC the
measurement apic.force selects); surface / cv: the APIC solver's surface force
(<o>_cd_surface; <o>_cd in files that lack it) or its control-volume force (<o>_cd_cv:
solver/control_volume_force.md).

Several files (e.g. apic=A/forces.csv openfoam=B/openfoam/forces.csv) are summarised one
after the other under "== LABEL" headers; --plot draws them together: c_D and c_L over the
window (raw, and for APIC's noisy signal the filtered curve) and the c_L PSDs, with the
third-harmonic line where the floor's band starts.
"""
import argparse
import csv
import os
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


def lag1_autocorrelation(y, k_cut):
    """(rho_1, rho_1 of white noise in the same band) of the sequence y (index = step) keeping
    only the Fourier bins k >= k_cut of the n-point sequence (mean and linear trend removed,
    Kaiser window beta 14): the one-sided power P_k weighs cos(2 pi k / n)."""
    n = len(y)
    i = np.arange(n)
    yd = y - np.polyval(np.polyfit(i, y, 1), i)
    p = np.abs(np.fft.rfft(yd * np.kaiser(n, KAISER_BETA))) ** 2
    k = np.arange(len(p))
    wt = np.where((k == 0) | (2 * k == n), 1.0, 2.0) * (k >= k_cut)
    c = np.cos(2 * np.pi * k / n)
    return np.sum(wt * p * c) / np.sum(wt * p), np.sum(wt * c) / np.sum(wt)


def lag1_cut(n, t0, t1, f_lift):
    """The first bin the autocorrelation keeps: 3.5 f_L + 5 df, df = 1 / (t1 - t0), as an index of
    the n-point sequence."""
    return int(np.ceil((3.5 * f_lift + 5.0 / (t1 - t0)) * (t1 - t0) * n / (n - 1)))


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
    top = f >= f[-1] / 2
    lines.append("c_L PSD top half f %.4g..%.4g (to Nyquist), %d bins: median %.3e" % (f[-1] / 2, f[-1], top.sum(), np.median(psd[top])))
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
    # The lag-1 autocorrelation of the high-passed noise under a shedding signal 100 times its
    # amplitude (with a third harmonic), one time unit at APIC's rate: white noise must give the
    # band's white value, a period-2 mode (+-s every other step) -1, an AR(1) noise with
    # phi = 0.6 its spectrum's value sum S_k cos / sum S_k, S_k = 1 / |1 - phi e^(-i w_k)|^2, and
    # a differenced white noise -0.5 (each within 0.05).
    t3 = np.arange(3, 4, 0.00227)
    n3 = len(t3)
    shed = np.sin(2 * np.pi * f_l * t3 + 0.3) + 0.03 * np.sin(2 * np.pi * 3 * f_l * t3 + 1.0)
    kc = lag1_cut(n3, t3[0], t3[-1], f_l)
    e = sigma * rng.standard_normal(n3 + 1)
    ar = np.zeros(n3)
    for i in range(1, n3):
        ar[i] = 0.6 * ar[i - 1] + e[i]
    k = np.arange(n3 // 2 + 1)
    wk = np.where((k == 0) | (2 * k == n3), 1.0, 2.0) * (k >= kc)
    s_ar = 1.0 / np.abs(1 - 0.6 * np.exp(-2j * np.pi * k / n3)) ** 2
    want_ar = np.sum(wk * s_ar * np.cos(2 * np.pi * k / n3)) / np.sum(wk * s_ar)
    cases = [("white", e[1:], None), ("period-2", sigma * (-1.0) ** np.arange(n3), -1.0),
             ("AR(1) 0.6", ar, want_ar), ("differenced white", np.diff(e), -0.5)]
    for name, noise, want in cases:
        r1, white = lag1_autocorrelation(shed + noise, kc)
        want = white if want is None else want
        good = abs(r1 - want) < 0.05
        ok = ok and good
        print("lag-1 autocorrelation, %s noise: %.3f (want %.3f +- 0.05)%s" % (name, r1, want, "" if good else "  FAILED"))
    # Reading a forces.csv and drawing it: a shedding signal at St 0.295 (D 0.1, U 1) with
    # c_D = 3.2 + 0.03 sin(2 w t) must read back St within 0.5 % and c_D max 3.23, and two
    # labelled files must make one figure.
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        t4 = np.arange(0, 5, 0.002)
        path = os.path.join(d, "forces.csv")
        with open(path, "w") as out:
            out.write("time,cylinder_fx,cylinder_fy,cylinder_cd,cylinder_cl\n")
            for ti in t4:
                cd4, cl4 = 3.2 + 0.03 * np.sin(4 * np.pi * f_l * ti), np.sin(2 * np.pi * f_l * ti)
                out.write("%.6f,0,0,%.9f,%.9f\n" % (ti, cd4, cl4))
        a = argparse.Namespace(force="shared", obstacle="cylinder", window=0.02, t0=3.0, t1=5.0, length=0.1,
                                velocity=1.0, psd_fmax=100.0)
        s4 = Series("synthetic", path, a)
        figure = os.path.join(d, "forces.png")
        plot([s4, Series("again", path, a)], a, figure)
        good = abs(s4.st / 0.295 - 1) < 5e-3 and abs(s4.cd.max() - 3.23) < 1e-4 and os.path.getsize(figure) > 10000
        ok = ok and good
        print("forces.csv read back: St %.4f (want 0.295), c_D max %.4f (want 3.23), figure %d bytes%s"
              % (s4.st, s4.cd.max(), os.path.getsize(figure), "" if good else "  FAILED"))
    print("self-test", "passed" if ok else "FAILED")
    return 0 if ok else 1


class Series:
    """One forces.csv over the window: the raw and filtered coefficients and the lift PSD."""

    def __init__(self, label, path, a):
        # '#' lines state the coefficients' scale (forces.csv's head); the header follows them.
        rows = list(csv.DictReader(line for line in open(path) if not line.startswith("#")))
        if not rows:
            raise SystemExit("%s: no rows" % path)
        t = np.array([float(r["time"]) for r in rows])
        suffix = {"shared": "", "cv": "_cv", "surface": "_surface"}[a.force]
        if a.obstacle + "_cd" not in rows[0]:
            raise SystemExit("%s: no column %s_cd (obstacles: %s)" % (path, a.obstacle, ", ".join(
                k[:-3] for k in rows[0] if k.endswith("_cd"))))
        if suffix and a.obstacle + "_cd" + suffix not in rows[0]:
            if a.force != "surface":
                raise SystemExit("%s: no column %s_cd%s" % (path, a.obstacle, suffix))
            suffix = ""  # a run from before the APIC solver wrote both: <o>_cd is the surface force
        cd = np.array([float(r[a.obstacle + "_cd" + suffix]) for r in rows])
        cl = np.array([float(r[a.obstacle + "_cl" + suffix]) for r in rows])
        cd_f, cl_f = moving_average(t, cd, a.window), moving_average(t, cl, a.window)
        m = (t >= a.t0) & (t <= a.t1)
        if m.sum() < 4:
            raise SystemExit("%s: %d samples in t = %g..%g" % (path, m.sum(), a.t0, a.t1))
        self.label, self.t, self.cd, self.cl, self.cd_f, self.cl_f = label, t[m], cd[m], cl[m], cd_f[m], cl_f[m]
        # Strouhal: mean period between upward zero crossings of the filtered lift (minus its mean).
        s = self.cl_f - self.cl_f.mean()
        tm = self.t
        up = [tm[i] + (tm[i + 1] - tm[i]) * (-s[i]) / (s[i + 1] - s[i]) for i in range(len(s) - 1) if s[i] < 0 <= s[i + 1]]
        self.periods = max(len(up) - 1, 0)
        self.period = np.diff(up).mean() if len(up) >= 2 else float("nan")  # one period is enough for f_L
        self.st = a.length / (a.velocity * self.period)
        self.f, self.psd = lift_psd(tm, self.cl)

    def summary(self, a):
        tm, n = self.t, len(self.t)
        lines = ["samples %d, t in [%.3f, %.3f], %d lift periods" % (n, tm[0], tm[-1], self.periods),
                 "St            %.4f" % self.st,
                 "c_D max       raw %.4f   filtered %.4f" % (self.cd.max(), self.cd_f.max()),
                 "c_D mean      %.4f   (raw std %.4f, filtered std %.4f)" % (self.cd.mean(), self.cd.std(), self.cd_f.std()),
                 "c_L max       raw %.4f   filtered %.4f" % (self.cl.max(), self.cl_f.max()),
                 "c_L amplitude filtered %.4f" % (0.5 * (self.cl_f.max() - self.cl_f.min())),
                 "c_L PSD       %d samples, uniform dt %.4g, df %.4g, Nyquist %.4g, Kaiser beta %g periodogram"
                 % (n, (tm[-1] - tm[0]) / (n - 1), self.f[1] - self.f[0], self.f[-1], KAISER_BETA)]
        if np.isfinite(self.period):
            lines += psd_summary(self.f, self.psd, 1.0 / self.period, a.psd_fmax)
            kc = lag1_cut(n, tm[0], tm[-1], 1.0 / self.period)
            r1, white = lag1_autocorrelation(self.cl, kc)
            lines.append("c_L lag-1 autocorrelation (per step, above %.4g): %.3f   (white noise in that band: %.3f)"
                         % (kc / (tm[-1] - tm[0]) * (n - 1) / n, r1, white))
        return lines


def plot(series, a, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(3, 1, figsize=(9, 10))
    raw_alpha = 0.5 if len(series) > 1 else 1  # the raw curves under the filtered ones
    for k, s in enumerate(series):
        colour = "C%d" % k
        ax[0].plot(s.t, s.cd, color=colour, lw=0.6, alpha=raw_alpha)
        ax[0].plot(s.t, s.cd_f, color=colour, lw=1.4, label="%s (max %.3f filtered)" % (s.label, s.cd_f.max()))
        ax[1].plot(s.t, s.cl, color=colour, lw=0.6, alpha=raw_alpha)
        ax[1].plot(s.t, s.cl_f, color=colour, lw=1.4, label="%s (St %.4f)" % (s.label, s.st))
        ax[2].loglog(s.f[1:], s.psd[1:], color=colour, lw=0.8, label=s.label)
        if np.isfinite(s.period):
            ax[2].axvline(3.5 / s.period, color=colour, ls=":", lw=0.8)
    ax[0].set_ylabel("c_D (thin: raw, thick: %.3g moving average)" % a.window)
    ax[1].set_ylabel("c_L")
    ax[1].set_xlabel("t")
    ax[2].set_xlabel("f (1 / time); dotted: 3.5 f_L, where the floor's band starts")
    ax[2].set_ylabel("c_L PSD")
    ax[2].axvline(a.psd_fmax, color="grey", ls="--", lw=0.8)
    for x in ax:
        x.grid(True, alpha=0.3)
        x.legend(fontsize=8)
    ax[0].set_title("%s: forces over t = %.3g..%.3g (%s force)" % (a.obstacle, series[0].t[0], series[0].t[-1], a.force))
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    if sys.argv[1:] == ["--self-test"]:
        raise SystemExit(self_test())
    ap = argparse.ArgumentParser()
    ap.add_argument("forces", nargs="+", help="forces.csv, or LABEL=forces.csv")
    ap.add_argument("--obstacle", default="cylinder")
    ap.add_argument("--from", dest="t0", type=float, default=4.0)
    ap.add_argument("--to", dest="t1", type=float, default=float("inf"))
    ap.add_argument("--window", type=float, default=0.02)
    ap.add_argument("--length", type=float, default=0.1)
    ap.add_argument("--velocity", type=float, default=1.0)
    ap.add_argument("--force", choices=["shared", "surface", "cv"], default="shared")
    ap.add_argument("--psd-fmax", type=float, default=100.0, help="top of the lift PSD's band (1 / time)")
    ap.add_argument("--plot", metavar="FIGURE.png", help="draw c_D, c_L and the c_L PSD of every file")
    a = ap.parse_args()
    series = []
    for arg in a.forces:
        label, path = arg.split("=", 1) if "=" in arg and not os.path.exists(arg) else (arg, arg)
        if not os.path.isfile(path):
            raise SystemExit("%s: no such file" % path)
        series.append(Series(label, path, a))
    for s in series:
        if len(series) > 1:
            print("== %s" % s.label)
        print("\n".join(s.summary(a)))
    if a.plot:
        plot(series, a, a.plot)
        print("figure: %s" % a.plot)


if __name__ == "__main__":
    main()
