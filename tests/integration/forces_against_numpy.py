#!/usr/bin/python3
"""`mpapic forces --json` against an independent numpy computation of the same definitions
(compare/benchmarks.md; this is the arithmetic scripts/force_summary.py had before C++ owned
it): every number must agree to 1e-10 relative, on synthetic forces.csv files (uneven steps,
noise; the shared and the cv columns) and on a real short APIC run of channel_2d_ci.

usage: forces_against_numpy.py MPAPIC PROJECT_DIR SCRATCH
"""
import json
import os
import subprocess
import sys

import numpy as np

KAISER_BETA = 14.0
RTOL = 1e-10


def moving_average(t, y, window):
    out = np.empty_like(y)
    j0 = j1 = 0
    s = 0.0
    for i in range(len(t)):
        while j1 < len(t) and t[j1] <= t[i] + window / 2:
            s += y[j1]
            j1 += 1
        while t[j0] < t[i] - window / 2:
            s -= y[j0]
            j0 += 1
        out[i] = s / (j1 - j0)
    return out


def lift_psd(t, y):
    n = len(t)
    tu = np.linspace(t[0], t[-1], n)
    dt = tu[1] - tu[0]
    yu = np.interp(tu, t, y)
    yu = yu - np.polyval(np.polyfit(tu - tu[0], yu, 1), tu - tu[0])
    w = np.kaiser(n, KAISER_BETA)
    psd = 2.0 * dt * np.abs(np.fft.rfft(yu * w)) ** 2 / np.sum(w * w)
    psd[0] /= 2.0
    if n % 2 == 0:
        psd[-1] /= 2.0
    return np.fft.rfftfreq(n, dt), psd, dt


def lag1(y, k_cut):
    n = len(y)
    i = np.arange(n)
    yd = y - np.polyval(np.polyfit(i, y, 1), i)
    p = np.abs(np.fft.rfft(yd * np.kaiser(n, KAISER_BETA))) ** 2
    k = np.arange(len(p))
    wt = np.where((k == 0) | (2 * k == n), 1.0, 2.0) * (k >= k_cut)
    c = np.cos(2 * np.pi * k / n)
    return np.sum(wt * p * c) / np.sum(wt * p), np.sum(wt * c) / np.sum(wt)


def expected(path, obstacle, suffix, t0, t1, window, fmax, length, velocity):
    rows = [l.strip().split(",") for l in open(path) if not l.startswith("#")]
    head, rows = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
    t = rows[:, 0]
    cd, cl = rows[:, head.index(obstacle + "_cd" + suffix)], rows[:, head.index(obstacle + "_cl" + suffix)]
    cd_f, cl_f = moving_average(t, cd, window), moving_average(t, cl, window)
    m = (t >= t0) & (t <= t1)
    t, cd, cl, cd_f, cl_f = t[m], cd[m], cl[m], cd_f[m], cl_f[m]
    e = {"samples": len(t), "from": t[0], "to": t[-1], "cd_mean": cd.mean(), "cd_max": cd.max(), "cd_std": cd.std(),
         "cl_max": cl.max(), "cl_min": cl.min(), "cl_amplitude": 0.5 * (cl.max() - cl.min()),
         "cd_max_filtered": cd_f.max(), "cd_std_filtered": cd_f.std(), "cl_max_filtered": cl_f.max(),
         "cl_min_filtered": cl_f.min(), "cl_amplitude_filtered": 0.5 * (cl_f.max() - cl_f.min())}
    s = cl_f - cl_f.mean()
    up = [t[i] + (t[i + 1] - t[i]) * (-s[i]) / (s[i + 1] - s[i]) for i in range(len(s) - 1) if s[i] < 0 <= s[i + 1]]
    e["crossing_periods"] = max(len(up) - 1, 0)
    period = np.diff(up).mean()
    e["crossing_frequency"] = 1 / period
    e["crossing_strouhal"] = length / (velocity * period)
    f, psd, dt = lift_psd(t, cl)
    e["lift_psd.dt"], e["lift_psd.df"], e["lift_psd.nyquist"] = dt, f[1] - f[0], f[-1]
    lo, top = 3.5 / period, min(fmax, f[-1])
    band = (f >= lo) & (f <= top)
    fl = {"f_from": lo, "f_to": top, "bins": band.sum(), "median": np.median(psd[band]), "mean": psd[band].mean(),
          "variance": psd[band].sum() * (f[1] - f[0]), "peak": psd[1:].max()}
    fl["ratio"] = fl["median"] / fl["peak"]
    e.update({"lift_psd.floor." + k: v for k, v in fl.items()})
    a, octaves = lo, []
    while a < top:
        b = min(2 * a, top)
        mm = (f >= a) & (f < b) if b < top else (f >= a) & (f <= b)
        if mm.any():
            octaves.append((a, b, np.median(psd[mm])))
        a = b
    for i, (a, b, med) in enumerate(octaves):
        e["lift_psd.octaves.%d.f_from" % i], e["lift_psd.octaves.%d.f_to" % i], e["lift_psd.octaves.%d.median" % i] = a, b, med
    half = f >= f[-1] / 2
    e["lift_psd.top_half_median"], e["lift_psd.top_half_bins"] = np.median(psd[half]), half.sum()
    n = len(t)
    kc = int(np.ceil((3.5 / period + 5.0 / (t[-1] - t[0])) * (t[-1] - t[0]) * n / (n - 1)))
    r1, white = lag1(cl, kc)
    e["lag1_autocorrelation.value"], e["lag1_autocorrelation.white"] = r1, white
    e["lag1_autocorrelation.f_cut"] = kc / (t[-1] - t[0]) * (n - 1) / n
    return e, len(octaves)


def lookup(j, key):
    for part in key.split("."):
        j = j[int(part)] if isinstance(j, list) else j[part]
    return j


def check(name, mpapic, path, args, want, n_octaves):
    got = json.loads(subprocess.run([mpapic, "forces", path, "--json"] + args, check=True, capture_output=True, text=True).stdout)
    bad = 0
    if len(got["lift_psd"]["octaves"]) != n_octaves:
        print("%s: %d octave bands, numpy %d" % (name, len(got["lift_psd"]["octaves"]), n_octaves))
        bad += 1
    worst = 0.0
    for k, v in want.items():
        g = lookup(got, k)
        rel = abs(g - v) / max(abs(g), abs(v), 1e-300)
        worst = max(worst, rel)
        if not rel <= RTOL:
            print("%s: %s = %.17g, numpy %.17g (relative %.2e)" % (name, k, g, v, rel))
            bad += 1
    print("%s: %d numbers, worst relative difference %.2e (tolerance %g)%s" % (name, len(want), worst, RTOL, "" if not bad else "  FAILED"))
    return bad


def synthetic(path, seed, with_cv):
    """Shedding at f = 2.95 (St 0.295 with L = 0.1, U = 1) with a third harmonic and white noise,
    on uneven steps like the APIC solver's; the head states U and L as forces_csv_head does."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(0.0023 * (1 + 0.1 * rng.uniform(-1, 1, 2600)))
    with open(path, "w") as out:
        out.write("# cylinder: c_D, c_L = 2 F / (rho U^2 A) with U = 1 (the inflow's mean), L = 0.1, A = 0.1, rho = 1\n")
        out.write("time,cylinder_fx,cylinder_fy,cylinder_cd,cylinder_cl" + (",cylinder_cd_cv,cylinder_cl_cv" if with_cv else "") + "\n")
        for x in t:
            cd = 3.2 + 0.03 * np.sin(4 * np.pi * 2.95 * x) + 0.01 * rng.standard_normal()
            cl = np.sin(2 * np.pi * 2.95 * x) + 0.02 * np.sin(6 * np.pi * 2.95 * x) + 0.01 * rng.standard_normal()
            row = [x, 0, 0, cd, cl] + ([cd + 0.003 * rng.standard_normal(), cl + 0.003 * rng.standard_normal()] if with_cv else [])
            out.write(",".join("%.17g" % v for v in row) + "\n")


def main():
    mpapic, project, scratch = sys.argv[1:4]
    os.makedirs(scratch, exist_ok=True)
    bad = 0
    a = os.path.join(scratch, "synthetic_a.csv")
    synthetic(a, 1, False)
    want, no = expected(a, "cylinder", "", 3.0, 5.5, 0.02, 100.0, 0.1, 1.0)
    bad += check("synthetic, shared", mpapic, a, ["--from", "3", "--to", "5.5"], want, no)
    b = os.path.join(scratch, "synthetic_b.csv")
    synthetic(b, 2, True)
    want, no = expected(b, "cylinder", "_cv", 2.5, 6.0, 0.03, 60.0, 0.1, 1.0)
    bad += check("synthetic, cv, window 0.03, psd-fmax 60", mpapic, b,
                 ["--from", "2.5", "--to", "6", "--force", "cv", "--window", "0.03", "--psd-fmax", "60"], want, no)
    # A real run: channel_2d_ci's APIC solver to t = 4.5 (~10 s CPU), the shedding from t ~ 2.5.
    run = os.path.join(scratch, "channel_2d_ci")
    subprocess.run([mpapic, "run", os.path.join(project, "tests/integration/pair_ci/channel_2d_ci.toml"), "--out", run, "--quiet",
                    "--set", "time.end=4.5", "--set", "time.output_interval=1.5"], check=True)
    real = os.path.join(run, "forces.csv")
    for force, suffix in (("shared", ""), ("cv", "_cv")):
        want, no = expected(real, "cylinder", suffix, 2.5, 4.5, 0.02, 100.0, 0.1, 1.0)
        bad += check("channel_2d_ci to t = 4.5, %s force" % force, mpapic, real, ["--from", "2.5", "--force", force], want, no)
    # Bad input: exit 2, the message naming the file and what is wrong.
    for args, says in ((["--obstacle", "disc"], "no column disc_cd (obstacles: cylinder)"),
                       (["--force", "cv"], "no column cylinder_cd_cv"),
                       (["--from", "5", "--to", "4"], "--from (5) must be below --to (4)"),
                       (["--from", "5.99", "--to", "6"], "column time: 0 samples in t = 5.99..6"),
                       (["--velocity", "2"], "its head states U = 1, L = 0.1 for cylinder")):
        r = subprocess.run([mpapic, "forces", a] + args, capture_output=True, text=True)
        good = r.returncode == 2 and ("error: %s: %s" % (a, says)) in r.stderr
        bad += not good
        print("forces %s: exit %d, %s%s" % (" ".join(args), r.returncode, r.stderr.strip(), "" if good else "  FAILED (want exit 2 and: %s)" % says))
    print("forces against numpy:", "passed" if not bad else "FAILED")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
