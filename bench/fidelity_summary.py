#!/usr/bin/env python3
"""Tables for bench/fidelity_study.sh: per group folder in OUT, every run's energy change per
phase (run.json, over the initial energy), its kinetic energy and enstrophy change (compare,
per unit mass), and its high-k energy (whole-domain shell spectrum and the bulk window) at
the last frame and averaged over the second half, with OpenFOAM's beside it."""
import csv
import json
import os
import sys

out = sys.argv[1]


def window_high_k(spectra_csv, k_cut):
    """{run: {time: sum_{k >= k_cut} E dk}} of the windowed spectrum."""
    rows = {}
    with open(spectra_csv) as f:
        for r in csv.DictReader(f):
            if r["kind"] != "window" or r["signal"] != "velocity" or r["energy"] == "" or r["time"] == "mean":
                continue
            rows.setdefault(r["run"], {}).setdefault(float(r["time"]), []).append((float(r["k"]), float(r["energy"])))
    res = {}
    for run, by_t in rows.items():
        res[run] = {}
        for t, ke in by_t.items():
            ke.sort()
            dk = ke[1][0] - ke[0][0] if len(ke) > 1 else 1.0
            res[run][t] = sum(e * dk for k, e in ke if k >= k_cut)
    return res


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


def fmt(x, spec=".3g"):
    return "" if x is None else format(x, spec)


csv_rows = []
groups = sorted(d for d in os.listdir(out) if os.path.isfile(os.path.join(out, d, "compare", "metrics.json")))
print("# Fidelity study\n")
print("Energies: `dE_*` from run.json's phase budget over t = 0..end, divided by E(0) (APIC only);")
print("`dKE` the kinetic-energy change per unit mass from compare (both solvers, the same mask),")
print("divided by its start; `hk` high-k energy (k >= k_cut) of the whole-domain shell spectrum,")
print("`hk_bulk` of the bulk window's; `/OF` the ratio to OpenFOAM's. `end` at the last frame,")
print("`mean` over the frames of the second half.\n")
for g in groups:
    m = json.load(open(os.path.join(out, g, "compare", "metrics.json")))
    k_cut = m["settings"]["k_cut"]
    times = m["settings"]["times"]
    half = times[len(times) // 2]
    wk = window_high_k(os.path.join(out, g, "compare", "spectra.csv"), k_cut)
    runs = [m["reference"]] + m["runs"]

    def stats(r):
        fr = r["frames"]
        ke0, ke1 = fr[0]["kinetic_energy"], fr[-1]["kinetic_energy"]
        w = wk.get(r["label"], {})
        return {
            "dKE": (ke1 - ke0) / ke0,
            "enstrophy_end": fr[-1]["enstrophy"],
            "enstrophy_mean": mean([f["enstrophy"] for f in fr if f["time"] >= half]),
            "hk_end": fr[-1]["high_k_energy"],
            "hk_mean": mean([f["high_k_energy"] for f in fr if f["time"] >= half]),
            "hk_bulk_end": w.get(max(w)) if w else None,
            "hk_bulk_mean": mean([v for t, v in w.items() if t >= half]) if w else None,
        }

    ref = stats(m["reference"])
    print(f"## {g} (grid {m['grid']['cells'][0]} x {m['grid']['cells'][1]}, t = {times[0]:g}..{times[-1]:g})\n")
    print("| run | steps | dE_transfer | dE_viscosity | dE_projection | dE_total | dKE | dKE/OF | enstrophy end | /OF | hk end | hk mean /OF | hk_bulk end | hk_bulk mean /OF |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        s = stats(r)
        steps = phase = None
        rj = os.path.join(r["path"], "run.json")
        if r["solver"] == "apic" and os.path.isfile(rj):
            j = json.load(open(rj))
            e0 = j["frames"][0]["total_energy"]
            last = j["frames"][-1]
            steps = j["steps"]
            phase = {k: v / e0 for k, v in last["measured_change"].items()}
            phase["total"] = (last["total_energy"] - e0) / e0
        ratio = lambda a, b: a / b if a is not None and b else None
        row = {
            "group": g, "run": r["label"], "steps": steps,
            "dE_transfer": phase and phase.get("transfer"), "dE_viscosity": phase and phase.get("viscosity"),
            "dE_projection": phase and phase.get("projection"), "dE_total": phase and phase.get("total"),
            **s,
            "dKE_over_of": ratio(s["dKE"], ref["dKE"]), "enstrophy_end_over_of": ratio(s["enstrophy_end"], ref["enstrophy_end"]),
            "hk_mean_over_of": ratio(s["hk_mean"], ref["hk_mean"]), "hk_bulk_mean_over_of": ratio(s["hk_bulk_mean"], ref["hk_bulk_mean"]),
        }
        csv_rows.append(row)
        print(f"| {r['label']} | {fmt(steps, 'd') if steps else ''} | {fmt(row['dE_transfer'], '.4f')} | {fmt(row['dE_viscosity'], '.4f')} "
              f"| {fmt(row['dE_projection'], '.4f')} | {fmt(row['dE_total'], '.4f')} | {fmt(s['dKE'], '.4f')} | {fmt(row['dKE_over_of'], '.2f')} "
              f"| {fmt(s['enstrophy_end'], '.4g')} | {fmt(row['enstrophy_end_over_of'], '.3f')} | {fmt(s['hk_end'])} | {fmt(row['hk_mean_over_of'], '.2f')} "
              f"| {fmt(s['hk_bulk_end'])} | {fmt(row['hk_bulk_mean_over_of'], '.2f')} |")
    print()

if csv_rows:
    with open(os.path.join(out, "study.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(csv_rows[0].keys()))
        w.writeheader()
        w.writerows(csv_rows)
