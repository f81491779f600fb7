#!/usr/bin/env python3
"""Bad inputs generated from the shipped cases, run through the mpapic command.

For every leaf key of every case in cases/ (obstacle.0.radius for arrays of tables), each
value of a list of hostile ones (0, -1, 1e300, nan, inf, 2^31, 2^63 - 1, a string, an
array, commas, newlines, invalid UTF-8, ...) goes through `mpapic case CASE --set k=v`; the
file itself is truncated and has bytes flipped (seeded). A seeded sample of the variants
that load is also run (`mpapic run`, a small grid and two short frames).

Clean means: exit 0 or 2 for `case` (2 with the key or file named), 0, 2 or 3 for `run`,
and no crash (signal, uncaught exception, sanitizer report). Prints "tried N, clean M";
exits 1 if any input was not clean.

Usage: bad_case_generator.py MPAPIC SOURCE_DIR [--runs K] [--seed S] [--timeout T]
"""
import argparse
import math
import os
import random
import re
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

HOSTILE = ["0", "-1", "1e300", "-1e300", "nan", "inf", "-inf", "2147483648", "9223372036854775807",
           "-9223372036854775808", "4.5", "\"text\"", "[]", "[1e300, 1e300, 1e300]", "true", "{}",
           "\"a,b\"", "\"a\\nb\"", "\"\"", "1e-320"]
CRASH = re.compile(r"AddressSanitizer|LeakSanitizer|runtime error:|terminate called|Segmentation|Aborted")


def leaves(table, prefix=""):
    for k, v in table.items():
        path = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from leaves(v, path + ".")
        elif isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
            for i, e in enumerate(v):
                yield from leaves(e, f"{path}.{i}.")
        else:
            yield path


def reader_name(key):
    """obstacle.0.radius -> obstacle[0].radius: how error messages name a key."""
    return re.sub(r"\.(\d+)(\.|$)", r"[\1]\2", key)


def run(cmd, timeout):
    try:
        p = subprocess.run(cmd, capture_output=True, timeout=timeout)
        return p.returncode, (p.stdout + p.stderr).decode("utf-8", "replace")
    except subprocess.TimeoutExpired:
        return "timeout", ""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mpapic")
    ap.add_argument("source")
    ap.add_argument("--runs", type=int, default=12, help="variants also run with mpapic run, per case")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sample", type=int, default=0, help="at most this many --set variants per case (0: all)")
    ap.add_argument("--timeout", type=float, default=120)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    tried = clean = 0
    bad = []

    def judge(what, code, out, allowed, key=None):
        nonlocal tried, clean
        tried += 1
        ok = code in allowed and not CRASH.search(out)
        if ok and code == 2 and key and reader_name(key) not in out and key not in out:
            ok = False  # refused without naming the key
        if ok:
            clean += 1
        else:
            bad.append(f"{what}: exit {code}: {out.strip()[-400:]}")

    tmp = Path(tempfile.mkdtemp(prefix="mpapic_badcase_"))
    for case in sorted(Path(a.source, "cases").glob("*.toml")):
        doc = tomllib.loads(case.read_text())
        loaded = []
        variants = [(key, value) for key in leaves(doc) for value in HOSTILE]
        if a.sample:
            variants = rng.sample(variants, min(a.sample, len(variants)))
        for key, value in variants:
            if True:
                s = f"{key}={value}"
                code, out = run([a.mpapic, "case", str(case), "--set", s], a.timeout)
                judge(f"{case.name} --set {s}", code, out, (0, 2), key)
                if code == 0 and key not in ("domain.cells", "domain.size", "time.end", "time.output_interval"):
                    loaded.append(s)  # a run keeps its small grid and short time
        bad_utf8 = b"case.name=\xff\xfe".decode("utf-8", "surrogateescape")
        code, out = run([a.mpapic, "case", str(case), "--set", bad_utf8], a.timeout)
        judge(f"{case.name} --set case.name=<invalid UTF-8>", code, out, (2,))
        text = case.read_bytes()
        for k in range(20):  # truncations and flipped bytes
            data = bytearray(text[: rng.randrange(len(text))] if k % 2 == 0 else text)
            if k % 2:
                for _ in range(3):
                    data[rng.randrange(len(data))] = rng.randrange(256)
            f = tmp / f"{case.stem}_{k}.toml"
            f.write_bytes(bytes(data))
            code, out = run([a.mpapic, "case", str(f)], a.timeout)
            judge(f"{case.name} mutation {k}", code, out, (0, 2))
            if code == 2 and f.name not in out:
                bad.append(f"{case.name} mutation {k}: the file is not named")
                clean -= 1
        dim = doc["domain"]["dim"]
        cells = doc["domain"]["cells"]
        # The smallest grid of the same shape (cells stay square) with at least 16 per axis.
        g = math.gcd(*cells)
        scale = max([d for d in range(1, g + 1) if g % d == 0 and min(cells) // d >= 16] or [1])
        small = [c // scale for c in cells]
        end = doc["time"]["end"]
        for s in rng.sample(loaded, min(a.runs, len(loaded))):
            out_dir = tmp / f"run_{case.stem}_{tried}"
            t = min(end, 0.02 * end)
            cmd = [a.mpapic, "run", str(case), "--out", str(out_dir), "--quiet", "--set", s,
                   "--set", f"domain.cells=[{','.join(map(str, small))}]",
                   "--set", f"time.end={t}", "--set", f"time.output_interval={t / 2}"]
            code, out = run(cmd, a.timeout)
            judge(f"{case.name} run --set {s} ({dim}D {small})", code, out, (0, 2, 3))
    print(f"bad_case_generator: tried {tried}, clean {clean}")
    for b in bad[:40]:
        print("NOT CLEAN:", b)
    subprocess.run(["rm", "-rf", str(tmp)])
    return 0 if clean == tried else 1


if __name__ == "__main__":
    sys.exit(main())
