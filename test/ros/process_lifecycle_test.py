#!/usr/bin/python3
"""Fail-fast deploys and clean shutdown, as a user or a supervisor meets them.

- A policy file with one flipped byte, or truncated: `./trpo deploy --policy F` exits
  non-zero at once naming the file's problem; `roslaunch trpo_ros deploy.launch
  policy:=F` ends (its required controller exits with the problem) instead of waiting
  on /policy.
- `./trpo train` (SIGINT, SIGTERM, SIGHUP) and `./trpo deploy` (SIGTERM), once their
  graph runs: the command exits with 128 + the signal and no process it started (the
  roslaunch, its master, every node) is alive a few seconds later.
- launch_process.stop() signals nothing but the launch: after a launch that exited
  cleanly, a process that took over the pid of one of its nodes lives on; a launch
  that ignores SIGINT is killed with its nodes; a signal arriving while the launch
  starts stops it instead of leaving it running.
The scripts are run as ./trpo runs them (/usr/bin/python3 scripts/NAME.py) in this
test's built workspace.
"""
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import psutil
import rostest
from catkin.find_in_workspaces import find_in_workspaces

PACKAGE = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(PACKAGE / "scripts"))
import launch_process  # noqa: E402  (the scripts' process helpers)

# A stand-in for roslaunch: starts a node (`sleep 1000`) in a process group of its own,
# as roslaunch does, and writes its pid to argv[1]. On SIGINT it stops the node and
# exits 0; with argv[2] == "reuse" it first starts, detached, an unrelated process on
# the node's pid (`sleep 1001`, through ns_last_pid) and writes "PID reused" to argv[1];
# with argv[2] == "stubborn" it and its node ignore SIGINT.
LAUNCHER = r"""
import os, pathlib, signal, subprocess, sys, time
out, mode = pathlib.Path(sys.argv[1]), sys.argv[2]
if mode == "stubborn":
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # inherited by the node
node = subprocess.Popen(["sleep", "1000"], process_group=0)
def on_sigint(signum, frame):
    node.terminate()
    node.wait()
    if mode == "reuse":
        pathlib.Path("/proc/sys/kernel/ns_last_pid").write_text(str(node.pid - 1))
        other = subprocess.Popen(["sleep", "1001"], process_group=0)
        out.write_text(f"{other.pid} reused")
    sys.exit(0)
if mode != "stubborn":
    signal.signal(signal.SIGINT, on_sigint)
out.write_text(str(node.pid))
while True:
    time.sleep(1)
"""

# Runs as pid 1 of a private pid namespace (no other process takes pids there):
# a clean stop of LAUNCHER in "reuse" mode must leave the process on the reused pid alive.
REUSE = r"""
import os, pathlib, sys, time
sys.path.insert(0, sys.argv[1])
import launch_process
out = pathlib.Path(sys.argv[2])
with launch_process.Launch([sys.executable, "-c", sys.argv[3], str(out), "reuse"]):
    while not out.exists() or not out.read_text():
        time.sleep(0.05)
    node = int(out.read_text())
pid, what = out.read_text().split()
if int(pid) != node:
    sys.exit(f"setup: the unrelated process got pid {pid}, not the node's {node}")
time.sleep(1.0)  # a SIGKILL sent takes effect
state = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
cmdline = pathlib.Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
print("alive" if state not in "ZX" and cmdline[:2] == [b"sleep", b"1001"] else f"killed: {state}")
"""


def executable(name):
    found = find_in_workspaces(search_dirs=["libexec"], project="trpo_ros", path=name,
                               first_match_only=True)
    if not found:
        raise RuntimeError(f"{name} is not built")
    return found[0]


def alive(pids):
    """Those of `pids` still running (zombies count as gone)."""
    result = []
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            result.append(pid)
    return result


def command_line(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def wait_for(condition, timeout, step=0.2):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(step)
    return condition()


class ProcessLifecycle(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = pathlib.Path(tempfile.mkdtemp(prefix="trpo_lifecycle_"))
        helper = executable("bad_input_rostest")
        cls.good = cls.tmp / "good.trpo"
        cls.truncated = cls.tmp / "truncated.trpo"
        cls.flipped = cls.tmp / "flipped.trpo"
        subprocess.run([helper, "--write-policy", str(cls.good)], check=True, capture_output=True)
        subprocess.run([helper, "--write-truncated-policy", str(cls.truncated)], check=True,
                       capture_output=True)
        data = bytearray(cls.good.read_bytes())
        data[len(data) // 2] ^= 0x01  # one flipped bit in the middle of theta
        cls.flipped.write_bytes(bytes(data))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def script(self, name, *args, **kwargs):
        return subprocess.Popen(["/usr/bin/python3", str(PACKAGE / "scripts" / f"{name}.py")]
                                + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, **kwargs)

    def test_deploy_rejects_a_corrupted_policy_file_at_once(self):
        for path in (self.flipped, self.truncated):
            start = time.time()
            run = self.script("deploy", "--policy", str(path), "--episodes", "1")
            output, _ = run.communicate(timeout=60)
            self.assertNotEqual(run.returncode, 0, output)
            self.assertLess(time.time() - start, 10.0, output)
            self.assertIn(str(path), output)
            self.assertIn("checksum mismatch", output)
            self.assertNotIn("waiting for a policy", output)

    def test_deploy_prints_the_episodes_asked_for(self):
        # As fast as possible the simulator ends more episodes while the launch stops;
        # --episodes 2 prints two.
        run = self.script("deploy", "--policy", str(self.good), "--episodes", "2",
                          "--realtime-factor", "0")
        output, _ = run.communicate(timeout=120)
        self.assertEqual(run.returncode, 0, output)
        printed = [line for line in output.splitlines() if line.startswith("episode ")]
        self.assertEqual(len(printed), 2, output)
        self.assertTrue(printed[0].startswith("episode 1: return 500.00"), output)

    def test_deploy_launch_ends_on_a_corrupted_policy_file(self):
        for path, problem in ((self.flipped, "checksum mismatch"), (self.truncated, "truncated")):
            start = time.time()
            launch = subprocess.Popen(
                ["roslaunch", "trpo_ros", "deploy.launch", "task:=cartpole", f"policy:={path}"],
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                process_group=0)
            try:
                output, _ = launch.communicate(timeout=90)
            finally:
                launch_process.stop(launch)
            self.assertLess(time.time() - start, 90.0)
            self.assertIn("policy file rejected", output)
            self.assertIn(str(path), output)
            self.assertIn(problem, output)
            self.assertIn("REQUIRED process [controller", output)

    def stop_and_check(self, run, sig, ready, what):
        """Waits for `ready`, then sends `sig` to `run` and checks that it exits with
        128 + sig and leaves none of the processes it had started alive."""
        self.assertTrue(wait_for(ready, 120.0), f"{what} did not start")
        tree = launch_process.descendants(run.pid)
        names = " | ".join(command_line(pid) for pid in tree)
        self.assertTrue(any("roslaunch" in command_line(pid) for pid in tree), names)
        run.send_signal(sig)
        try:
            output, _ = run.communicate(timeout=45)
        except subprocess.TimeoutExpired:
            run.kill()
            output, _ = run.communicate()
            self.fail(f"{what} did not exit within 45 s of {sig.name}:\n{output}")
        self.assertEqual(run.returncode, 128 + sig, output)
        self.assertTrue(wait_for(lambda: not alive(tree), 5.0),
                        f"{what}: alive after {sig.name}: "
                        + " | ".join(command_line(pid) for pid in alive(tree)))

    def test_train_stops_its_graph_on_each_signal(self):
        for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
            out = self.tmp / f"train_{sig.name}"
            run = self.script("train", "--task", "cartpole", "--iterations", "100000",
                              "--workers", "2", "--out", str(out), "--eval-episodes", "0")
            self.stop_and_check(run, sig, lambda: len(launch_process.read_csv(out / "progress.csv")) > 0,
                                f"./trpo train ({sig.name})")

    def test_deploy_stops_its_graph_on_sigterm(self):
        run = self.script("deploy", "--policy", str(self.good))

        def running():
            names = [command_line(pid) for pid in launch_process.descendants(run.pid)]
            return (any("policy_node" in n for n in names)
                    and any("simulator_node" in n for n in names))
        self.stop_and_check(run, signal.SIGTERM, running, "./trpo deploy")

    def launcher(self, mode):
        """A Launch of LAUNCHER and the file it writes its node's pid to."""
        out = self.tmp / f"launcher_{mode}_{time.monotonic_ns()}"
        return launch_process.Launch([sys.executable, "-c", LAUNCHER, str(out), mode]), out

    @unittest.skipUnless(os.geteuid() == 0 and shutil.which("unshare"),
                         "needs root for a pid namespace and ns_last_pid")
    def test_stop_after_a_clean_exit_spares_a_reused_pid(self):
        # The pid reuse is made to happen (ns_last_pid, in a pid namespace of its own).
        done = subprocess.run(
            ["unshare", "--pid", "--fork", "--mount-proc", sys.executable, "-c", REUSE,
             str(PACKAGE / "scripts"), str(self.tmp / "reuse_pid"), LAUNCHER],
            capture_output=True, text=True, timeout=60)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
        self.assertEqual(done.stdout.strip(), "alive", done.stderr)

    def test_stop_kills_a_launch_that_ignores_sigint_and_its_nodes(self):
        launch, out = self.launcher("stubborn")
        start = time.time()
        with launch as process:
            self.assertTrue(wait_for(lambda: out.exists() and out.read_text(), 30.0))
            node = psutil.Process(int(out.read_text()))
            self.assertNotEqual(os.getpgid(node.pid), os.getpgid(process.pid))
            # Not stop(process)'s default 10 s: the test waits for the escalation.
            launch_process.stop(process, timeout=1.0)
        self.assertLess(time.time() - start, 30.0)
        self.assertIsNotNone(process.returncode)
        self.assertTrue(wait_for(lambda: not node.is_running() or node.status() == "zombie", 5.0),
                        f"the launch's node {node.pid} survived the stop")

    def test_a_signal_while_the_launch_starts_stops_it(self):
        started = []
        real = subprocess.Popen

        def popen_then_sigint(*args, **kwargs):
            process = real(*args, **kwargs)
            started.append(process)
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C right after the fork
            return process

        launch_process.subprocess.Popen = popen_then_sigint
        try:
            with self.assertRaises(KeyboardInterrupt):
                with launch_process.Launch(["sleep", "1000"]):
                    self.fail("the block ran although the launch was interrupted")
        finally:
            launch_process.subprocess.Popen = real
        self.assertEqual(len(started), 1)
        self.assertIsNotNone(started[0].returncode, "the interrupted launch is still running")


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", "process_lifecycle", ProcessLifecycle)
