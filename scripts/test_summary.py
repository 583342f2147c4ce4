#!/usr/bin/python3
"""Counts the JUnit XML results of ./trpo test against its manifest and prints the
closing line "N passed, N failed".

Usage: test_summary.py RESULTS_DIR [--manifest FILE]   (default RESULTS_DIR/manifest.txt,
written by scripts/test_manifest.py). Every test case of every XML file under RESULTS_DIR
counts. A suite of the manifest counts as one failed test when its result file is missing
(a binary that did not build, a script that died before writing it), cannot be read,
or holds no test case; catkin's MISSING-<file> placeholder stands for its result. A
missing or unreadable manifest is a failed test too. Exit status is non-zero when a test
failed or when no test ran at all.
"""
import argparse
import pathlib
import sys
import xml.etree.ElementTree as ET

import test_manifest


def count_file(path, failures):
    """(passed, failed, skipped, cases) of one result file; an unreadable one is a failure."""
    try:
        tree = ET.parse(path)
    except (ET.ParseError, OSError) as err:
        failures.append(f"{path.name}: unreadable result file ({err})")
        return 0, 1, 0, None
    passed = failed = skipped = cases = 0
    for case in tree.iter("testcase"):
        cases += 1
        name = f"{case.get('classname', '')}.{case.get('name', '')}"
        node = case.find("failure")
        if node is None:
            node = case.find("error")
        if node is not None:
            failed += 1
            text = (node.get("message") or node.text or "").strip().splitlines()
            failures.append(f"{name}: {text[0] if text else 'failed'}")
        elif case.find("skipped") is not None or case.get("status") == "notrun":
            skipped += 1
        else:
            passed += 1
    return passed, failed, skipped, cases


def summarize(root, manifest):
    """(passed, failed, skipped, failure lines) of the results under `root`."""
    passed = failed = skipped = 0
    failures = []
    cases = {}
    for path in sorted(root.rglob("*.xml")):
        p, f, s, n = count_file(path, failures)
        passed, failed, skipped = passed + p, failed + f, skipped + s
        cases[path] = n
    try:
        entries = test_manifest.read(manifest)
    except (OSError, ValueError) as err:
        entries = []
        failed += 1
        failures.append(f"manifest: cannot read {manifest} ({err}); the expected suites are unknown")
    for suite, result in entries:
        path = root / result
        placeholder = path.with_name(f"MISSING-{path.name}")
        if path in cases:
            if cases[path] == 0:
                failed += 1
                failures.append(f"{suite}: {result} holds no test case")
        elif placeholder not in cases:  # catkin's placeholder is counted as a failure itself
            failed += 1
            failures.append(f"{suite}: no result ({result} is missing)")
    return passed, failed, skipped, failures


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", type=pathlib.Path)
    p.add_argument("--manifest", type=pathlib.Path)
    args = p.parse_args(argv)
    manifest = args.manifest or args.results / test_manifest.MANIFEST
    passed, failed, skipped, failures = summarize(args.results, manifest)
    print()
    print(f"Test results in {args.results}")
    for line in failures:
        print(f"  FAILED {line}")
    if passed + failed == 0:
        print("no test ran")
    print(f"{passed} passed, {failed} failed" + (f", {skipped} skipped" if skipped else ""))
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
