#!/usr/bin/env python3
"""Writes a synthetic RUN/ directory as mpapic pair leaves it: RUN/compare/ following
data_formats/metrics.md (metrics.json, series.csv, spectra.csv, pdf.csv, images/*.png),
RUN/pair.json and RUN/logs/, with one failed APIC run (apic_nut0.02, blow-up).
The numbers are made up but shaped like the physics (k^-3 spectra, decaying energy,
more small-scale energy for larger nu_t), so the report can be developed and tested
before real runs exist.  Usage: make_synthetic_run.py RUN"""
import csv
import json
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

run = sys.argv[1]
comp = os.path.join(run, "compare")
os.makedirs(os.path.join(comp, "images"), exist_ok=True)
os.makedirs(os.path.join(run, "logs"), exist_ok=True)

labels = ["openfoam", "apic_nut0", "apic_nut0.01"]
nu_t = {"openfoam": None, "apic_nut0": 0.0, "apic_nut0.01": 0.01}
times = [round(2.0 + 0.1 * i, 10) for i in range(21)]
h = 1.0 / 128
k_nyq = math.pi / h
k_cut = 0.25 * k_nyq
dk = 2 * math.pi / 2.0
ks = [n * dk for n in range(0, 129)]


def excess(label):
    return 1.0 if label == "openfoam" else 1.0 + 150 * (nu_t[label] or 0) + 0.1


def spectrum(label, t):
    e = []
    for k in ks:
        if k == 0:
            e.append(0.0)
            continue
        base = 0.2 * (k / dk) ** -3 * math.exp(-0.05 * (t - 2))
        e.append(base * (1 + (excess(label) - 1) * min(1.0, (k / k_cut) ** 2)))
    return e


def frame(label, t):
    e = spectrum(label, t)
    ke = sum(e) * dk
    ens = 60 * excess(label) ** 0.5 * math.exp(-0.1 * (t - 2))
    f = {"time": t, "kinetic_energy": ke, "enstrophy": ens, "vorticity_rms": math.sqrt(2 * ens),
         "vorticity_mean": -1.0, "vorticity_skewness": -0.4, "vorticity_flatness": 4.1,
         "microrotation_energy": None if label == "openfoam" else 1e-4 * (nu_t[label] or 0) * 100,
         "vortex_count": round(6 * excess(label)),
         "high_k_energy": sum(v for k, v in zip(ks, e) if k >= k_cut) * dk}
    for key in ["error_velocity_l2", "error_velocity_max", "error_vorticity_l2", "error_vorticity_max",
                "error_velocity_l2_rel", "error_vorticity_l2_rel"]:
        f[key] = None if label == "openfoam" else 0.05 * excess(label) * (t - 1.5)
    return f


def summary(frames):
    s = {}
    for key in frames[0]:
        if key == "time":
            continue
        vals = [f[key] for f in frames if f[key] is not None]
        s[key] = sum(vals) / len(vals) if vals else None
    s.update({"from": times[0], "to": times[-1], "frames_averaged": len(frames)})
    return s


def budget(label):
    nt = nu_t[label]
    per = []
    ke0 = 0.25
    inj_total = exch_total = 0.0
    for i, t in enumerate([0.1 * j for j in range(1, 41)]):
        inj = 3e-4 * nt * 100 * (1 + 0.05 * i)
        inj_total += inj
        exch_total += 0.1 * inj
        # Running totals from the first output, as metrics.md's BUDGET defines per_output.
        per.append({"time": round(t, 10), "kinetic_energy": ke0 + exch_total - 2.5e-4 * (i + 1),
                    "microrotation_energy": 1e-5 * nt * 100, "injected_predicted": inj_total,
                    "dissipated_predicted": 0.9 * inj_total, "exchange_change_predicted": 0.1 * inj_total,
                    "phase_change": {"advection": -1e-5 * (i + 1), "exchange": exch_total,
                                     "viscosity": -2.5e-4 * (i + 1), "projection": -2e-6 * (i + 1)}})
    return {"source": "run.json", "outputs": len(per), "kinetic_energy_start": ke0,
            "kinetic_energy_end": per[-1]["kinetic_energy"], "microrotation_energy_end": per[-1]["microrotation_energy"],
            "injected_predicted": inj_total, "dissipated_predicted": 0.9 * inj_total,
            "exchange_change_predicted": 0.1 * inj_total, "exchange_change_measured": exch_total,
            "total_change_measured": per[-1]["kinetic_energy"] + per[-1]["microrotation_energy"] - ke0,
            "per_output": per}


runs = {}
for lab in labels:
    frames = [frame(lab, t) for t in times]
    params = ({"nu": 2.5e-4, "solver": "pimpleFoam", "mesh": "matched"} if lab == "openfoam" else
              {"nu": 2.5e-4, "model": "graphics", "nu_t": nu_t[lab], "theta": 2.0, "gamma": 0.0,
               "scheme": "semi-implicit", "exchange_on": "grid", "overrides": [f"micropolar.nu_t={nu_t[lab]}"]})
    runs[lab] = {"label": lab, "role": "reference" if lab == "openfoam" else "test",
                 "solver": "openfoam" if lab == "openfoam" else "apic", "path": os.path.abspath(os.path.join(run, lab)),
                 "frames_read": 41, "parameters": params, "frames": frames, "summary": summary(frames),
                 "added_turbulence": None, "energy_budget": None if lab == "openfoam" else budget(lab),
                 "benchmark": {"obstacle": "disc", "from": 2.0, "to": 4.0, "samples": 400, "cd_mean": 1.1 * excess(lab),
                               "cd_max": 1.3, "cl_max": 0.4, "cl_min": -0.4, "cl_amplitude": 0.4,
                               "lift_frequency": 1.5, "strouhal": 0.3 if lab == "openfoam" else 0.31},
                 "probes": {"downstream_uy": {"peak_frequency": 1.49, "strouhal": 0.298}}}
ref = runs["openfoam"]
for lab in labels[1:]:
    r = runs[lab]
    r["added_turbulence"] = {k: r["summary"][k] / ref["summary"][k] for k in ["high_k_energy", "enstrophy", "vortex_count"]}

# Images: a synthetic shear layer rolled into vortices, sharper with nu_t.
nx, ny = 256, 128
x, y = np.meshgrid((np.arange(nx) + 0.5) * h, (np.arange(ny) + 0.5) * h)
disc = (x - 1.0) ** 2 + (y - 0.5) ** 2 < 0.1 ** 2
images = []
for t in [times[0], times[-1]]:
    fields = []
    for lab in labels:
        s = 1 + 3 * (nu_t[lab] or 0) * 100 * 0.1
        w = -30 * np.exp(-((y - 0.5 - 0.05 * np.sin(4 * np.pi * x + t)) / (0.03 * s)) ** 2) / s
        w += 5 * (nu_t[lab] or 0) * 100 * np.sin(40 * x) * np.sin(40 * y) * np.exp(-((y - 0.5) / 0.1) ** 2)
        fields.append(np.ma.masked_where(disc, w))
    m = float(max(np.abs(f).max() for f in fields))
    fig, axs = plt.subplots(1, len(labels), figsize=(4 * len(labels), 2.4))
    for ax, f, lab in zip(axs, fields, labels):
        ax.imshow(f, origin="lower", cmap="RdBu_r", vmin=-m, vmax=m, extent=[0, 2, 0, 1])
        ax.set_title(lab)
        ax.axis("off")
    name = f"images/vorticity_t{t:.4f}.png"
    fig.savefig(os.path.join(comp, name), dpi=80)
    plt.close(fig)
    images.append({"file": name, "kind": "vorticity_side_by_side", "time": t, "runs": labels, "range": [-m, m]})
    for lab, f in zip(labels[1:], fields[1:]):
        d = f - fields[0]
        dm = float(np.abs(d).max())
        fig, ax = plt.subplots(figsize=(4, 2.2))
        ax.imshow(d, origin="lower", cmap="RdBu_r", vmin=-dm, vmax=dm, extent=[0, 2, 0, 1])
        ax.axis("off")
        name = f"images/difference_{lab}_t{t:.4f}.png"
        fig.savefig(os.path.join(comp, name), dpi=80)
        plt.close(fig)
        images.append({"file": name, "kind": "difference", "time": t, "runs": [lab], "range": [-dm, dm]})

flat = {}
for lab, r in runs.items():
    for k, v in r["summary"].items():
        if k in ("from", "to", "frames_averaged") or v is None:
            continue
        flat[f"{lab}.{k}"] = v
    flat[f"{lab}.final_kinetic_energy"] = r["frames"][-1]["kinetic_energy"]
    flat[f"{lab}.final_enstrophy"] = r["frames"][-1]["enstrophy"]
    if r["added_turbulence"]:
        for k, v in r["added_turbulence"].items():
            flat[f"{lab}.ratio_{k}"] = v
    for k in ["cd_mean", "cd_max", "cl_max", "cl_amplitude", "strouhal"]:
        flat[f"{lab}.{k}"] = r["benchmark"][k]
    if r["energy_budget"]:
        b = r["energy_budget"]
        flat[f"{lab}.energy_injected_predicted"] = b["injected_predicted"]
        flat[f"{lab}.energy_exchange_change_measured"] = b["exchange_change_measured"]
        flat[f"{lab}.energy_total_change_measured"] = b["total_change_measured"]

metrics = {
    "schema": "mpapic.metrics", "schema_version": 1,
    "case": {"name": "vortex_sheet_2d", "file": "/synthetic/cases/vortex_sheet_2d.toml", "dim": 2},
    "provenance": {"version": "0.1.0", "git_revision": "synthetic", "time": "2026-12-13T01:45:00Z",
                   "host": "synthetic", "command": "make_synthetic_run.py"},
    "grid": {"dim": 2, "cells": [nx, ny, 1], "origin": [h / 2, h / 2, 0], "spacing": h, "size": [2.0, 1.0, 0.0],
             "periodic": [True, False, False], "points": nx * ny, "fluid_points": int(nx * ny - disc.sum())},
    "settings": {"high_k_fraction": 0.25, "k_nyquist": k_nyq, "k_cut": k_cut, "shell_width": dk,
                 "average_from": 2.0, "window": None, "pdf_range": [-40, 40], "pdf_bins": 81,
                 "vortex_min_area": 4, "times": times},
    "reference": ref, "runs": [runs[l] for l in labels[1:]],
    "benchmark_checks": [{"quantity": "strouhal", "run": lab, "value": runs[lab]["benchmark"]["strouhal"],
                          "low": 0.295, "high": 0.305, "pass": 0.295 <= runs[lab]["benchmark"]["strouhal"] <= 0.305}
                         for lab in labels],
    "images": images, "metrics": flat,
}
with open(os.path.join(comp, "metrics.json"), "w") as f:
    json.dump(metrics, f, indent=2)

cols = ["run", "time"] + [k for k in runs["openfoam"]["frames"][0] if k != "time"]
with open(os.path.join(comp, "series.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(cols)
    for lab in labels:
        for fr in runs[lab]["frames"]:
            w.writerow([lab, repr(fr["time"])] + ["" if fr[c] is None else repr(fr[c]) for c in cols[2:]])
with open(os.path.join(comp, "spectra.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["run", "kind", "signal", "time", "k", "energy"])
    for lab in labels:
        for t in times:
            for k, e in zip(ks, spectrum(lab, t)):
                w.writerow([lab, "shell", "velocity", repr(t), repr(k), repr(e)])
        mean = np.mean([spectrum(lab, t) for t in times], axis=0)
        for k, e in zip(ks, mean):
            w.writerow([lab, "shell", "velocity", "mean", repr(k), repr(float(e))])
        for k, e in zip(ks, mean):
            w.writerow([lab, "x", "velocity", "mean", repr(k), repr(float(e) * 0.7)])
        for fq in np.linspace(0, 10, 101):
            w.writerow([lab, "temporal", "downstream_uy", "mean", repr(float(fq)), repr(float(np.exp(-((fq - 1.5) / 0.2) ** 2) + 1e-4))])
bins = np.linspace(-40, 40, 82)
centers = 0.5 * (bins[1:] + bins[:-1])
with open(os.path.join(comp, "pdf.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["run", "time", "bin_center", "density"])
    for lab in labels:
        s = 6 * excess(lab) ** 0.5
        d = np.exp(-np.abs(centers) / s)
        d /= d.sum() * (bins[1] - bins[0])
        for c, v in zip(centers, d):
            w.writerow([lab, "mean", repr(float(c)), repr(float(v))])

failed_log = os.path.join(run, "logs", "apic_nut0.02.log")
with open(failed_log, "w") as f:
    f.write("t = 1.20 step 300 dt 2.1e-3 CFL 0.98\nt = 1.21 step 301 CFL 7.3\nerror: blow-up: CFL 7.3 > 5 at t = 1.21\n")
pair = {"case": "/synthetic/cases/vortex_sheet_2d.toml", "case_name": "vortex_sheet_2d",
        "overrides": [], "command": "mpapic pair cases/vortex_sheet_2d.toml --out RUN --nu-t 0,0.01,0.02",
        "started": "2026-12-13T01:30:00Z", "finished": "2026-12-13T01:40:00Z", "elapsed_seconds": 600.0,
        "runs": [{"label": "apic_nut" + v, "nu_t": v, "theta": 2.0, "overrides": ["micropolar.nu_t=" + v]} for v in ["0", "0.01", "0.02"]],
        "steps": [{"name": "openfoam", "kind": "foam", "status": "reused", "key": "0123456789abcdef"},
                  {"name": "apic_nut0", "kind": "apic", "status": "ok", "seconds": 100.0, "exit_code": 0, "log": "logs/apic_nut0.log"},
                  {"name": "apic_nut0.01", "kind": "apic", "status": "ok", "seconds": 110.0, "exit_code": 0, "log": "logs/apic_nut0.01.log"},
                  {"name": "apic_nut0.02", "kind": "apic", "status": "failed", "seconds": 30.0, "exit_code": 3,
                   "failure": "exit 3 (blow-up)", "log": "logs/apic_nut0.02.log"},
                  {"name": "compare", "kind": "compare", "status": "ok", "seconds": 20.0, "exit_code": 0, "log": "logs/compare.log"}],
        "failed": ["apic_nut0.02"]}
with open(os.path.join(run, "pair.json"), "w") as f:
    json.dump(pair, f, indent=2)
print(f"synthetic run written to {run}")
