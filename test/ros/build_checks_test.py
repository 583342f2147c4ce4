#!/usr/bin/python3
"""The checks that keep ./trpo test honest and trpo_core ROS-free.

- The count is closed: scripts/test_summary.py counts a suite of the manifest whose
  result file is missing, truncated or empty of test cases as failed, and a missing
  manifest too; catkin's MISSING- placeholder counts once. The results come from real
  gtest binaries of this workspace.
- The manifest (scripts/test_manifest.py) names every gtest, rostest, fuzz target and
  sanitized gtest of the test/ tree and the install test; a test file that no suite
  runs (a new test node no .test names, a .cpp that is not *_test.cpp, a rostest
  without <test>) is reported, and fails the manifest's own test case.
- cmake/check_core_includes.cmake passes this tree and fails, naming the file and the
  line, on each kind of include it does not allow.
"""
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest

import rostest
from catkin.find_in_workspaces import find_in_workspaces

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import test_manifest  # noqa: E402

GTESTS = ("normalizer_test", "conjugate_gradient_test", "block_threads_test")


def executable(name):
    found = find_in_workspaces(search_dirs=["libexec"], project="trpo_ros", path=name,
                               first_match_only=True)
    if not found:
        raise RuntimeError(f"{name} is not built")
    return found[0]


def summary(results, *args):
    done = subprocess.run(["/usr/bin/python3", str(ROOT / "scripts" / "test_summary.py"),
                           str(results), *args], capture_output=True, text=True, timeout=60)
    return done.returncode, done.stdout.strip().splitlines()


class TestCount(unittest.TestCase):
    def setUp(self):
        self.results = pathlib.Path(tempfile.mkdtemp(prefix="trpo_results_"))
        self.addCleanup(shutil.rmtree, self.results, True)
        entries = []
        for name in GTESTS:
            result = f"trpo_ros/gtest-{name}.xml"
            (self.results / "trpo_ros").mkdir(exist_ok=True)
            subprocess.run([executable(name), f"--gtest_output=xml:{self.results / result}"],
                           check=True, capture_output=True, timeout=120)
            entries.append((f"gtest.{name}", result))
        test_manifest.write(self.results, entries, [])
        code, lines = summary(self.results)
        self.assertEqual(code, 0, lines)
        self.passed = int(lines[-1].split()[0])
        self.assertEqual(lines[-1], f"{self.passed} passed, 0 failed")

    def test_a_deleted_result_counts_as_failed(self):
        gone = self.results / "trpo_ros" / "gtest-normalizer_test.xml"
        cases = gone.read_text().count("<testcase ")
        gone.unlink()
        code, lines = summary(self.results)
        self.assertEqual(code, 1)
        self.assertEqual(lines[-1], f"{self.passed - cases} passed, 1 failed")
        self.assertIn("  FAILED gtest.normalizer_test: no result "
                      "(trpo_ros/gtest-normalizer_test.xml is missing)", lines)

    def test_a_truncated_result_counts_as_failed(self):
        cut = self.results / "trpo_ros" / "gtest-conjugate_gradient_test.xml"
        text = cut.read_text()
        cut.write_text(text[:len(text) // 2])
        code, lines = summary(self.results)
        self.assertEqual(code, 1)
        self.assertEqual(lines[-1], f"{self.passed - text.count('<testcase ')} passed, 1 failed")
        self.assertTrue(any("gtest-conjugate_gradient_test.xml: unreadable result file" in line
                            for line in lines), lines)

    def test_a_result_without_test_cases_counts_as_failed(self):
        empty = self.results / "trpo_ros" / "gtest-block_threads_test.xml"
        cases = empty.read_text().count("<testcase ")
        empty.write_text('<?xml version="1.0"?>\n<testsuites tests="0"></testsuites>\n')
        code, lines = summary(self.results)
        self.assertEqual(lines[-1], f"{self.passed - cases} passed, 1 failed")
        self.assertIn("  FAILED gtest.block_threads_test: trpo_ros/gtest-block_threads_test.xml "
                      "holds no test case", lines)

    def test_catkins_placeholder_counts_once(self):
        gone = self.results / "trpo_ros" / "gtest-normalizer_test.xml"
        cases = gone.read_text().count("<testcase ")
        gone.unlink()
        # What catkin's run_tests.py writes when a test ran but left no result.
        (gone.parent / f"MISSING-{gone.name}").write_text(
            '<?xml version="1.0" encoding="UTF-8"?>\n<testsuite tests="1" failures="1">'
            '<testcase name="test_ran" classname="Results"><failure message="Unable to find '
            'test results"/></testcase></testsuite>\n')
        code, lines = summary(self.results)
        self.assertEqual(lines[-1], f"{self.passed - cases} passed, 1 failed")

    def test_a_missing_manifest_counts_as_failed(self):
        (self.results / test_manifest.MANIFEST).unlink()
        code, lines = summary(self.results)
        self.assertEqual(code, 1)
        self.assertEqual(lines[-1], f"{self.passed} passed, 1 failed")
        self.assertTrue(any("FAILED manifest: cannot read" in line for line in lines), lines)

    def test_every_suite_not_run_counts_as_failed(self):
        # The whole manifest of this tree with only the three gtests run: every other
        # suite (each rostest, the install test, each fuzz target, each sanitized gtest)
        # counts as failed.
        suites = test_manifest.suites(ROOT)
        test_manifest.write(self.results, suites, [])
        code, lines = summary(self.results)
        self.assertEqual(lines[-1], f"{self.passed} passed, {len(suites) - len(GTESTS)} failed")
        self.assertIn("  FAILED install: no result (install/install_test.xml is missing)", lines)


class Manifest(unittest.TestCase):
    def test_names_every_suite_of_the_tree(self):
        names = {name for name, _ in test_manifest.suites(ROOT)}
        for folder in ("core", "sim"):
            for source in (ROOT / "test" / folder).glob("*_test.cpp"):
                self.assertIn(f"gtest.{source.stem}", names)
                self.assertIn(f"sanitize.{source.stem}", names)
        for launch in (ROOT / "test" / "ros").glob("*.test"):
            self.assertIn(f"rostest.{launch.stem}", names)
        for target in (ROOT / "test" / "fuzz").glob("*_fuzz.cpp"):
            self.assertIn(f"fuzz.{target.stem}", names)
        self.assertIn("install", names)
        self.assertIn("rostest.build_checks", names)
        unsanitized = {name for name, _ in test_manifest.suites(ROOT, sanitize=False)}
        self.assertFalse(any(name.startswith("sanitize.") for name in unsanitized))
        self.assertEqual(test_manifest.unrun_files(ROOT), [])

    def test_a_test_file_no_suite_runs_is_reported(self):
        root = pathlib.Path(tempfile.mkdtemp(prefix="trpo_tree_"))
        self.addCleanup(shutil.rmtree, root, True)
        for folder in ("core", "sim", "ros", "fuzz"):
            (root / "test" / folder).mkdir(parents=True)
        files = {
            "test/core/mlp_test.cpp": "", "test/core/helper.cpp": "",
            "test/ros/node.test": '<launch><test test-name="n" pkg="trpo_ros" type="node_test.py"/></launch>',
            "test/ros/node_test.py": "", "test/ros/orphan_test.py": "",
            "test/ros/empty.test": "<launch></launch>", "test/ros/stray.cpp": "",
            "test/fuzz/reader_fuzz.cpp": "", "test/new_kind/thing_test.cpp": "",
        }
        for path, text in files.items():
            (root / path).parent.mkdir(parents=True, exist_ok=True)
            (root / path).write_text(text)
        problems = test_manifest.unrun_files(root)
        reported = sorted(problem.split(":")[0] for problem in problems)
        self.assertEqual(reported, ["test/core/helper.cpp", "test/new_kind/thing_test.cpp",
                                    "test/ros/empty.test", "test/ros/orphan_test.py",
                                    "test/ros/stray.cpp"], problems)
        # The count shows it: the manifest's own test case fails.
        results = root / "results"
        test_manifest.write(results, test_manifest.suites(root), problems)
        code, lines = summary(results)
        self.assertTrue(any("FAILED manifest.every_test_file_runs: 5 test files no suite runs"
                            in line for line in lines), lines)


class CoreIncludes(unittest.TestCase):
    def check(self, root):
        done = subprocess.run(["cmake", f"-DROOT={root}", "-P",
                               str(ROOT / "cmake" / "check_core_includes.cmake")],
                              capture_output=True, text=True, timeout=60)
        return done.returncode, " ".join((done.stdout + done.stderr).split())

    def test_this_tree_passes(self):
        code, output = self.check(ROOT)
        self.assertEqual(code, 0, output)

    def test_each_include_it_does_not_allow_fails(self):
        root = pathlib.Path(tempfile.mkdtemp(prefix="trpo_core_"))
        self.addCleanup(shutil.rmtree, root, True)
        (root / "src" / "core").mkdir(parents=True)
        (root / "include" / "trpo_ros" / "core").mkdir(parents=True)
        (root / "include" / "trpo_ros" / "core" / "policy.h").write_text("")
        allowed = ("#include <vector>\n#include <Eigen/Core>\n#include <unistd.h>\n"
                   '#include "trpo_ros/core/policy.h"\n')
        source = root / "src" / "core" / "policy.cpp"
        source.write_text(allowed)
        code, output = self.check(root)
        self.assertEqual(code, 0, output)
        for forbidden in ("#include <ros/ros.h>", "#include <mujoco/mujoco.h>",
                          "#include <boost/optional.hpp>", "#include <yaml-cpp/yaml.h>",
                          '#include "trpo_ros/sim/environment.h"', '#include "policy.h"',
                          '#include "trpo_ros/core/missing.h"', "#include <pthread.h>"):
            source.write_text(allowed + forbidden + "\n")
            code, output = self.check(root)
            self.assertNotEqual(code, 0, forbidden)
            self.assertIn(f"{source}: {forbidden}", output)


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", "build_checks", "__main__")  # every TestCase of this file
