#!/usr/bin/python3
"""Builds and runs the hardened builds (test/fuzz/CMakeLists.txt): each libFuzzer target
(clang-16, ASan + UBSan) for a set time on its corpus (test/fuzz/corpus/<target>) and
regression inputs (test/fuzz/regressions/<target>: every crash ever found, kept so it
stays fixed), or the core and sim gtests under AddressSanitizer +
UndefinedBehaviorSanitizer (g++).

Usage:
  hardened_tests.py fuzz --workspace WS --results DIR [--seconds N] [TARGET]
  hardened_tests.py sanitize --workspace WS --results DIR
The build goes to WS/hardened (fuzz, which needs the catkin build's generated messages
in WS/devel) or WS/sanitize, its log beside it (WS/hardened.log, WS/sanitize.log); one
build at a time (./trpo fuzz and ./trpo test may overlap). A failed build is recorded as
a failed test (DIR/hardened_build.xml). Each gtest writes its JUnit XML into DIR
(hardened_NAME.xml; a sanitizer abort before gtest writes it is recorded under that
name, after it as hardened_NAME_sanitizer.xml); each fuzz run writes one JUnit test case
(DIR/fuzz_<target>.xml), failed with the sanitizer's or libFuzzer's report, so
scripts/test_summary.py counts them with the other tests. A crashing input is saved in
DIR/<target>/ (copy it into test/fuzz/regressions/<target>/ once fixed).
Exit status: non-zero if anything failed.
"""
import argparse
import fcntl
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import xml.sax.saxutils as saxutils

ROOT = pathlib.Path(__file__).resolve().parent.parent
FUZZ = ROOT / "test" / "fuzz"
# Leaks fail the gtests too; halt_on_error keeps a report to the first problem.
os.environ.setdefault("ASAN_OPTIONS", "detect_leaks=1:halt_on_error=1:abort_on_error=0")
os.environ.setdefault("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")


def junit(path, name, seconds, failure=None):
    body = ""
    if failure is not None:
        lines = [line for line in failure.splitlines() if "ERROR" in line or "error" in line]
        message = saxutils.quoteattr((lines or failure.splitlines() or ["failed"])[0])
        body = f"<failure message={message}>{saxutils.escape(failure)}</failure>"
    path.write_text('<?xml version="1.0" encoding="UTF-8"?>\n'
                    f'<testsuites><testsuite name="{name}" tests="1" failures="{int(failure is not None)}">'
                    f'<testcase classname="hardened" name="{name}" time="{seconds:.1f}">{body}'
                    "</testcase></testsuite></testsuites>\n")


def targets(build):
    return sorted(p.name for p in build.glob("*_fuzz") if os.access(p, os.X_OK))


def gtests(build):
    return sorted(p.name for p in build.glob("*_test") if os.access(p, os.X_OK))


def run_gtest(build, results, name):
    start = time.time()
    xml = results / f"hardened_{name}.xml"
    run = subprocess.run([str(build / name), f"--gtest_output=xml:{xml}"], capture_output=True,
                         text=True, cwd=build)
    seconds = time.time() - start
    ok = run.returncode == 0
    print(f"[hardened] {name}: {'ok' if ok else 'FAILED'} ({seconds:.0f} s)", flush=True)
    if not ok:
        report = (run.stdout + run.stderr)[-6000:]
        print(report, flush=True)
        # A sanitizer abort leaves no (or a partial) XML: the failure is then the result.
        try:
            ET.parse(xml)
            record = results / f"hardened_{name}_sanitizer.xml"
        except (ET.ParseError, OSError):
            record = xml
        junit(record, f"{name}.sanitizers", seconds, report)
    return ok


def run_fuzz(build, results, name, seconds):
    """The target over its corpus and regressions, then `seconds` of fuzzing."""
    start = time.time()
    artifacts = results / name
    artifacts.mkdir(parents=True, exist_ok=True)
    inputs = [FUZZ / d / name for d in ("corpus", "regressions") if (FUZZ / d / name).is_dir()]
    with tempfile.TemporaryDirectory(prefix=f"{name}_") as work:
        # New inputs go to a scratch folder: the repository's corpus stays small.
        run = subprocess.run(
            [str(build / name), f"-max_total_time={seconds}", "-timeout=10", "-rss_limit_mb=2048",
             "-malloc_limit_mb=1024", "-print_final_stats=1", f"-artifact_prefix={artifacts}/",
             work] + [str(d) for d in inputs],
            capture_output=True, text=True, cwd=build)
    elapsed = time.time() - start
    ok = run.returncode == 0
    stats = [line for line in run.stderr.splitlines() if line.startswith("stat::number_of_executed_units")]
    runs = stats[-1].split(":")[-1].strip() if stats else "?"
    print(f"[hardened] fuzz {name}: {'ok' if ok else 'FAILED'} ({runs} runs in {elapsed:.0f} s)",
          flush=True)
    failure = None
    if not ok:
        failure = run.stderr[-6000:]
        print(failure, flush=True)
    junit(results / f"fuzz_{name}.xml", f"fuzz.{name}", elapsed, failure)
    return ok


def build(part, workspace, jobs):
    """Configures and builds WS/hardened (fuzz) or WS/sanitize; returns (ok, build folder,
    log). Holds WS/hardened.lock meanwhile."""
    folder = workspace / ("hardened" if part == "fuzz" else "sanitize")
    log = folder.with_name(folder.name + ".log")
    workspace.mkdir(parents=True, exist_ok=True)
    if part == "fuzz":
        configure = ["-DCMAKE_CXX_COMPILER=clang++-16", f"-DTRPO_DEVEL={workspace / 'devel'}"]
    else:
        configure = ["-DCMAKE_CXX_COMPILER=g++"]
    with open(workspace / "hardened.lock", "w") as lock, open(log, "w") as out:
        fcntl.flock(lock, fcntl.LOCK_EX)
        ok = all(subprocess.run(command, stdout=out, stderr=subprocess.STDOUT).returncode == 0
                 for command in (["cmake", "-S", str(FUZZ), "-B", str(folder)] + configure,
                                 ["cmake", "--build", str(folder), f"-j{jobs}"]))
    return ok, folder, log


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("part", choices=["fuzz", "sanitize"])
    p.add_argument("--workspace", required=True, type=pathlib.Path, help="the catkin workspace")
    p.add_argument("--results", required=True, type=pathlib.Path)
    p.add_argument("target", nargs="?", help="fuzz: only this target (NAME or NAME_fuzz)")
    p.add_argument("--fuzz-seconds", "--seconds", type=int, default=10, metavar="N",
                   help="fuzz: seconds of fuzzing per target (default 10)")
    p.add_argument("--jobs", type=int, default=int(os.environ.get("TRPO_JOBS", "2")))
    args = p.parse_intermixed_args()
    if args.part == "sanitize" and args.target:
        p.error("a TARGET is for fuzz only")
    args.workspace, args.results = args.workspace.resolve(), args.results.resolve()
    args.results.mkdir(parents=True, exist_ok=True)
    ok, folder, log = build(args.part, args.workspace, args.jobs)
    if not ok:
        tail = "\n".join(log.read_text(errors="replace").splitlines()[-40:])
        print(tail, file=sys.stderr)
        print(f"[hardened] {args.part} build failed (log: {log})", file=sys.stderr, flush=True)
        junit(args.results / "hardened_build.xml", f"{args.part}_build", 0.0, tail)
        return 1
    start = time.time()
    if args.part == "sanitize":
        ok = all([run_gtest(folder, args.results, name) for name in gtests(folder)])
    else:
        known = targets(folder)
        if args.target:
            name = args.target if args.target.endswith("_fuzz") else f"{args.target}_fuzz"
            if name not in known:
                print(f"unknown fuzz target '{args.target}'; known: {', '.join(known)}", file=sys.stderr)
                return 2
            known = [name]
        ok = all([run_fuzz(folder, args.results, name, args.fuzz_seconds) for name in known])
    print(f"[hardened] {time.time() - start:.0f} s", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
