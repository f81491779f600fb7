#!/usr/bin/env bash
# mpapic converge at two tiny levels (vortex_sheet_2d_ci at 16 x 8 and 32 x 16, t = 0..0.4):
# each level a pair, then convergence.json with the distance from OpenFOAM per level and
# the convergence report. Two levels give no observed order of a metric ("too few
# levels"), but a distance order between them. Bad input exits 2.
# Usage: converge_cli.sh MPAPIC SOURCE_DIR
set -uo pipefail
mpapic=$1 src=$2
py=/usr/bin/python3
[ -x "$py" ] || py=python3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$mpapic" converge "$src/tests/integration/pair_ci/vortex_sheet_2d_ci.toml" --levels 2 --nu-t 0 --out "$dir/study" --quiet \
  --set "domain.cells=[16,8]" --set time.end=0.4 --set time.output_interval=0.1 --set compare.average_from=0.2 \
  >"$dir/out" 2>&1 || { cat "$dir/out"; fail "mpapic converge"; }
"$py" - "$dir/study/convergence.json" <<'P' || exit 1
import json, sys
c = json.load(open(sys.argv[1]))
assert [l["cells"] for l in c["levels"]] == [[16, 8], [32, 16]], c["levels"]
assert all(l["status"] == "ok" for l in c["levels"]), c["levels"]
rows = [r for r in c["distance"] if r["run"] == "apic_nut0" and r["distance"] == "velocity L2, relative"]
assert rows and len(rows[0]["values"]) == 2 and len(rows[0]["orders"]) == 1, rows
m = [r for r in c["metrics"] if r["metric"] == "openfoam.kinetic_energy"]
assert m and m[0]["behaviour"] == "too few levels", m
print("convergence.json ok")
P
grep -q "Distance from OpenFOAM per level" "$dir/study/report/index.html" || fail "no convergence report"
# Every record a study writes carries one provenance block: the same keys, spelt the same,
# naming this build (run.json, foam_run.json, metrics.json, pair.json, convergence.json).
"$py" - "$dir/study" "$("$mpapic" --version)" <<'P' || exit 1
import glob, json, os, sys
study, version = sys.argv[1], sys.argv[2]
level = sorted(glob.glob(os.path.join(study, "level0_*")))[0]
files = [os.path.join(level, "apic_nut0", "run.json"), os.path.join(level, "openfoam", "foam_run.json"),
         os.path.join(level, "compare", "metrics.json"), os.path.join(level, "pair.json"),
         os.path.join(study, "convergence.json")]
keys = {"version", "git_revision", "build_flags", "host", "cpu_model", "command", "started", "finished"}
for f in files:
    p = json.load(open(f)).get("provenance")
    assert isinstance(p, dict), f"{f}: no provenance block"
    assert set(p) == keys, f"{f}: provenance keys {sorted(p)}, expected {sorted(keys)}"
    assert version == f"{p['version']} ({p['git_revision']})", (f, p, version)
    assert p["started"] <= p["finished"], (f, p)
    assert p["command"].split()[1] in ("run", "foam", "compare", "pair", "converge"), (f, p["command"])
print("provenance ok in", len(files), "records")
P
"$mpapic" converge "$src/tests/integration/pair_ci/vortex_sheet_2d_ci.toml" --levels 1 --out "$dir/bad" >/dev/null 2>&1; code=$?
[ $code -eq 2 ] || fail "--levels 1: exit $code"
echo "ok"
