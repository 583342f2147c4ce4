#!/usr/bin/python3
"""Runs the hardened builds (test/fuzz/CMakeLists.txt): the core and sim gtests under
AddressSanitizer + UndefinedBehaviorSanitizer (g++), and each libFuzzer target (clang-16,
also under ASan + UBSan) for a set time
on its corpus (test/fuzz/corpus/<target>) and regression inputs
(test/fuzz/regressions/<target>: every crash ever found, kept so it stays fixed).

Usage:
  hardened_tests.py --build DIR [--gtest-build DIR] --results DIR [--fuzz-seconds N]
                    [--only fuzz|gtest] [--target NAME]
  hardened_tests.py --results DIR --build-failed LOG
Each gtest writes its JUnit XML into --results; each fuzz run writes one JUnit test case
(fuzz.<target>), failed with the sanitizer's or libFuzzer's report, so scripts/
test_summary.py counts them with the other tests. A crashing input is saved in
--results/<target>/ (copy it into test/fuzz/regressions/<target>/ once fixed).
Exit status: non-zero if anything failed.
"""
import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time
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
        # A sanitizer abort leaves no (or a partial) XML: record the failure itself.
        junit(results / f"hardened_{name}_sanitizer.xml", f"{name}.sanitizers", seconds, report)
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


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", type=pathlib.Path, help="the clang build (fuzz targets)")
    p.add_argument("--gtest-build", type=pathlib.Path, help="the g++ build (sanitized gtests)")
    p.add_argument("--build-failed", type=pathlib.Path, metavar="LOG",
                   help="record the hardened build's failure (its log's tail) as a failed test")
    p.add_argument("--results", required=True, type=pathlib.Path)
    p.add_argument("--fuzz-seconds", type=int, default=10)
    p.add_argument("--only", choices=["fuzz", "gtest"])
    p.add_argument("--target", help="one fuzz target (NAME or NAME_fuzz)")
    args = p.parse_args()
    for name in ("build", "gtest_build", "results"):
        if getattr(args, name) is not None:
            setattr(args, name, getattr(args, name).resolve())
    args.results.mkdir(parents=True, exist_ok=True)
    if args.build_failed:
        tail = "\n".join(args.build_failed.read_text(errors="replace").splitlines()[-40:])
        junit(args.results / "hardened_build.xml", "hardened.build", 0.0, tail)
        return 1
    known = targets(args.build) if args.build else []
    if args.target:
        name = args.target if args.target.endswith("_fuzz") else f"{args.target}_fuzz"
        if name not in known:
            print(f"unknown fuzz target '{args.target}'; known: {', '.join(known)}", file=sys.stderr)
            return 2
        known = [name]
    ok = True
    start = time.time()
    if args.only != "fuzz" and not args.target and args.gtest_build:
        for name in gtests(args.gtest_build):
            ok &= run_gtest(args.gtest_build, args.results, name)
    if args.only != "gtest":
        for name in known:
            ok &= run_fuzz(args.build, args.results, name, args.fuzz_seconds)
    print(f"[hardened] {time.time() - start:.0f} s", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
