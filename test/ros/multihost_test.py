#!/usr/bin/python3
"""Across hosts: rollout nodes on a second host feed a learner on the first.

The two hosts are network namespaces this test creates, joined by a veth pair with
addresses in a private /30; nothing else is attached to them, so traffic goes only
between the test's own namespaces. Host A runs a ROS master and /learner (ROS_IP of
A); host B runs /rollout_0 and /rollout_1 (ROS_IP of B, ROS_MASTER_URI on A), exactly
as a second machine would. /learner/update must succeed with batches from B. The
namespaces (and the veth pair with them) are removed afterwards, also on failure.
Needs root (ip netns); it skips with a message otherwise.
"""
import os
import pathlib
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import rostest
from catkin.find_in_workspaces import find_in_workspaces

PACKAGE = pathlib.Path(__file__).resolve().parents[2]
TAG = str(os.getpid() % 100000)
NS_A, NS_B = f"trpo_mh_a_{TAG}", f"trpo_mh_b_{TAG}"
VETH_A, VETH_B = f"trpo{TAG}a", f"trpo{TAG}b"
# A private /30 that exists only inside the two namespaces.
ADDR_A, ADDR_B = "10.213.77.1", "10.213.77.2"
PORT = 11411
MASTER = f"http://{ADDR_A}:{PORT}"


def executable(name):
    """A node of this build (devel or install space)."""
    found = find_in_workspaces(search_dirs=["libexec"], project="trpo_ros", path=name,
                               first_match_only=True)
    if not found:
        raise RuntimeError(f"{name} is not built")
    return found[0]


def run(*args, check=True, timeout=60, **kwargs):
    return subprocess.run(list(args), check=check, timeout=timeout, capture_output=True,
                          text=True, **kwargs)


def host_env(address):
    """The environment of a process on host `address`: its own ROS_IP, A's master."""
    env = dict(os.environ)
    env.pop("ROS_HOSTNAME", None)  # it would win over ROS_IP
    env["ROS_IP"] = address
    env["ROS_MASTER_URI"] = MASTER
    return env


class MultiHost(unittest.TestCase):
    def setUp(self):
        if os.geteuid() != 0 or shutil.which("ip") is None:
            self.skipTest("needs root and iproute2 (ip netns) to create the second host")
        self.processes = []
        self.output = tempfile.mkdtemp(prefix="trpo_multihost_")
        self.addCleanup(shutil.rmtree, self.output, ignore_errors=True)
        self.addCleanup(self.remove_hosts)
        self.addCleanup(self.stop_processes)
        try:
            self.create_hosts()
        except subprocess.CalledProcessError as err:
            # Some roots (a chroot, a container without CAP_NET_ADMIN) cannot configure
            # namespaces: that says nothing about trpo_ros, so the test does not run there.
            self.skipTest(f"cannot create the second host on this machine: {err}: "
                          f"{(err.stderr or '').strip()}")

    def create_hosts(self):
        for ns in (NS_A, NS_B):
            run("ip", "netns", "add", ns)
        run("ip", "link", "add", VETH_A, "netns", NS_A, "type", "veth", "peer", "name", VETH_B,
            "netns", NS_B)
        for ns, veth, address in ((NS_A, VETH_A, ADDR_A), (NS_B, VETH_B, ADDR_B)):
            run("ip", "-n", ns, "addr", "add", f"{address}/30", "dev", veth)
            run("ip", "-n", ns, "link", "set", veth, "up")
            run("ip", "-n", ns, "link", "set", "lo", "up")

    def remove_hosts(self):
        for ns in (NS_A, NS_B):  # deleting a namespace deletes its end of the veth pair
            run("ip", "netns", "del", ns, check=False)

    def stop_processes(self):
        for process in reversed(self.processes):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        deadline = time.time() + 10
        for process in self.processes:
            try:
                process.wait(max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()

    def start(self, ns, address, *command):
        """A process on host `ns`, in a process group of its own (ours to stop)."""
        log = open(os.path.join(self.output, f"{len(self.processes)}.log"), "w")
        self.addCleanup(log.close)
        process = subprocess.Popen(["ip", "netns", "exec", ns] + list(command),
                                   env=host_env(address), stdout=log, stderr=subprocess.STDOUT,
                                   process_group=0)
        self.processes.append(process)
        return process

    def on(self, ns, address, *command, timeout=60):
        return run("ip", "netns", "exec", ns, *command, env=host_env(address), check=False,
                   timeout=timeout)

    def test_rollouts_on_a_second_host_feed_the_learner(self):
        # Each host has its loopback and its end of the pair, nothing else.
        for ns, veth in ((NS_A, VETH_A), (NS_B, VETH_B)):
            links = sorted(line.split()[0].split("@")[0]
                           for line in run("ip", "-n", ns, "-br", "link").stdout.splitlines())
            self.assertEqual(links, sorted(["lo", veth]))
        self.start(NS_A, ADDR_A, "rosmaster", "--core", "-p", str(PORT))
        deadline = time.time() + 30
        while self.on(NS_A, ADDR_A, "rosparam", "list", timeout=10).returncode != 0:
            self.assertLess(time.time(), deadline, "the master on host A did not start")
            time.sleep(0.3)

        config = str(PACKAGE / "config" / "cartpole.yaml")
        tasks = str(PACKAGE / "config" / "tasks")
        self.assertEqual(self.on(NS_A, ADDR_A, "rosparam", "load", config, "/learner").returncode, 0)
        self.start(NS_A, ADDR_A, executable("learner_node"), "__name:=learner",
                   "_task:=cartpole", f"_task_directory:={tasks}", "_workers:=2",
                   "_timeout:=20.0", f"_output:={self.output}/run")
        for worker in (0, 1):
            self.start(NS_B, ADDR_B, executable("rollout_node"), f"__name:=rollout_{worker}",
                       "_task:=cartpole",
                       f"_task_directory:={tasks}", f"_worker_id:={worker}", "_seed:=1")
        # Both workers registered from host B.
        deadline = time.time() + 30
        while True:
            info = [self.on(NS_A, ADDR_A, "rosnode", "info", f"/rollout_{w}", timeout=20)
                    for w in (0, 1)]
            if all(f"contacting node http://{ADDR_B}:" in i.stdout for i in info):
                break
            self.assertLess(time.time(), deadline, "rollout nodes on host B did not register")
            time.sleep(0.5)

        call = self.on(NS_A, ADDR_A, "rosservice", "call", "--wait", "/learner/update",
                       "iterations: 2", timeout=90)
        self.assertEqual(call.returncode, 0, call.stdout + call.stderr)
        self.assertIn("success: True", call.stdout, call.stdout)
        self.assertIn("2 iterations done: policy version 2", call.stdout, call.stdout)
        self.assertIn("8000 environment steps", call.stdout, call.stdout)
        rows = (pathlib.Path(self.output) / "run" / "progress.csv").read_text().splitlines()
        self.assertEqual([r.split(",")[0] for r in rows[1:]], ["1", "2"])


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", "multihost", MultiHost)
