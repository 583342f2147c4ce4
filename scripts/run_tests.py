#!/usr/bin/python3
"""Runs every suite of ./trpo test on a workspace whose tests are built, then counts them.

Usage: run_tests.py --workspace WS   (./trpo test: after `catkin_make tests`, in the
workspace's environment). The steps, each result a JUnit file in WS/build/test_results:
  1. the manifest of the suites expected (scripts/test_manifest.py);
  2. `make -k run_tests` in WS/build: every gtest and rostest (-k: one failing binary
     does not stop the others); the whole output in WS/test.log, progress lines shown;
  3. test/install_test.py: the install space with the source tree hidden;
  4. each fuzz target for TRPO_FUZZ_SECONDS (default 10), then the core and sim gtests
     under ASan + UBSan (scripts/hardened_tests.py; TRPO_SANITIZE=0 leaves the sanitized
     gtests out of the run and of the manifest);
  5. scripts/test_summary.py: the last line is "N passed, N failed".
A step that dies leaves its suites without a result, and the summary counts them failed.
Exit status: the summary's.
"""
import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys

import test_manifest
import test_summary

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCRIPTS = ROOT / "scripts"
PROGRESS = re.compile(r"^\[ *(RUN|OK|FAILED|SKIPPED|PASSED) |^\[ROSTEST\]|^ *\* ")


def catkin_tests(workspace):
    """make -k run_tests, its output into WS/test.log; gtest and rostest lines shown."""
    with open(workspace / "test.log", "w") as log:
        make = subprocess.Popen(["make", "-k", "run_tests"], cwd=workspace / "build",
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                errors="replace")
        for line in make.stdout:
            log.write(line)
            if PROGRESS.search(line):
                print(line, end="", flush=True)
        make.wait()


def python(script, *args):
    """Runs one of the scripts with Debian's python3; its failures are in its results."""
    subprocess.run(["/usr/bin/python3", str(script)] + [str(a) for a in args])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--workspace", required=True, type=pathlib.Path)
    args = p.parse_args()
    workspace = args.workspace.resolve()
    results = workspace / "build" / "test_results"
    sanitize = os.environ.get("TRPO_SANITIZE", "1") != "0"
    shutil.rmtree(results, ignore_errors=True)
    os.environ.setdefault("ROS_LOG_DIR", str(workspace / "ros_log"))

    problems = test_manifest.unrun_files(ROOT)
    for problem in problems:
        print(f"trpo: {problem}", flush=True)
    suites = test_manifest.suites(ROOT, sanitize=sanitize)
    test_manifest.write(results, suites, problems)
    print(f"trpo: running tests ({len(suites) + 1} suites: {results / test_manifest.MANIFEST})",
          flush=True)
    catkin_tests(workspace)
    python(ROOT / "test" / "install_test.py", ROOT, workspace, results / "install")
    print("trpo: fuzzing every target (libFuzzer, ASan + UBSan)", flush=True)
    python(SCRIPTS / "hardened_tests.py", "fuzz", "--workspace", workspace,
           "--results", results / "fuzz", "--fuzz-seconds", os.environ.get("TRPO_FUZZ_SECONDS", "10"))
    if sanitize:
        print("trpo: core and sim gtests under ASan + UBSan", flush=True)
        python(SCRIPTS / "hardened_tests.py", "sanitize", "--workspace", workspace,
               "--results", results / "sanitize")
    else:
        print("trpo: TRPO_SANITIZE=0: the sanitized gtests are skipped", flush=True)
    return test_summary.main([str(results)])


if __name__ == "__main__":
    sys.exit(main())
