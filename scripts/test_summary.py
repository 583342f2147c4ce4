#!/usr/bin/python3
"""Counts the JUnit XML results of gtest and rostest and prints the closing line.

Usage: test_summary.py RESULTS_DIR. Exit status is non-zero when a test failed or
when no test ran at all.
"""
import pathlib
import sys
import xml.etree.ElementTree as ET


def main() -> int:
    root = pathlib.Path(sys.argv[1])
    passed = failed = skipped = 0
    failures = []
    for path in sorted(root.rglob("*.xml")):
        try:
            tree = ET.parse(path)
        except ET.ParseError as err:
            failed += 1
            failures.append(f"{path.name}: unreadable result file ({err})")
            continue
        for case in tree.iter("testcase"):
            name = f"{case.get('classname', '')}.{case.get('name', '')}"
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                node = case.find("failure")
                if node is None:
                    node = case.find("error")
                text = (node.get("message") or node.text or "").strip().splitlines()
                failures.append(f"{name}: {text[0] if text else 'failed'}")
            elif case.find("skipped") is not None or case.get("status") == "notrun":
                skipped += 1
            else:
                passed += 1
    print()
    print(f"Test results in {root}")
    for line in failures:
        print(f"  FAILED {line}")
    if passed + failed == 0:
        print("no test ran")
    print(f"{passed} passed, {failed} failed" + (f", {skipped} skipped" if skipped else ""))
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
