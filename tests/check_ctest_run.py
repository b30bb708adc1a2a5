#!/usr/bin/env python3
"""Checks what a ctest run left out: scripts/test.sh runs it after ctest.

usage: check_ctest_run.py --build DIR --junit RUN.xml [--require-labels "blender sessions e2e"]

- Every test ctest skipped or did not run is listed with why: the last line its own output
  gave (a skipping test prints its reason, e.g. blender.unavailable), or ctest's reason.
- Each required label must have at least one test that ran (passed or failed, not skipped): a
  suite that is not registered at all (Blender missing at configure time) or whose every test
  skipped makes the run fail here, by name, instead of vanishing from the summary.

Labels come from `ctest --show-only=json-v1` in BUILD_DIR, outcomes from the run's JUnit file
(`ctest --output-junit`). Exit status 1 when a required label ran nothing. Standard library only.
"""
import argparse
import json
import subprocess
import sys
import xml.etree.ElementTree as ElementTree


def registered_labels(build):
    listing = subprocess.run(
        ["ctest", "--show-only=json-v1"], cwd=build, capture_output=True, text=True, check=True
    )
    labels = {}
    for test in json.loads(listing.stdout)["tests"]:
        for prop in test.get("properties", []):
            if prop["name"] == "LABELS":
                labels[test["name"]] = set(prop["value"])
    return labels


def reason(output):
    """What a skipped test said: GoogleTest's message under "FILE:LINE: Skipped", our skipped
    tests' "SKIPPED: ..." line, else the last line."""
    lines = [line.strip() for line in output if line.strip()]
    for index, line in enumerate(lines):
        if line.endswith(": Skipped") and index + 1 < len(lines):
            return "%s (%s)" % (lines[index + 1], line[: -len(": Skipped")])
        if line.startswith("SKIPPED:"):
            return line
    return lines[-1] if lines else ""


def outcomes(junit):
    """{test name: (ran, why not)} for every test of the run; a failed test ran."""
    result = {}
    for case in ElementTree.parse(junit).getroot().iter("testcase"):
        name = case.get("name")
        if case.get("status") in ("run", "fail"):
            result[name] = (True, "")
            continue
        skipped = case.find("skipped")
        why = reason((case.findtext("system-out") or "").strip().splitlines())
        if skipped is not None and skipped.get("message"):
            why = "%s [%s]" % (why, skipped.get("message")) if why else skipped.get("message")
        result[name] = (False, why or "status %s" % case.get("status"))
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", required=True)
    parser.add_argument("--junit", required=True)
    parser.add_argument("--require-labels", default="")
    args = parser.parse_args()
    labels = registered_labels(args.build)
    ran = outcomes(args.junit)
    for name, (did_run, why) in sorted(ran.items()):
        if not did_run:
            print("check_ctest_run: skipped %s: %s" % (name, why))
    missing = []
    for label in args.require_labels.split():
        with_label = sorted(n for n, ls in labels.items() if label in ls)
        that_ran = [n for n in with_label if ran.get(n, (False, ""))[0]]
        if that_ran:
            print("check_ctest_run: label %s: %d of %d tests ran"
                  % (label, len(that_ran), len(with_label)))
            continue
        reasons = sorted({ran[n][1] for n in with_label if n in ran})
        missing.append(
            "label %s ran no test (%d registered%s)"
            % (label, len(with_label), ": " + "; ".join(reasons) if reasons else "")
        )
    for message in missing:
        print("check_ctest_run: FAILED: %s" % message)
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
