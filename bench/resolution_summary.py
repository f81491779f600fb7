#!/usr/bin/python3
"""Resolution study of a pair (issue "fidelity"): for each pair folder (one grid each, from
coarse to fine), APIC nu_t = 0 against OpenFOAM on the same grid, from the metrics.json of
each grid's compare folder:

- energy lost over the run (whole-domain kinetic energy per unit mass, first to last
  comparison frame, both solvers on the common mask) and APIC's / OpenFOAM's;
- bulk enstrophy (time mean from [compare] average_from, +- its standard error) and the
  ratio (compare's ADDED vs_reference, delta-method error);
- bulk high-k energy ratio (compare's ADDED vs_reference: the tapered-mask spectrum);
- the gaps d_E = APIC's loss - OpenFOAM's and d_Z = bulk enstrophy ratio - 1, and the observed
  order p = log2(|d(h)| / |d(h/2)|) between neighbouring grids (the grids must double);
- with an apic_nut<V> run (V > 0) beside apic_nut0: the model's effect at that grid,
  KE_end(nu_t) - KE_end(0) and the bulk enstrophy ratio vs nu_t = 0, against the gaps.

usage: bench/resolution_summary.py COMPARE_DIR ... (coarse to fine; e.g. RUN_128/compare RUN_256/compare ...)
"""
import argparse
import json
import math
import os


def load(cmp_dir):
    m = json.load(open(os.path.join(cmp_dir, "metrics.json")))
    runs = {r["label"]: r for r in [m["reference"]] + m["runs"]}
    return m, runs


def ke(run, i):
    return run["frames"][i]["whole"]["kinetic_energy"]


def row(cmp_dir):
    m, runs = load(cmp_dir)
    of, ap = runs[m["reference"]["label"]], runs["apic_nut0"]
    lost_of, lost_ap = ke(of, 0) - ke(of, -1), ke(ap, 0) - ke(ap, -1)
    z_of = of["summary"]["bulk"]["enstrophy"]
    z_ap = ap["summary"]["bulk"]["enstrophy"]
    add = ap["added_turbulence"]["vs_reference"]
    r = {
        "compare": cmp_dir, "cells": m["grid"]["cells"][:2], "h": m["grid"]["spacing"],
        "t": (m["settings"]["times"][0], m["settings"]["times"][-1]),
        "avg_from": m["settings"]["average_from"], "wall_band": m["settings"]["wall_band"],
        "mask_taper": m["settings"]["mask_taper"], "k_cut": m["settings"]["k_cut"],
        "ke0_of": ke(of, 0), "ke0_ap": ke(ap, 0), "lost_of": lost_of, "lost_ap": lost_ap,
        "z_of": z_of, "z_ap": z_ap, "z_ratio": add["enstrophy"],
        "hk_of": of["summary"]["bulk"]["high_k_energy"], "hk_ap": ap["summary"]["bulk"]["high_k_energy"],
        "hk_ratio": add["high_k_energy"],
        "steps_ap": ap["record"].get("steps"), "steps_of": of["record"].get("steps"),
    }
    r["d_E"] = lost_ap - lost_of
    r["d_Z"] = r["z_ratio"]["ratio"] - 1.0
    r["effects"] = []
    for label, run in runs.items():
        nut = (run.get("parameters") or {}).get("nu_t")
        if run["solver"] == "apic" and label != "apic_nut0" and nut:
            vs0 = run["added_turbulence"]["vs_nut0"] or {}
            r["effects"].append((label, ke(run, -1) - ke(ap, -1), (vs0.get("enstrophy") or {}).get("ratio")))
    return r


def order(a, b):
    return math.log2(abs(a) / abs(b)) if a and b else float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("compares", nargs="+")
    a = ap.parse_args()
    rows = [row(c) for c in a.compares]
    print("| grid | h | t | wall band, taper (cells) | k_cut | energy lost OpenFOAM | APIC nu_t=0 | APIC/OF | d_E | "
          "bulk enstrophy OpenFOAM | APIC | APIC/OF | bulk high-k OpenFOAM | APIC | APIC/OF |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        zr, hr = r["z_ratio"], r["hk_ratio"]
        print("| %d x %d | %.5g | %g..%g (mean from %g) | %d, %g | %.4g | %.4f | %.4f | %.3f | %+.4f | %.3f +- %.3f | %.3f +- %.3f "
              "| %.3f +- %.3f | %.3e | %.3e | %.2f +- %.2f |"
              % (r["cells"][0], r["cells"][1], r["h"], r["t"][0], r["t"][1], r["avg_from"], r["wall_band"], r["mask_taper"],
                 r["k_cut"], r["lost_of"], r["lost_ap"], r["lost_ap"] / r["lost_of"], r["d_E"],
                 r["z_of"]["mean"], r["z_of"]["standard_error"] or 0, r["z_ap"]["mean"], r["z_ap"]["standard_error"] or 0,
                 zr["ratio"], zr["standard_error"] or 0, r["hk_of"]["mean"], r["hk_ap"]["mean"],
                 hr["ratio"], hr["standard_error"] or 0))
    print()
    for r0, r1 in zip(rows, rows[1:]):
        q = r0["h"] / r1["h"]
        if abs(q - 2) > 1e-9:
            print("grids %s -> %s do not double (h ratio %.4g): no order" % (r0["cells"], r1["cells"], q))
            continue
        print("observed order %d x %d -> %d x %d:  d_E %+.4f -> %+.4f  p = %.2f   d_Z %+.4f -> %+.4f  p = %.2f"
              % (*r0["cells"], *r1["cells"], r0["d_E"], r1["d_E"], order(r0["d_E"], r1["d_E"]),
                 r0["d_Z"], r1["d_Z"], order(r0["d_Z"], r1["d_Z"])))
    for r in rows:
        for label, de, zr in r["effects"]:
            print("%d x %d: %s adds %+.4f to KE(end) (gap to OpenFOAM %+.4f), bulk enstrophy x %s vs nu_t = 0 (gap %+.3f)"
                  % (*r["cells"], label, de, -r["d_E"], "%.3f" % zr if zr else "?", r["d_Z"]))


if __name__ == "__main__":
    main()
