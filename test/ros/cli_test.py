#!/usr/bin/python3
"""One command line, documented: ./trpo and the launch files agree with each other.

- `./trpo CMD --help` prints help for every subcommand without setting anything up: run
  with TRPO_WS naming a folder that does not exist, that folder must stay absent.
- Every <arg> a launch file declares has doc=; every seed defaults to 0; the default
  output folder of train.launch names the seed (roslaunch's own loader resolves it).
- A setting out of its range stops training at start-up, naming the key and its value.
- Two rollout nodes through the graph train what trpo_experiment's workers=2 trains, bit
  for bit.
- trpo_experiment refuses --save-policy into a missing folder before it trains.
- The C++ tools and benchmarks refuse a bad argument before anything runs (exit 2),
  naming the option and the value.
- `./trpo bench learner` runs its 40 iterations at 2048 steps to the BENCH line.
- Resuming a checkpoint made with other settings is refused, naming each difference,
  unless --resume: three cart-pole runs of scripts/train.py in one output folder.
- An actuator without a control range stops training at start with the fix and a
  non-zero status; a task file trains with the training.yaml beside it, else with the
  hopper's settings, said plainly.
"""
import csv
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import roslaunch.config
import roslaunch.xmlloader
import rostest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]
LAUNCH = ROOT / "launch"
sys.path.insert(0, str(ROOT / "scripts"))
import paper_experiments  # noqa: E402  (flatten, text: a config as trpo_experiment's --param)


def train(out, *args, timeout=300):
    command = [sys.executable, str(ROOT / "scripts" / "train.py"), "--task", "cartpole",
               "--workers", "1", "--eval-episodes", "0", "--output", str(out), *args]
    done = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    return done.returncode, done.stdout + done.stderr


class CommandLine(unittest.TestCase):
    def test_help_without_setup(self):
        parent = pathlib.Path(tempfile.mkdtemp())
        self.addCleanup(shutil.rmtree, parent, True)
        workspace = parent / "never_built"
        env = dict(os.environ, TRPO_WS=str(workspace))
        for command in (["setup"], ["test"], ["env"], ["bench"], ["bench", "sampler"],
                        ["bench", "controller"], ["train"], ["deploy"], ["paper"], ["fuzz"]):
            for flag in ("--help", "-h"):
                done = subprocess.run([str(ROOT / "trpo"), *command, flag], env=env,
                                      capture_output=True, text=True, timeout=60)
                shown = " ".join(command + [flag])
                self.assertEqual(done.returncode, 0, f"./trpo {shown}: {done.stderr}")
                self.assertRegex(done.stdout, r"(?i)usage|\./trpo bench",
                                 f"./trpo {shown} printed no help:\n{done.stdout}")
                self.assertFalse(workspace.exists(), f"./trpo {shown} set the workspace up")

    def test_launch_arguments_documented(self):
        for launch in sorted(LAUNCH.glob("*.launch")):
            for arg in ET.parse(launch).getroot().findall("arg"):
                if "value" in arg.attrib:
                    continue  # a constant, not an argument a user gives
                self.assertTrue(arg.get("doc"), f"{launch.name}: arg '{arg.get('name')}' has no doc=")
                if arg.get("name") == "seed":
                    self.assertEqual(arg.get("default"), "0",
                                     f"{launch.name}: seed defaults to {arg.get('default')}")

    def test_script_seeds_default_to_zero(self):
        for script in ("train", "deploy"):
            done = subprocess.run([sys.executable, str(ROOT / "scripts" / f"{script}.py"),
                                   "--help"], capture_output=True, text=True, timeout=60)
            text = " ".join(done.stdout.split())
            self.assertRegex(text, r"--seed SEED .*\(default 0\)", f"{script}.py --help:\n{done.stdout}")

    def test_default_output_names_the_seed(self):
        config = roslaunch.config.ROSLaunchConfig()
        roslaunch.xmlloader.XmlLoader().load(str(LAUNCH / "train.launch"), config,
                                             argv=["train.launch", "task:=cartpole", "seed:=5"],
                                             verbose=False)
        output = config.params["/learner/output"].value
        self.assertTrue(output.endswith("cartpole_single_path_s5"), output)
        self.assertEqual(config.params["/learner/seed"].value, 5)
        self.assertFalse(config.params["/learner/resume"].value)

    def test_resume_with_other_settings_is_refused(self):
        folder = pathlib.Path(tempfile.mkdtemp(prefix="trpo_cli_resume_"))
        self.addCleanup(shutil.rmtree, folder, True)
        out = folder / "run"
        status, text = train(out, "--seed", "0", "--iterations", "1")
        self.assertEqual(status, 0, text)
        checkpoint = (out / "checkpoint.bin").read_bytes()
        self.assertIn("seed: 0", (out / "settings.yaml").read_text())

        # Another seed and another config: refused, each difference named, nothing changed.
        config = folder / "cartpole_kl.yaml"
        config.write_text((ROOT / "config" / "cartpole.yaml").read_text().replace(
            "max_kl: 0.01 ", "max_kl: 0.02 "))
        status, text = train(out, "--seed", "1", "--iterations", "2", "--config", str(config))
        self.assertNotEqual(status, 0, text)
        self.assertIn("refusing to resume", text)
        self.assertIn("seed 0 (now 1)", text)
        self.assertIn("trpo/max_kl 0.01 (now 0.02)", text)
        self.assertEqual((out / "checkpoint.bin").read_bytes(), checkpoint)
        self.assertEqual(len((out / "progress.csv").read_text().splitlines()), 2)

        # The same settings resume without asking; other ones with --resume.
        status, text = train(out, "--seed", "0", "--iterations", "2")
        self.assertEqual(status, 0, text)
        self.assertEqual(len((out / "progress.csv").read_text().splitlines()), 3)
        status, text = train(out, "--seed", "1", "--iterations", "3", "--config", str(config),
                             "--resume")
        self.assertEqual(status, 0, text)
        self.assertEqual(len((out / "progress.csv").read_text().splitlines()), 4)
        self.assertIn("seed: 1", (out / "settings.yaml").read_text())

    def test_reward_normalization_at_start_and_on_resume(self):
        # A run folder from before the reward_normalization knobs existed (its
        # settings.yaml lacks them) resumes without asking while they are at their
        # defaults; switching them on for that checkpoint is refused by name, as is a
        # bad value at start-up.
        folder = pathlib.Path(tempfile.mkdtemp(prefix="trpo_cli_reward_"))
        self.addCleanup(shutil.rmtree, folder, True)
        out = folder / "run"
        status, text = train(out, "--seed", "0", "--iterations", "1")
        self.assertEqual(status, 0, text)
        settings = out / "settings.yaml"
        lines = settings.read_text().splitlines(keepends=True)
        self.assertTrue(any(line.startswith("reward_normalization/enabled: ") for line in lines))
        settings.write_text("".join(l for l in lines if not l.startswith("reward_normalization/")))
        status, text = train(out, "--seed", "0", "--iterations", "2")
        self.assertEqual(status, 0, text)
        self.assertEqual(len((out / "progress.csv").read_text().splitlines()), 3)

        base = (ROOT / "config" / "cartpole.yaml").read_text()
        self.assertIn("  enabled: false ", base)
        enabled = folder / "cartpole_rewards.yaml"
        enabled.write_text(base.replace("  enabled: false ", "  enabled: true "))
        checkpoint = (out / "checkpoint.bin").read_bytes()
        status, text = train(out, "--seed", "0", "--iterations", "3", "--config", str(enabled),
                             "--resume")
        self.assertNotEqual(status, 0, text)
        self.assertIn("trained without reward normalisation", text)
        self.assertEqual((out / "checkpoint.bin").read_bytes(), checkpoint)

        bad = folder / "cartpole_clip.yaml"
        bad.write_text(base.replace("  clip: 10.0 ", "  clip: 0.0 "))
        status, text = train(folder / "bad", "--iterations", "2", "--config", str(bad))
        self.assertNotEqual(status, 0, text)
        self.assertIn("~reward_normalization/clip must be > 0 and finite, got 0", text)
        self.assertFalse((folder / "bad" / "checkpoint.bin").exists())

    def test_bad_setting_is_refused_by_name(self):
        # At start-up, naming the key and its value; not after failed iterations.
        folder = pathlib.Path(tempfile.mkdtemp(prefix="trpo_cli_bad_setting_"))
        self.addCleanup(shutil.rmtree, folder, True)
        config = folder / "cartpole_threads.yaml"
        text = (ROOT / "config" / "cartpole.yaml").read_text()
        self.assertIn("fvp_threads: 1 ", text)
        config.write_text(text.replace("fvp_threads: 1 ", "fvp_threads: 0 "))
        status, text = train(folder / "run", "--iterations", "2", "--config", str(config))
        self.assertNotEqual(status, 0, text)
        self.assertIn("~trpo/fvp_threads must be in [1, 64], got 0", text)
        self.assertIn("training stopped after 0 of 2 iterations", text)
        self.assertFalse((folder / "run" / "checkpoint.bin").exists())

    def test_graph_trains_as_the_in_process_run(self):
        # Two rollout nodes through the ROS graph and trpo_experiment's two in-process
        # samplers (workers=2) train the same policy, bit for bit: the graph adds the
        # transport, not another algorithm (the learner orders the batches by worker).
        folder = pathlib.Path(tempfile.mkdtemp(prefix="trpo_cli_graph_"))
        self.addCleanup(shutil.rmtree, folder, True)
        status, text = train(folder / "graph", "--workers", "2", "--iterations", "3",
                             "--seed", "3")
        self.assertEqual(status, 0, text)

        config = yaml.safe_load((ROOT / "config" / "cartpole.yaml").read_text())
        params = [arg for key, value in paper_experiments.flatten(config).items()
                  for arg in ("--param", f"{key}={paper_experiments.text(value)}")]
        done = subprocess.run(["rosrun", "trpo_ros", "trpo_experiment", "--task", "cartpole",
                               "--algorithm", "single_path", "--seed", "3", "--iterations",
                               "3", "--eval-episodes", "1", "--out", str(folder / "inprocess"),
                               *params, "--param", "workers=2"],
                              capture_output=True, text=True, timeout=300)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)

        def learning(path):  # every column but the times
            with open(path, newline="") as f:
                rows = list(csv.DictReader(f))
            timing = {"wall_seconds", "sampling_seconds", "update_seconds", "eval_return"}
            return [{k: v for k, v in row.items() if k not in timing} for row in rows]

        graph = learning(folder / "graph" / "progress.csv")
        self.assertEqual(len(graph), 3)
        self.assertEqual(graph, learning(folder / "inprocess" / "progress.csv"))

    def test_save_policy_to_a_missing_folder_is_refused_before_training(self):
        folder = pathlib.Path(tempfile.mkdtemp(prefix="trpo_cli_save_"))
        self.addCleanup(shutil.rmtree, folder, True)
        done = subprocess.run(["rosrun", "trpo_ros", "trpo_experiment", "--task", "cartpole",
                               "--algorithm", "single_path", "--iterations", "500", "--out",
                               str(folder / "run"), "--save-policy",
                               str(folder / "missing" / "policy.trpo")],
                              capture_output=True, text=True, timeout=120)
        self.assertEqual(done.returncode, 2, done.stdout + done.stderr)
        self.assertIn(f"no folder {folder / 'missing'}", done.stderr)
        self.assertFalse((folder / "run" / "progress.csv.partial").exists())

    def test_bad_arguments_are_named_before_anything_runs(self):
        cases = [
            (["trpo_experiment", "--task", "cartpole", "--algorithm", "single_path", "--out",
              "/tmp/never_written", "--iterations", "1x"],
             "the argument ('1x') for option '--iterations' is invalid"),
            (["trpo_experiment", "--task", "cartpole", "--algorithm", "single_path", "--out",
              "/tmp/never_written", "--iteration", "3"], "unrecognised option '--iteration'"),
            (["vine_gradient_check", "--task", "hopper", "--batches", "1"],
             "--batches must be >= 2, got 1"),
            (["bench_train", "--workers", "0"], "--workers must be >= 1, got 0"),
            (["bench_train", "--seed", "-1x"], "for option '--seed' is invalid"),
            (["bench_learner", "--sizes", "2048,abc"], "'abc' in '2048,abc' is not one"),
            (["bench_update", "--sizes"], "the required argument for option '--sizes' is missing"),
        ]
        for command, message in cases:
            with self.subTest(command=command):
                done = subprocess.run(["rosrun", "trpo_ros", *command], capture_output=True,
                                      text=True, timeout=60)
                self.assertEqual(done.returncode, 2, done.stdout + done.stderr)
                self.assertIn(message, done.stderr)
                self.assertIn("usage", done.stderr)
        self.assertFalse(pathlib.Path("/tmp/never_written").exists())

    def test_bench_learner_keeps_its_batches_plausible(self):
        # The recorded batch is replayed for 40 iterations: its actions were the first
        # policy's, and the learner's screening rejected them once the policy had moved
        # (about iteration 20 on hopper), so the benchmark stopped.
        done = subprocess.run(["rosrun", "trpo_ros", "bench_learner", "--sizes", "2048",
                               "--iterations", "40"], capture_output=True, text=True,
                              timeout=600)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertRegex(done.stdout.strip().splitlines()[-1],
                         r"^BENCH learner batch_steps=2048 absorb_steps_per_s=\d+ update_s=")

    def test_actuator_without_a_range_stops_training_with_the_fix(self):
        # An MJCF motor with ctrllimited="false" in effort mode: refused when the task
        # loads, naming the actuator and the fix, and ./trpo train's status says it failed.
        folder = pathlib.Path(tempfile.mkdtemp(prefix="trpo_cli_unlimited_"))
        self.addCleanup(shutil.rmtree, folder, True)
        status, text = train(folder / "run", "--iterations", "1", "--task-file",
                             str(ROOT / "test" / "models" / "unlimited_arm_effort.yaml"))
        self.assertNotEqual(status, 0, text)
        self.assertIn("action.actuators[0]: actuator 'shoulder_motor' has no control range", text)
        self.assertIn("action.mode: position", text)
        self.assertNotIn("is not finite", text)

    def test_task_file_trains_with_the_training_yaml_beside_it(self):
        # Without one, the hopper's settings, said plainly; with one, that file.
        folder = pathlib.Path(tempfile.mkdtemp(prefix="trpo_cli_training_yaml_"))
        self.addCleanup(shutil.rmtree, folder, True)
        robot = folder / "robot"
        robot.mkdir()
        for name in ("unlimited_arm.yaml", "unlimited_arm.xml"):
            shutil.copy(ROOT / "test" / "models" / name, robot)
        task = str(robot / "unlimited_arm.yaml")
        status, text = train(folder / "hopper_settings", "--iterations", "1", "--task-file", task)
        self.assertEqual(status, 0, text)
        self.assertIn("training with the hopper's settings", text)
        self.assertIn(f"config {ROOT / 'config' / 'hopper.yaml'}", text)
        (robot / "training.yaml").write_text((ROOT / "config" / "cartpole.yaml").read_text())
        status, text = train(folder / "own_settings", "--iterations", "1", "--task-file", task)
        self.assertEqual(status, 0, text)
        self.assertIn(f"config {robot.resolve() / 'training.yaml'}", text)
        self.assertNotIn("hopper's settings", text)


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", "cli", CommandLine)
