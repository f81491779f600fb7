#!/usr/bin/env python3
"""What the stored references claim, checked against what they gate (tests/reference/*.json):
- every gate of a ratio against the nu_t = 0 run (*_vs_nut0) excludes 1, so a run in which
  nu_t adds nothing fails it;
- a row gating a benchmark quantity of the shipped case (cases/NAME.toml's [benchmark] for
  NAME_ci.json and NAME_shipped_ci*.json) whose value lies outside the published band says so: its note begins
  "Outside the published band" (and no row inside the band carries that warning);
- a row gating an error against the Re 1600 DNS larger than 1 % (far beyond the DNS's own
  resolution) begins "Outside the DNS's agreement".
Exit 1 naming each row that breaks one; 2 when a file cannot be read.
Usage: reference_gates.py SOURCE_DIR [REFERENCE_DIR]"""
import glob
import json
import os
import sys
import tomllib

OUTSIDE_BAND = "Outside the published band"
OUTSIDE_DNS = "Outside the DNS's agreement"
DNS_AGREEMENT = 0.01


def admits_one(e):
    kind = e["tolerance"]
    if kind == "interval":
        return e["min"] <= 1 <= e["max"]
    v = e.get("value")
    if v is None:
        return True
    amount = e["amount"] if kind == "absolute" else e["amount"] * abs(v)
    return abs(1 - v) <= amount


def problems(src, ref_dir):
    out = []
    for path in sorted(glob.glob(os.path.join(ref_dir, "*.json"))):
        name = os.path.basename(path)[:-len(".json")]
        rows = json.load(open(path))["metrics"]
        # NAME_ci, NAME_shipped_ci and NAME_shipped_ci_VARIANT gate cases/NAME.toml.
        case = os.path.join(src, "cases", name.split("_ci")[0].removesuffix("_shipped") + ".toml")
        bands = tomllib.load(open(case, "rb")).get("benchmark", {}) if os.path.exists(case) else {}
        for key, e in rows.items():
            note, v = e.get("note", ""), e.get("value")
            quantity = key.rsplit(".", 1)[-1]
            if quantity.endswith("_vs_nut0") and admits_one(e):
                out.append(f"{name}: {key}: the gate admits 1 (a run in which nu_t adds nothing passes)")
            if quantity in bands and v is not None:
                lo, hi = bands[quantity]
                outside = not lo <= v <= hi
                if outside and not note.startswith(OUTSIDE_BAND):
                    out.append(f"{name}: {key}: {v:.6g} lies outside the published [{lo}, {hi}] of {os.path.relpath(case, src)}"
                               f" but its note does not begin \"{OUTSIDE_BAND}\"")
                if not outside and note.startswith(OUTSIDE_BAND):
                    out.append(f"{name}: {key}: {v:.6g} lies inside the published [{lo}, {hi}] but its note says it does not")
            if "dns_" in quantity and quantity.endswith("_error_l2") and v is not None and v > DNS_AGREEMENT \
                    and not note.startswith(OUTSIDE_DNS):
                out.append(f"{name}: {key}: an error of {v:.3g} against the DNS, but its note does not begin \"{OUTSIDE_DNS}\"")
    return out


def main(argv):
    if len(argv) not in (2, 3):
        print(__doc__.splitlines()[-1], file=sys.stderr)
        return 2
    src = argv[1]
    ref_dir = argv[2] if len(argv) == 3 else os.path.join(src, "tests", "reference")
    try:
        bad = problems(src, ref_dir)
    except (OSError, ValueError, KeyError, tomllib.TOMLDecodeError) as e:
        print(f"error: {ref_dir}: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    for b in bad:
        print(f"FAIL: {b}")
    if not bad:
        print(f"ok: every reference in {ref_dir} says what it gates")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
