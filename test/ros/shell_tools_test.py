#!/usr/bin/python3
"""The ROS shell tools on every interface of the package, run as a user types them.

Each check runs rostopic, rosservice, rosmsg or rossrv as a subprocess against the graph
of shell_tools.test and fails with the tool's own output when it cannot decode a
message or call a service (for instance "Cannot load message class for
[sensor_msgs/JointState]" when the Python message packages are missing).
"""
import os
import pathlib
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import rosgraph
import rostest
import yaml

TIMEOUT = 60.0  # wall seconds for one tool; generous, the machine may be loaded


def run(command, timeout=TIMEOUT):
    """Runs a shell-tool command line; returns (exit status, stdout + stderr)."""
    try:
        done = subprocess.run(command, shell=True, capture_output=True, text=True,
                              timeout=timeout)
    except subprocess.TimeoutExpired as err:
        out = (err.stdout or b"").decode() if isinstance(err.stdout, bytes) else (err.stdout or "")
        return None, out + f"\n[timed out after {timeout:.0f} s]"
    return done.returncode, done.stdout + done.stderr


class Background:
    """A shell-tool command running while the test does something else."""

    def __init__(self, command):
        self.file = tempfile.TemporaryFile(mode="w+")
        self.process = subprocess.Popen(command, shell=True, stdout=self.file,
                                        stderr=subprocess.STDOUT, process_group=0)

    def finish(self, timeout=TIMEOUT, interrupt=False):
        """Waits for the command (or interrupts it like Ctrl-C); returns its output."""
        if interrupt:
            os.killpg(self.process.pid, signal.SIGINT)
        try:
            self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()
        self.file.seek(0)
        return self.file.read()


def subscribed(topic):
    """Whether some node subscribes `topic` (the background echo is connected)."""
    _, subscribers, _ = rosgraph.Master("/shell_tools_test").getSystemState()
    return any(name == topic and nodes for name, nodes in subscribers)


def wait_for(predicate, timeout=TIMEOUT):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if predicate():
            return True
        time.sleep(0.2)
    return predicate()


class ShellTools(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        # Every node of the graph offers its services (the rollout node's and the
        # learner's once the learner has built its first policy).
        master = rosgraph.Master("/shell_tools_test")
        for service in ("/simulator/reset", "/rollout_0/rollout_from_state",
                        "/learner/update", "/learner/save_policy"):
            def offered():
                _, _, services = master.getSystemState()
                return any(name == service for name, _ in services)
            assert wait_for(offered), f"{service} was never offered"

    def assertTool(self, command, *expected):
        """The command exits 0 and its output holds every expected string."""
        status, out = run(command)
        self.assertEqual(status, 0, f"`{command}` failed:\n{out}")
        for text in expected:
            self.assertIn(text, out, f"`{command}` printed no '{text}':\n{out}")
        return out

    def echoOnce(self, topic, *expected):
        return self.assertTool(f"rostopic echo -n 1 {topic}", *expected)

    # Topics the graph publishes continuously or latched.
    def test_joint_states(self):
        self.echoOnce("/joint_states", "name:", "- cart_joint", "position: [", "velocity: [", "effort: [")

    def test_command(self):
        self.echoOnce("/command", "data: [")

    def test_policy(self):
        self.echoOnce("/policy", 'task: "cartpole"', "theta: [", "joint_names:", "- pole_joint")

    def test_sample_request(self):
        self.echoOnce("/learner/sample_request", "policy_version:", "mode:")

    def test_clock(self):
        self.echoOnce("/clock", "clock:", "secs:")

    def test_tf(self):
        self.echoOnce("/tf", "transforms:", "child_frame_id:", "rotation:")

    def test_hz(self):
        tool = Background("rostopic hz /joint_states")
        time.sleep(6.0)
        out = tool.finish(interrupt=True)
        self.assertIn("average rate:", out, f"rostopic hz /joint_states:\n{out}")

    def test_pub(self):
        # One effort per cart-pole actuator; rostopic pub -1 latches it, then exits.
        self.assertTool('rostopic pub -1 /command std_msgs/Float64MultiArray "data: [0.0]"')

    # Topics written by a training iteration: echo waits while /learner/update runs it.
    def test_trajectories_and_stats(self):
        stats = Background("rostopic echo -n 1 /learner/stats")
        batch = Background("rostopic echo -n 1 /trajectories")
        self.assertTrue(wait_for(lambda: subscribed("/learner/stats") and
                                 subscribed("/trajectories")), "rostopic echo never subscribed")
        self.assertTool('rosservice call /learner/update "iterations: 1"', "success: True",
                        "stats:", "kl:")
        out = batch.finish()
        for text in ("worker:", "observations: [", "segment_ends: ["):
            self.assertIn(text, out, f"rostopic echo /trajectories:\n{out[:2000]}")
        out = stats.finish()
        for text in ("iteration:", "mean_return:", "step_accepted:"):
            self.assertIn(text, out, f"rostopic echo /learner/stats:\n{out}")

    # Services of each node.
    def test_simulator_services(self):
        self.assertTool("rosservice call /simulator/reset", "success: True")
        self.assertTool('rosservice call /simulator/pause "data: true"', "success: True")
        try:
            self.assertTool('rosservice call /simulator/step "steps: 3"', "state:", "qpos: [")
            state = self.assertTool("rosservice call /simulator/get_state", "state:",
                                    'task: "cartpole"', "rng_state: [")
            # The reply of get_state is the request of set_state, as a user would paste it.
            self.assertTool(f"rosservice call /simulator/set_state '{state.strip()}'",
                            "success: True")
        finally:
            self.assertTool('rosservice call /simulator/pause "data: false"', "success: True")

    def test_rollout_from_state(self):
        state = yaml.safe_load(self.assertTool("rosservice call /simulator/get_state"))["state"]
        request = yaml.safe_dump({"state": state, "k": 2, "horizon": 5, "seed": 1},
                                 default_flow_style=True, width=1 << 20)
        self.assertTool(f"rosservice call /rollout_0/rollout_from_state '{request.strip()}'",
                        "success: True", "actions: [", "q: [")

    def test_learner_services(self):
        self.assertTool('rosservice call /learner/update "iterations: 1"', "success: True")
        folder = pathlib.Path(tempfile.mkdtemp())
        self.addCleanup(shutil.rmtree, folder, True)
        path = folder / "saved.trpo"
        self.assertTool(f'rosservice call /learner/save_policy "path: {path}"', "success: True")
        self.assertTrue(path.is_file(), f"save_policy wrote no {path}")

    # Message and service definitions.
    def test_definitions(self):
        for msg in ("PolicyParams", "SampleRequest", "SimState", "TrainingStats",
                    "TrajectoryBatch"):
            self.assertTool(f"rosmsg show trpo_ros/{msg}")
        for srv in ("GetState", "RolloutFromState", "SavePolicy", "SetState", "Step", "Update"):
            self.assertTool(f"rossrv show trpo_ros/{srv}", "---")
        self.assertTool("rosmsg show sensor_msgs/JointState", "string[] name")
        self.assertTool("rosservice type /simulator/pause", "std_srvs/SetBool")
        self.assertTool("rostopic type /command", "std_msgs/Float64MultiArray")


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", "shell_tools", ShellTools)
