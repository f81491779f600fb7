#!/usr/bin/env python3
"""Fails (exit 1) when a CTest run left a test unrun: skipped (SKIP_RETURN_CODE, GTEST_SKIP
through gtest_discover_tests' SKIP_REGULAR_EXPRESSION), disabled, or not run at all.
CTest itself exits 0 on skipped tests, so a missing OpenFOAM or Slurm would pass silently.
Reads the JUnit file of `ctest --output-junit FILE`; exit 2 when it cannot be read.
Usage: ctest_all_ran.py JUNIT.xml"""
import sys
import xml.etree.ElementTree as ET


def unrun(junit):
    """The number of test cases in the file, and (name, why) of each that did not run to a
    verdict (a failed test ran: its status is "fail", counted by ctest's own exit code)."""
    cases = list(ET.parse(junit).getroot().iter("testcase"))
    out = []
    for c in cases:
        skipped = c.find("skipped")
        if skipped is not None or c.get("status") in ("notrun", "disabled"):
            out.append((c.get("name"), skipped.get("message") if skipped is not None else c.get("status")))
    return len(cases), out


def main(argv):
    if len(argv) != 2:
        print(__doc__.splitlines()[-1], file=sys.stderr)
        return 2
    try:
        n, bad = unrun(argv[1])
    except (OSError, ET.ParseError) as e:
        print(f"error: {argv[1]}: cannot read the CTest JUnit file: {e}", file=sys.stderr)
        return 2
    if n == 0:
        print(f"error: {argv[1]}: no test cases (did ctest select any?)", file=sys.stderr)
        return 1
    if bad:
        print(f"FAIL: {len(bad)} of {n} tests did not run (a skip is a failure here: install what they need, "
              "scripts/install_deps.sh):")
        for name, why in bad:
            print(f"  {name}: {why}")
        return 1
    print(f"all {n} tests ran")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
