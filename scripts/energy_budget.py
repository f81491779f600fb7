#!/usr/bin/python3
"""Energy budget of mpapic runs from run.json (data_formats/run_json.md): per frame the
kinetic and microrotation energy, the exchange's predicted injection and dissipation, and
the measured change of each phase, all summed from t = 0.

usage: energy_budget.py RUN [RUN ...] [--every 10]
"""
import argparse
import json
import os


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--every", type=int, default=10)
    a = ap.parse_args()
    for run in a.runs:
        r = json.load(open(os.path.join(run, "run.json")))
        print("%s (%s): %s" % (run, r["case"], " ".join(r["overrides"]) or "no overrides"))
        print("%6s %9s %9s %9s %9s %9s | %9s %9s %9s %9s" % ("t", "E_kin", "E_rot", "inject", "dissip", "pred.exch",
                                                         "exchange", "viscous", "project", "transfer"))
        for f in r["frames"][:: a.every]:
            c = f["measured_change"]
            print("%6.2f %9.5f %9.6f %9.5f %9.5f %9.5f | %9.5f %9.5f %9.5f %9.5f" % (
                f["time"], f["kinetic_energy"], f["microrotation_energy"], f["injection"], f["dissipation"],
                f["predicted_exchange_change"], c["exchange"], c["viscosity"], c["projection"], c["transfer"]))


if __name__ == "__main__":
    main()
