#!/usr/bin/python3
"""trpo_evaluate (./trpo evaluate), on a cart-pole policy trained for a few iterations by
trpo_experiment:

- `./trpo evaluate --help` prints the usage without setting anything up;
- a grid of two sweeps writes robustness.csv (the nominal cell first, then each sweep's
  values but the nominal one) and robustness.png, and its last line names the worst cell,
  which is the CSV's lowest mean;
- the CSV is the same byte for byte on 1 and on 2 threads;
- an unknown key (the known ones listed), LOW > HIGH, N < 1, a missing --policy and a
  policy that is not for the task are refused with exit status 2 and the reason.
"""
import csv
import os
import pathlib
import shutil
import subprocess
import tempfile
import unittest

import rostest

ROOT = pathlib.Path(__file__).resolve().parents[2]
KEYS = ["mass_scale", "friction_scale", "motor_strength", "action_delay",
        "observation_noise", "push"]


def tool(name):
    return ["rosrun", "trpo_ros", name]


class Evaluate(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.folder = pathlib.Path(tempfile.mkdtemp())
        cls.policy = cls.folder / "policy.trpo"
        done = subprocess.run(
            [*tool("trpo_experiment"), "--task", "cartpole", "--algorithm", "single_path",
             "--iterations", "3", "--out", str(cls.folder / "train"),
             "--save-policy", str(cls.policy)], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stdout + done.stderr

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.folder, True)

    def evaluate(self, *args, timeout=120):
        done = subprocess.run([*tool("trpo_evaluate"), *args], capture_output=True, text=True,
                              timeout=timeout)
        return done.returncode, done.stdout, done.stderr

    def test_grid_writes_csv_and_picture_and_names_the_worst_cell(self):
        outputs = []
        for threads in ("1", "2"):
            out = self.folder / f"grid{threads}"
            status, stdout, stderr = self.evaluate(
                "--policy", str(self.policy), "--sweep", "mass_scale=0.5:1.5:3",
                "--sweep", "action_delay=0:0.04:3", "--episodes", "3", "--threads", threads,
                "--out", str(out))
            self.assertEqual(status, 0, stdout + stderr)
            self.assertTrue((out / "robustness.png").stat().st_size > 1000)
            outputs.append(((out / "robustness.csv").read_text(), stdout))
        self.assertEqual(outputs[0][0], outputs[1][0], "the thread count changed the numbers")
        with open(self.folder / "grid1" / "robustness.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([r["swept"] for r in rows],
                         ["nominal", "mass_scale", "mass_scale", "action_delay", "action_delay"])
        self.assertEqual([float(r["mass_scale"]) for r in rows], [1, 0.5, 1.5, 1, 1])
        self.assertEqual([float(r["action_delay"]) for r in rows], [0, 0, 0, 0.02, 0.04])
        self.assertTrue(all(r["episodes"] == "3" for r in rows))
        means = [float(r["mean_return"]) for r in rows]
        self.assertGreater(len(set(means)), 1, f"every world gave the same return: {means}")
        worst = min(range(len(rows)), key=lambda i: means[i])
        last = outputs[0][1].strip().splitlines()[-1]
        self.assertTrue(last.startswith(f"worst cell {worst}:"), last)
        self.assertIn(f"mean {means[worst]:.2f}", last)
        progress = [line for line in outputs[0][1].splitlines() if line.startswith("[")]
        self.assertEqual(len(progress), len(rows), outputs[0][1])

    def test_help_without_setup(self):
        workspace = self.folder / "never_built"
        for flag in ("--help", "-h"):
            done = subprocess.run([str(ROOT / "trpo"), "evaluate", flag], capture_output=True,
                                  text=True, timeout=60, env=dict(os.environ, TRPO_WS=str(workspace)))
            self.assertEqual(done.returncode, 0, done.stderr)
            self.assertIn("usage: ./trpo evaluate --policy FILE --sweep KEY=LOW:HIGH:N", done.stdout)
            self.assertFalse(workspace.exists(), "./trpo evaluate --help set the workspace up")

    def test_bad_arguments_are_refused_with_the_reason(self):
        cases = [
            (["--sweep", "mass=0.8:1.2:3"], "unknown key 'mass'; known: " + ", ".join(KEYS)),
            (["--sweep", "mass_scale=1.2:0.8:3"], "LOW > HIGH"),
            (["--sweep", "push=0:1:0"], "N must be an integer >= 1"),
            (["--sweep", "action_delay=-1:0:2"], "action_delay must be >= 0"),
            (["--episodes", "0", "--sweep", "push=0:1:2"], "--episodes must be an integer >= 1"),
            ([], "at least one --sweep"),
            (["--sweep", "push=0:1:2", "--task-file", str(ROOT / "config/tasks/hopper.yaml")],
             "trained on task cartpole"),
        ]
        for extra, reason in cases:
            status, stdout, stderr = self.evaluate("--policy", str(self.policy), *extra)
            self.assertEqual(status, 2, f"{extra}: {stdout}{stderr}")
            self.assertIn(reason, stderr, extra)
        status, _, stderr = self.evaluate("--sweep", "push=0:1:2")
        self.assertEqual(status, 2)
        self.assertIn("--policy FILE is required", stderr)
        self.assertFalse((self.folder / "robustness.csv").exists(), "a refused run wrote output")


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", "evaluate_cli", Evaluate)
