#!/usr/bin/python3
"""Benchmark numbers of mpapic forces.csv files and their figure. The numbers are `mpapic
forces` (compare/force_statistics.hpp, definitions in compare/benchmarks.md "Forces"): St
(from the filtered lift's zero crossings, and the Hann PSD peak compare gates), c_D max / mean,
c_L max raw and after a centred moving average over --window time units, and the lift's noise
floor: the Kaiser (beta 14) PSD of the raw c_L above the third harmonic, 3.5 f_L <= f <=
--psd-fmax, its median, mean, ratio to the shedding peak, octave bands and lag-1
autocorrelation. This script prints them for several files and draws them (--plot).

usage: force_summary.py [LABEL=]RUN/forces.csv ... [--obstacle cylinder] [--from 4] [--to T]
       [--window 0.02] [--length L --velocity U] [--force shared|surface|cv]
       [--psd-fmax 100] [--plot FIGURE.png] [--mpapic BINARY]
       force_summary.py --self-test [--mpapic BINARY]   (the numbers it draws, on synthetic signals)

The mpapic binary: --mpapic, else $MPAPIC, else build/apps/mpapic beside this script's
checkout. --length/--velocity only for files whose '#' head states no U and L.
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
import json
import os
import subprocess
import sys
import tempfile

import numpy as np


def mpapic_binary(a):
    here = os.path.dirname(os.path.abspath(__file__))
    return a.mpapic or os.environ.get("MPAPIC") or os.path.join(here, "..", "build", "apps", "mpapic")


def forces(path, a, *extra):
    """`mpapic forces PATH` under this script's options: its stdout (exit on its error)."""
    cmd = [mpapic_binary(a), "forces", path, "--obstacle", a.obstacle, "--from", repr(float(a.t0)), "--window",
           repr(float(a.window)), "--force", a.force, "--psd-fmax", repr(float(a.psd_fmax))]
    if np.isfinite(a.t1):
        cmd += ["--to", repr(float(a.t1))]
    if a.length is not None:
        cmd += ["--length", repr(a.length)]
    if a.velocity is not None:
        cmd += ["--velocity", repr(a.velocity)]
    r = subprocess.run(cmd + list(extra), capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(r.stderr.strip() or "%s: exit %d" % (" ".join(cmd), r.returncode))
    return r.stdout


class Series:
    """One forces.csv over the window, as `mpapic forces --json --series` gives it: the raw and
    filtered coefficients, the lift PSD and its numbers (`j`)."""

    def __init__(self, label, path, a):
        self.label, self.j = label, json.loads(forces(path, a, "--json", "--series"))
        c = self.j["series"]
        self.t, self.cd, self.cl = np.array(c["time"]), np.array(c["cd"]), np.array(c["cl"])
        self.cd_f, self.cl_f = np.array(c["cd_filtered"]), np.array(c["cl_filtered"])
        self.f, self.psd = np.array(c["psd_frequency"]), np.array(c["psd"])
        f_l = self.j["crossing_frequency"]
        self.period = 1.0 / f_l if f_l else float("nan")
        st = self.j["crossing_strouhal"]
        self.st = st if st is not None else float("nan")


def write_forces(path, t, cd, cl):
    """A forces.csv as the solvers write it: the head's scale line (U = 1, L = 0.1), the header, rows."""
    with open(path, "w") as out:
        out.write("# cylinder: c_D, c_L = 2 F / (rho U^2 A) with U = 1 (the inflow's mean), L = 0.1, A = 0.1, rho = 1\n")
        out.write("time,cylinder_fx,cylinder_fy,cylinder_cd,cylinder_cl\n")
        for row in zip(t, cd, cl):
            out.write("%.17g,0,0,%.17g,%.17g\n" % row)


def self_test(a):
    """The numbers this script draws measure what they claim (mpapic forces on synthetic
    forces.csv files): white noise of variance s^2 sampled every dt (uneven steps, like the APIC
    solver's) has PSD 2 s^2 dt, so the band mean must come out within 10 % of it (the linear
    interpolation from uneven steps smooths it by ~7 % below 50); a clean shedding signal (c_L
    amplitude 1 at f_L = 2.95 with a third harmonic of 0.02, sampled at OpenFOAM's rate) must
    leave the band above 3.5 f_L below 1e-13 (the window's leakage is not what separates the
    solvers); the lag-1 autocorrelation must tell white, period-2, AR(1) and differenced noise."""
    rng = np.random.default_rng(1)
    f_l, dt, sigma = 2.95, 0.0023, 0.01
    base = dict(obstacle="cylinder", t1=float("inf"), window=0.02, force="shared", length=None, velocity=None)
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "forces.csv")

        def numbers(t, cl, **kw):
            write_forces(path, t, 3.2 + 0 * t, cl)
            o = argparse.Namespace(**dict(base, mpapic=a.mpapic, t0=float(t[0]), psd_fmax=100.0))
            vars(o).update(kw)
            return json.loads(forces(path, o, "--json"))

        means = []
        for _ in range(8):  # 8 realisations: the band mean's scatter is then ~3 %
            t = np.cumsum(dt * (1 + 0.1 * rng.uniform(-1, 1, 4000)))
            t = t[(t >= 3) & (t <= 6)]
            j = numbers(t, np.sin(2 * np.pi * f_l * t) + sigma * rng.standard_normal(len(t)), psd_fmax=50.0)
            means.append(j["lift_psd"]["floor"]["mean"])
        ratio = np.mean(means) / (2 * sigma ** 2 * dt)
        t2 = np.arange(3, 6, 2.1e-4)
        j = numbers(t2, np.sin(2 * np.pi * f_l * t2 + 0.3) + 0.02 * np.sin(2 * np.pi * 3 * f_l * t2))
        leak = j["lift_psd"]["floor"]["median"]
        ok = abs(ratio - 1) < 0.1 and leak < 1e-13
        print("white noise: band mean PSD / (2 s^2 dt) = %.3f (want 1 +- 0.1)" % ratio)
        print("clean shedding: band median PSD %.2e (want < 1e-13)" % leak)
        # The lag-1 autocorrelation of the high-passed noise under a shedding signal 100 times its
        # amplitude (with a third harmonic), one time unit at APIC's rate: white noise must give the
        # band's white value, a period-2 mode (+-s every other step) -1, an AR(1) noise with
        # phi = 0.6 its spectrum's value sum S_k cos / sum S_k, S_k = 1 / |1 - phi e^(-i w_k)|^2
        # over the bins mpapic kept, and a differenced white noise -0.5 (each within 0.05).
        t3 = np.arange(3, 4, 0.00227)
        n3 = len(t3)
        shed = np.sin(2 * np.pi * f_l * t3 + 0.3) + 0.03 * np.sin(2 * np.pi * 3 * f_l * t3 + 1.0)
        e = sigma * rng.standard_normal(n3 + 1)
        ar = np.zeros(n3)
        for i in range(1, n3):
            ar[i] = 0.6 * ar[i - 1] + e[i]
        cases = [("white", e[1:], None), ("period-2", sigma * (-1.0) ** np.arange(n3), -1.0),
                 ("AR(1) 0.6", ar, "ar"), ("differenced white", np.diff(e), -0.5)]
        for name, noise, want in cases:
            lag = numbers(t3, shed + noise)["lag1_autocorrelation"]
            if want is None:
                want = lag["white"]
            elif want == "ar":
                kc = int(round(lag["f_cut"] * (t3[-1] - t3[0]) * n3 / (n3 - 1)))
                k = np.arange(n3 // 2 + 1)
                wk = np.where((k == 0) | (2 * k == n3), 1.0, 2.0) * (k >= kc)
                s_ar = 1.0 / np.abs(1 - 0.6 * np.exp(-2j * np.pi * k / n3)) ** 2
                want = np.sum(wk * s_ar * np.cos(2 * np.pi * k / n3)) / np.sum(wk * s_ar)
            good = abs(lag["value"] - want) < 0.05
            ok = ok and good
            print("lag-1 autocorrelation, %s noise: %.3f (want %.3f +- 0.05)%s" % (name, lag["value"], want, "" if good else "  FAILED"))
        # Reading a forces.csv and drawing it: a shedding signal at St 0.295 (D 0.1, U 1 from the
        # head) with c_D = 3.2 + 0.03 sin(2 w t) must read back St within 0.5 % and c_D max 3.23,
        # and two labelled files must make one figure.
        t4 = np.arange(0, 5, 0.002)
        write_forces(path, t4, 3.2 + 0.03 * np.sin(4 * np.pi * f_l * t4), np.sin(2 * np.pi * f_l * t4))
        o = argparse.Namespace(**dict(base, mpapic=a.mpapic, t0=3.0, t1=5.0, psd_fmax=100.0))
        s4 = Series("synthetic", path, o)
        figure = os.path.join(d, "forces.png")
        plot([s4, Series("again", path, o)], o, figure)
        good = abs(s4.st / 0.295 - 1) < 5e-3 and abs(s4.cd.max() - 3.23) < 1e-4 and os.path.getsize(figure) > 10000
        ok = ok and good
        print("forces.csv read back: St %.4f (want 0.295), c_D max %.4f (want 3.23), figure %d bytes%s"
              % (s4.st, s4.cd.max(), os.path.getsize(figure), "" if good else "  FAILED"))
    print("self-test", "passed" if ok else "FAILED")
    return 0 if ok else 1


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
        floor = s.j["lift_psd"]["floor"]
        ax[2].loglog(s.f[1:], s.psd[1:], color=colour, lw=0.8, label=s.label if floor is None else
                     "%s (floor %.2e, %.1e of the peak)" % (s.label, floor["median"], floor["ratio"]))
        if floor is not None:  # the floor: its median over its band
            ax[2].hlines(floor["median"], floor["f_from"], floor["f_to"], color=colour, ls="--", lw=1.2)
        if np.isfinite(s.period):
            ax[2].axvline(3.5 / s.period, color=colour, ls=":", lw=0.8)
    ax[0].set_ylabel("c_D (thin: raw, thick: %.3g moving average)" % a.window)
    ax[1].set_ylabel("c_L")
    ax[1].set_xlabel("t")
    ax[2].set_xlabel("f (1 / time); dotted: 3.5 f_L, where the floor's band starts; dashed: the floor (median)")
    ax[2].set_ylabel("c_L PSD")
    ax[2].axvline(a.psd_fmax, color="grey", ls="--", lw=0.8)
    for x in ax:
        x.grid(True, alpha=0.3)
        x.legend(fontsize=8)
    ax[0].set_title("%s: forces over t = %.3g..%.3g (%s force)" % (a.obstacle, series[0].t[0], series[0].t[-1], a.force))
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("forces", nargs="*", help="forces.csv, or LABEL=forces.csv")
    ap.add_argument("--obstacle", default="cylinder")
    ap.add_argument("--from", dest="t0", type=float, default=4.0)
    ap.add_argument("--to", dest="t1", type=float, default=float("inf"))
    ap.add_argument("--window", type=float, default=0.02)
    ap.add_argument("--length", type=float, help="St's L, only for a file whose head states none")
    ap.add_argument("--velocity", type=float, help="St's U, only for a file whose head states none")
    ap.add_argument("--force", choices=["shared", "surface", "cv"], default="shared")
    ap.add_argument("--psd-fmax", type=float, default=100.0, help="top of the lift PSD's band (1 / time)")
    ap.add_argument("--plot", metavar="FIGURE.png", help="draw c_D, c_L and the c_L PSD of every file")
    ap.add_argument("--mpapic", help="the mpapic binary (default $MPAPIC, else build/apps/mpapic)")
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    if a.self_test:
        raise SystemExit(self_test(a))
    if not a.forces:
        ap.error("give at least one forces.csv")
    files = []
    for arg in a.forces:
        label, path = arg.split("=", 1) if "=" in arg and not os.path.exists(arg) else (arg, arg)
        if not os.path.isfile(path):
            raise SystemExit("%s: no such file" % path)
        files.append((label, path))
    for label, path in files:
        if len(files) > 1:
            print("== %s" % label)
        sys.stdout.write(forces(path, a))
    if a.plot:
        plot([Series(label, path, a) for label, path in files], a, a.plot)
        print("figure: %s" % a.plot)


if __name__ == "__main__":
    main()
