#!/usr/bin/env bash
# mpapic report RUN_A RUN_B on two batches that differ by known amounts. A is a real batch
# (two small APIC Taylor-Green runs, compare); B is A with chosen metrics moved by set
# multiples of their combined standard error s = sqrt(sA^2 + sB^2). The side-by-side
# table must print A, B, A - B and (A - B)/|B| to its 4 digits, and call a difference
# "beyond 2 sigma" exactly when |A - B| > 2 s: 2.5 s is beyond, 1.5 s is not (a rule of
# 1 s, of sA alone, or of sA + sB in place of the quadrature sum each misjudges one of
# them), a metric without a standard error gets no verdict, and a metric only one batch
# has shows a dash. `report B A` must print the opposite differences.
# Usage: report_against.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1 src=$2
py=/usr/bin/python3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
small=(--set "domain.cells=[32,32]" --set time.end=1 --set time.output_interval=0.1 --quiet)
OMP_NUM_THREADS=1 "$mpapic" run "$src/cases/taylor_green_2d.toml" --out "$dir/runs/plain" --set micropolar.nu_t=0 "${small[@]}" \
  || fail "mpapic run (nu_t = 0)"
OMP_NUM_THREADS=1 "$mpapic" run "$src/cases/taylor_green_2d.toml" --out "$dir/runs/mp" --set micropolar.nu_t=0.01 "${small[@]}" \
  || fail "mpapic run (nu_t = 0.01)"
"$mpapic" compare --ref "$dir/runs/plain" --test "$dir/runs/mp" --out "$dir/A/compare" >"$dir/compare.log" 2>&1 \
  || { cat "$dir/compare.log"; fail "mpapic compare"; }
cp -r "$dir/A" "$dir/B"

# B: the planted differences; expected.json: what the table must say for each metric.
"$py" - "$dir" <<'P' || fail "planting the differences"
import json, math, os, sys
d = sys.argv[1]
path = os.path.join(d, "B", "compare", "metrics.json")
doc = json.load(open(path))
m = doc["metrics"]
expected = {}
def plant(key, k_sigma, stderr_b_factor=1.0):
    sa = m[key + "_stderr"]
    assert sa > 0, f"{key}: no standard error to plant against"
    sb = stderr_b_factor * sa
    s = math.hypot(sa, sb)
    va = m[key]
    m[key] = va - k_sigma * s   # A - B = +k_sigma s
    m[key + "_stderr"] = sb
    expected[key] = {"a": va, "b": m[key], "diff": k_sigma * s, "beyond": "yes" if k_sigma > 2 else "no"}
plant("mp.kinetic_energy", 2.5)          # beyond 2 s; sA + sB = 1.41 s would call it not beyond
plant("mp.enstrophy", 1.5)               # within 2 s; 1 s or sA alone (0.71 s) would call it beyond
plant("mp.vorticity_rms", 1.9, 3.0)      # unequal errors: within 2 s (2 max(sA, sB) = 1.90 s is close, 2 sA is 0.63 s)
# No standard error: a difference, no verdict.
va = m["plain.energy_total_change"]
m["plain.energy_total_change"] = 1.25 * va
expected["plain.energy_total_change"] = {"a": va, "b": 1.25 * va, "diff": -0.25 * va, "beyond": None}
# Zero standard error on both sides (a count that never changed): any difference is resolved.
va = m["mp.vortex_count"]
assert m["mp.vortex_count_stderr"] == 0
m["mp.vortex_count"] = va + 1
expected["mp.vortex_count"] = {"a": va, "b": va + 1, "diff": -1.0, "beyond": "yes"}
# Only in A.
expected["mp.final_enstrophy"] = {"a": m.pop("mp.final_enstrophy"), "b": None, "diff": None, "beyond": None}
# Untouched: zero difference, not beyond.
expected["mp.bulk_enstrophy"] = {"a": m["mp.bulk_enstrophy"], "b": m["mp.bulk_enstrophy"], "diff": 0.0, "beyond": "no"}
json.dump(doc, open(path, "w"), indent=1)
json.dump(expected, open(os.path.join(d, "expected.json"), "w"), indent=1)
P

"$mpapic" report "$dir/A" "$dir/B" >"$dir/report.log" 2>&1 || { cat "$dir/report.log"; fail "mpapic report A B: exit $?"; }
"$mpapic" report "$dir/B" --against "$dir/A" >"$dir/report_ba.log" 2>&1 || { cat "$dir/report_ba.log"; fail "mpapic report B --against A"; }

"$py" - "$dir" <<'P' || fail "the side-by-side table"
import html, json, os, re, sys
d = sys.argv[1]
expected = json.load(open(os.path.join(d, "expected.json")))

def rows(page):
    t = open(page).read()
    at = t.index('id="against"')
    table = t[t.index("<table", at):t.index("</table>", at)]
    out = {}
    for tr in re.findall(r"<tr>(.*?)</tr>", table, re.S):
        cells = [html.unescape(re.sub(r"<[^>]+>", "", c)).strip() for c in re.findall(r"<td>(.*?)</td>", tr, re.S)]
        if cells:
            out[cells[0]] = cells[1:]
    return out

def number(text):
    """A cell's value and half a unit of its last printed digit: '0.2470 ± 0.0024' -> (0.247, 5e-5)."""
    text = text.split("±")[0].strip()
    if text in ("–", ""):
        return None, 0.0
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return float(text), 0.5 * 10.0 ** (int(exponent or 0) - decimals)

def close(cell, want, what):
    printed, half_unit = number(cell)
    if want is None:
        assert printed is None, f"{what}: printed {cell!r}, expected a dash"
        return
    assert printed is not None, f"{what}: a dash, expected {want}"
    assert abs(printed - want) <= half_unit * (1 + 1e-9) + 1e-300, f"{what}: printed {cell!r}, expected {want}"

errors = []
for page, sign in ((os.path.join(d, "A", "report", "index.html"), 1), (os.path.join(d, "B", "report", "index.html"), -1)):
    r = rows(page)
    for key, e in expected.items():
        try:
            assert key in r, f"no row for {key}"
            a_cell, b_cell, diff_cell, rel_cell, beyond_cell = r[key]
            a, b = (e["a"], e["b"]) if sign > 0 else (e["b"], e["a"])
            close(a_cell, a, f"{key} A")
            close(b_cell, b, f"{key} B")
            diff = None if e["diff"] is None else sign * e["diff"]
            close(diff_cell, diff, f"{key} A - B")
            rel = None if diff is None or not b else diff / abs(b)
            close(rel_cell, rel, f"{key} (A - B)/|B|")
            want = e["beyond"] if e["beyond"] is not None else "–"
            assert beyond_cell == want, f"{key}: beyond 2 sigma says {beyond_cell!r}, expected {want!r}"
        except AssertionError as x:
            errors.append(f"{os.path.relpath(page, d)}: {x}")
if errors:
    print("\n".join(errors))
    sys.exit(1)
print(f"ok: {len(expected)} planted differences read back from both pages")
P
