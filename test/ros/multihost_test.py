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
import subprocess
import sys
import tempfile
import time
import unittest

import rostest
from catkin.find_in_workspaces import find_in_workspaces

PACKAGE = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(PACKAGE / "scripts"))
from netns_hosts import ADDR_A, ADDR_B, TwoHosts, run  # noqa: E402

PORT = 11411


def executable(name):
    """A node of this build (devel or install space)."""
    found = find_in_workspaces(search_dirs=["libexec"], project="trpo_ros", path=name,
                               first_match_only=True)
    if not found:
        raise RuntimeError(f"{name} is not built")
    return found[0]


class MultiHost(unittest.TestCase):
    def setUp(self):
        if os.geteuid() != 0 or shutil.which("ip") is None:
            self.skipTest("needs root and iproute2 (ip netns) to create the second host")
        self.hosts = TwoHosts(str(os.getpid() % 100000), PORT)
        self.output = tempfile.mkdtemp(prefix="trpo_multihost_")
        self.addCleanup(shutil.rmtree, self.output, ignore_errors=True)
        self.addCleanup(self.hosts.remove)
        self.addCleanup(self.hosts.stop)
        try:
            self.hosts.create()
        except subprocess.CalledProcessError as err:
            # Some roots (a chroot, a container without CAP_NET_ADMIN) cannot configure
            # namespaces: that says nothing about trpo_ros, so the test does not run there.
            self.skipTest(f"cannot create the second host on this machine: {err}: "
                          f"{(err.stderr or '').strip()}")

    def start(self, ns, address, *command):
        log = open(os.path.join(self.output, f"{len(self.hosts.processes)}.log"), "w")
        self.addCleanup(log.close)
        return self.hosts.start(ns, address, command, log)

    def on(self, ns, address, *command, timeout=60):
        return self.hosts.on(ns, address, *command, timeout=timeout)

    def test_rollouts_on_a_second_host_feed_the_learner(self):
        # Each host has its loopback and its end of the pair, nothing else.
        NS_A, NS_B = self.hosts.ns_a, self.hosts.ns_b
        for ns, veth in ((NS_A, self.hosts.veth_a), (NS_B, self.hosts.veth_b)):
            links = sorted(line.split()[0].split("@")[0]
                           for line in run("ip", "-n", ns, "-br", "link").stdout.splitlines())
            self.assertEqual(links, sorted(["lo", veth]))
        self.start(NS_A, ADDR_A, "rosmaster", "--core", "-p", str(PORT))
        self.assertTrue(self.hosts.wait_for_master(), "the master on host A did not start")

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
