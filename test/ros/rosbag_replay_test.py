#!/usr/bin/python3
"""rosbag record of a deploy run, rosbag play of its /joint_states into a fresh
controller: the same commands, bit for bit.

The deployed controller (/controller of deploy.launch, lockstep with the simulator)
answers every joint state with one command. The test records /joint_states and
/command with `rosbag record`, starts a second policy_node on the same policy file with
its topics remapped to /replay/..., plays the bag's /joint_states into it with
`rosbag play`, and compares the two command streams. Leading and trailing zero efforts
are the watchdog's (no joint state yet, or none any more) and are not compared; the
rest of the replayed stream must be a contiguous run of the recorded one covering every
replayed joint state but the first few, whose recorded commands may predate the
recorder's connection.
"""
import os
import pathlib
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import rosbag
import rosgraph
import rospy
import rostest
from std_msgs.msg import Float64MultiArray

RECORD_STATES = 200    # joint states of the deploy run to record (cart-pole: 50 Hz)
STARTUP_SLACK = 10     # replayed states whose recorded command may be missing


def strip_watchdog(commands):
    """Drops the leading and trailing zero-effort commands of the watchdog."""
    first = next((i for i, c in enumerate(commands) if any(c)), len(commands))
    last = next((i for i in range(len(commands) - 1, -1, -1) if any(commands[i])), -1)
    return commands[first:last + 1]


def stop(process, timeout=30.0):
    """SIGINT (rosbag record closes its bag), then SIGKILL."""
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()


class RosbagReplay(unittest.TestCase):
    def test_replay_gives_the_same_commands(self):
        rospy.init_node("rosbag_replay_test")
        policy = rospy.get_param("~policy")
        folder = pathlib.Path(tempfile.mkdtemp(prefix="trpo_rosbag_"))
        self.addCleanup(shutil.rmtree, folder, True)
        bag_path = folder / "deploy.bag"

        seen = []
        rospy.Subscriber("/joint_states", rospy.AnyMsg, lambda m: seen.append(1), queue_size=1000)
        record = subprocess.Popen(
            ["rosbag", "record", "-O", str(bag_path), "/joint_states", "/command"],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, process_group=0)
        # Once the recorder subscribes both topics, until it has seen enough states (this
        # subscriber counts them too); lockstep deploy runs slower than real time on a
        # loaded machine.
        master = rosgraph.Master("/rosbag_replay_test")

        def recording():
            _, subscribers, _ = master.getSystemState()
            recorders = [set(n for n in nodes if n.startswith("/record"))
                         for topic, nodes in subscribers if topic in ("/joint_states", "/command")]
            return len(recorders) == 2 and all(recorders)
        deadline = time.time() + 60
        while not recording() and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(recording(), "rosbag record never subscribed /joint_states and /command")
        time.sleep(0.5)  # its connections to the publishers
        count = len(seen)
        deadline = time.time() + 120
        while len(seen) < count + RECORD_STATES and time.time() < deadline:
            time.sleep(0.2)
        stop(record)
        out = record.stdout.read().decode()
        self.assertTrue(bag_path.is_file(), f"rosbag record wrote no {bag_path}:\n{out}")

        with rosbag.Bag(str(bag_path)) as bag:
            states = [m for _, m, _ in bag.read_messages(topics=["/joint_states"])]
            recorded = [tuple(m.data) for _, m, _ in bag.read_messages(topics=["/command"])]
        self.assertGreaterEqual(len(states), RECORD_STATES // 2,
                                f"rosbag record kept {len(states)} joint states of "
                                f"{len(seen) - count}")
        recorded = strip_watchdog(recorded)

        replayed = []
        rospy.Subscriber("/replay/command", Float64MultiArray,
                         lambda m: replayed.append(tuple(m.data)), queue_size=1000)
        controller = subprocess.Popen(
            ["rosrun", "trpo_ros", "policy_node", "__name:=replay_controller",
             f"_policy:={policy}",
             "joint_states:=/replay/joint_states", "command:=/replay/command"],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, process_group=0)
        try:
            deadline = time.time() + 60
            while not replayed and time.time() < deadline:
                time.sleep(0.1)  # the watchdog's zero efforts: connected, policy loaded
            self.assertTrue(replayed, "the fresh controller never commanded")
            play = subprocess.run(
                ["rosbag", "play", "--wait-for-subscribers", str(bag_path),
                 "/joint_states:=/replay/joint_states", "--topics", "/joint_states"],
                capture_output=True, text=True, timeout=120)
            self.assertEqual(play.returncode, 0, f"rosbag play failed:\n{play.stdout}{play.stderr}")
            time.sleep(2.0)  # the last answers arrive; then only watchdog zeros follow
        finally:
            stop(controller)
        replayed = strip_watchdog(list(replayed))

        self.assertGreaterEqual(len(replayed), len(states) - STARTUP_SLACK,
                                f"{len(replayed)} commands answered {len(states)} replayed states")
        # The replayed stream, minus what the recorder missed at the start, is a
        # contiguous run of the recorded one: find where its first command sits.
        for skip in range(STARTUP_SLACK + 1):
            head = replayed[skip]
            starts = [i for i, c in enumerate(recorded) if c == head]
            for start in starts:
                n = min(len(replayed) - skip, len(recorded) - start)
                if n >= len(states) - STARTUP_SLACK and \
                        replayed[skip:skip + n] == recorded[start:start + n]:
                    print(f"{len(states)} joint states recorded; {n} replayed commands equal "
                          f"to recorded ones {start}..{start + n - 1} (first {skip} not compared)")
                    return
        self.fail(f"the fresh controller's {len(replayed)} commands are not the deployed "
                  f"controller's {len(recorded)}: first replayed {replayed[:3]}, "
                  f"first recorded {recorded[:3]}")


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", "rosbag_replay", RosbagReplay)
