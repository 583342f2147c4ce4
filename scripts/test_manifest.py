#!/usr/bin/python3
"""The suites `./trpo test` must report, derived from the test/ tree by the rules the
builds use, so that a suite whose result never appears counts as failed.

Rules (CMakeLists.txt, test/fuzz/CMakeLists.txt, scripts/run_tests.py):
  test/core/NAME_test.cpp, test/sim/NAME_test.cpp  gtest NAME_test, and the same under
                                                     ASan + UBSan (unless sanitizers are off)
  test/ros/NAME.test                                rostest NAME
  test/fuzz/NAME_fuzz.cpp                           fuzz target NAME_fuzz
  test/install_test.py                              the install-space test
A file under test/ that looks like a test but that no rule runs (a .cpp in test/core
not named *_test.cpp, a test node no .test file names, a new folder) is reported by
unrun_files(): the count stops there instead of leaving the test out.

Usage: test_manifest.py [--no-sanitize] [--check] RESULTS_DIR
writes RESULTS_DIR/manifest.txt (one suite a line: its name, then its result file
relative to RESULTS_DIR) and RESULTS_DIR/manifest_check.xml (a test case failed by any
unrun test file, so the count shows it); --check only lists unrun test files (exit 1
if any).
"""
import argparse
import pathlib
import re
import sys
import xml.sax.saxutils as saxutils

ROOT = pathlib.Path(__file__).resolve().parent.parent
MANIFEST = "manifest.txt"
CHECK_SUITE, CHECK_RESULT = "manifest.check", "manifest_check.xml"
# Files under test/ that are not tests, with the reason.
NOT_TESTS = {
    "test/fresh_machine.sh": "run by hand on a new machine (README)",
    "test/fuzz/write_seeds.cpp": "writes the fuzz corpus' binary seeds (run by hand)",
    "test/fuzz/CMakeLists.txt": "the hardened builds",
}
# Folders of test/ holding data or helpers, not tests.
DATA_FOLDERS = ("test/sim/data", "test/ros/data", "test/models", "test/fuzz/corpus", "test/fuzz/regressions")


def gtests(root):
    return sorted(p.stem for folder in ("core", "sim")
                  for p in (root / "test" / folder).glob("*_test.cpp"))


def suites(root=ROOT, sanitize=True):
    """[(suite name, result file relative to the results folder)] in run order."""
    found = [(f"gtest.{name}", f"trpo_ros/gtest-{name}.xml") for name in gtests(root)]
    found += [(f"rostest.{p.stem}", f"trpo_ros/rostest-test_ros_{p.stem}.xml")
              for p in sorted((root / "test" / "ros").glob("*.test"))]
    found.append(("install", "install/install_test.xml"))
    found += [(f"fuzz.{p.stem}", f"fuzz/fuzz_{p.stem}.xml")
              for p in sorted((root / "test" / "fuzz").glob("*_fuzz.cpp"))]
    if sanitize:
        found += [(f"sanitize.{name}", f"sanitize/hardened_{name}.xml") for name in gtests(root)]
    return found


def test_nodes(launch):
    """The type= of every <test> in a rostest file."""
    return re.findall(r"<test\b[^>]*\btype=\"([^\"]+)\"", launch.read_text())


def unrun_files(root=ROOT):
    """Problems: test files that no rule of suites() runs, and rostests without a test."""
    test = root / "test"
    problems = []
    named = set()
    for launch in sorted((test / "ros").glob("*.test")):
        nodes = test_nodes(launch)
        if not nodes:
            problems.append(f"test/ros/{launch.name}: no <test> element, so rostest checks nothing")
        named.update(nodes)
    for path in sorted(test.rglob("*")):
        rel = path.relative_to(root).as_posix()
        if path.is_dir() or rel in NOT_TESTS or rel.startswith(tuple(f + "/" for f in DATA_FOLDERS)):
            continue
        parts = path.relative_to(test).parts
        folder = parts[0] if len(parts) > 1 else ""
        name = path.name
        if path.suffix == ".h" and folder in ("core", "ros", "fuzz"):
            continue  # helpers included by the tests
        if folder == "" and name == "install_test.py":
            continue
        if folder in ("core", "sim") and name.endswith("_test.cpp") and len(parts) == 2:
            continue
        if folder == "ros" and path.suffix == ".test" and len(parts) == 2:
            continue
        if folder == "ros" and path.suffix == ".cpp" and (test / "ros" / f"{path.stem}.test").is_file():
            continue  # the gtest node of test/ros/NAME.test
        if folder == "ros" and path.suffix == ".py" and name in named:
            continue
        if folder == "fuzz" and name.endswith("_fuzz.cpp") and len(parts) == 2:
            continue
        problems.append(f"{rel}: no suite runs it (scripts/test_manifest.py lists the rules)")
    return problems


def write(results, entries, problems):
    """RESULTS/manifest.txt, and RESULTS/manifest_check.xml: one test case (a suite of the
    manifest too), failed when `problems` lists unrun test files."""
    results.mkdir(parents=True, exist_ok=True)
    entries = [(CHECK_SUITE, CHECK_RESULT)] + list(entries)
    lines = ["# suite  result file (relative to this folder); scripts/test_manifest.py"]
    lines += [f"{name} {result}" for name, result in entries]
    (results / MANIFEST).write_text("\n".join(lines) + "\n")
    body = ""
    if problems:
        message = saxutils.quoteattr(f"{len(problems)} test files no suite runs: {problems[0]}")
        body = f"<failure message={message}>{saxutils.escape(chr(10).join(problems))}</failure>"
    (results / CHECK_RESULT).write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<testsuite name="{CHECK_SUITE}" tests="1" failures="{int(bool(problems))}">'
        f'<testcase classname="manifest" name="every_test_file_runs">{body}</testcase>'
        "</testsuite>\n")


def read(path):
    """[(suite name, result file)] of a manifest; raises OSError or ValueError."""
    entries = []
    for number, line in enumerate(pathlib.Path(path).read_text().splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        fields = line.split()
        if len(fields) != 2:
            raise ValueError(f"{path}:{number}: expected 'SUITE RESULT_FILE', got {line!r}")
        entries.append((fields[0], fields[1]))
    return entries


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", type=pathlib.Path, nargs="?")
    p.add_argument("--root", type=pathlib.Path, default=ROOT, help="the source tree")
    p.add_argument("--no-sanitize", action="store_true", help="leave out the sanitized gtests")
    p.add_argument("--check", action="store_true", help="only list test files that no suite runs")
    args = p.parse_args()
    problems = unrun_files(args.root)
    for problem in problems:
        print(f"test_manifest: {problem}", file=sys.stderr)
    if args.check:
        return 1 if problems else 0
    if args.results is None:
        p.error("RESULTS_DIR is required unless --check")
    entries = suites(args.root, sanitize=not args.no_sanitize)
    write(args.results, entries, problems)
    print(f"test_manifest: {len(entries) + 1} suites in {args.results / MANIFEST}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
