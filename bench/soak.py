#!/usr/bin/python3
"""./trpo bench soak: training and a deployed controller together for a fixed time,
under abuse, on a private master. Not part of ./trpo test.

The graph: train.launch (cart-pole by default, auto, a large iteration budget, 3
workers) and, beside it, a simulator with the training-time controller following
/policy. Every --kill-every seconds a random rollout worker is killed with SIGKILL and
started again; every few seconds the soak republishes the latest /policy, and sends bad
messages: a batch of 1e300 values and a batch of another run on /trajectories, a
policy with NaN on /policy, a joint state naming an unknown joint, a command of the
wrong size. At the start (after the first iteration) and at the end it reads the
resident memory (VmRSS) and open file descriptors of the learner, the controller and
the simulator, and the mean return of the first and last iterations; the end state
must still learn (a later return above the first).

Usage: ./trpo bench soak [--seconds N] [--task T] [--workers N] [--kill-every S] [--out DIR]
Last line: BENCH soak key=value ...
"""
import argparse
import contextlib
import os
import pathlib
import random
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
import launch_process  # noqa: E402

CONTROLLER_LAUNCH = """<launch>
  <include file="$(find trpo_ros)/launch/sim.launch"><arg name="task" value="{task}"/></include>
  <node pkg="trpo_ros" type="policy_node" name="controller" output="screen">
  </node>
</launch>
"""


def proc_stats(pid):
    """(VmRSS in kB, open file descriptors) of a process."""
    rss = 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
    return rss, len(os.listdir(f"/proc/{pid}/fd"))


def node_pids(launches):
    """Node name -> pid for the processes the launches started (from their command lines)."""
    pids = {}
    for launch in launches:
        # A worker started again with rosrun is the launched process itself.
        for pid in [launch.pid] + launch_process.descendants(launch.pid):
            try:
                with open(f"/proc/{pid}/cmdline", "rb") as f:
                    args = f.read().decode(errors="replace").split("\0")
            except OSError:
                continue
            for arg in args:
                if arg.startswith("__name:="):
                    pids[arg[len("__name:="):]] = pid
    return pids


def returns(progress):
    return [float(r["mean_return"]) for r in launch_process.read_csv(progress)]


def main(argv):
    p = argparse.ArgumentParser(prog="./trpo bench soak", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=900.0)
    p.add_argument("--task", default="cartpole")
    p.add_argument("--workers", type=int, default=3)
    p.add_argument("--kill-every", type=float, default=30.0)
    p.add_argument("--out", help="run folder (default: a temporary one)")
    args = p.parse_args(argv)

    import rospy
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from trpo_ros.msg import PolicyParams, SampleRequest, TrajectoryBatch

    out = pathlib.Path(args.out or tempfile.mkdtemp(prefix="trpo_soak_"))
    out.mkdir(parents=True, exist_ok=True)
    env = launch_process.private_master_env()
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    launch_process.stop_on_signals()
    launches = []
    rng = random.Random(1)
    # Every launch is stopped when the block ends, the last started first.
    with open(out / "soak.log", "w") as log, contextlib.ExitStack() as stack:
        def launch(command):
            launches.append(stack.enter_context(launch_process.Launch(
                command, env=env, stdout=log, stderr=subprocess.STDOUT)))
            return launches[-1]

        train = launch(["roslaunch", "trpo_ros", "train.launch", f"task:={args.task}",
                        "auto:=true", "iterations:=1000000", f"workers:={args.workers}",
                        f"output:={out / 'train'}"])
        deadline = time.time() + 60
        import rosgraph
        while not rosgraph.is_master_online(env["ROS_MASTER_URI"]):
            if time.time() > deadline or train.poll() is not None:
                launch_process.fail(f"train.launch did not start; see {out / 'soak.log'}")
            time.sleep(0.2)
        launch_file = out / "controller.launch"
        launch_file.write_text(CONTROLLER_LAUNCH.format(task=args.task))
        launch(["roslaunch", str(launch_file)])
        rospy.init_node("trpo_soak", anonymous=True, disable_signals=True)
        latest = {}
        rospy.Subscriber("/policy", PolicyParams, lambda m: latest.update(policy=m))
        rospy.Subscriber("/learner/sample_request", SampleRequest, lambda m: latest.update(request=m))
        policy_pub = rospy.Publisher("/policy", PolicyParams, queue_size=1, latch=True)
        batch_pub = rospy.Publisher("/trajectories", TrajectoryBatch, queue_size=4)
        joints_pub = rospy.Publisher("/joint_states", JointState, queue_size=4)
        command_pub = rospy.Publisher("/command", Float64MultiArray, queue_size=4)
        progress = out / "train" / "progress.csv"
        while len(returns(progress)) < 1:
            if train.poll() is not None:
                launch_process.fail(f"training ended early; see {out / 'soak.log'}")
            time.sleep(0.5)
        time.sleep(2.0)
        watched = ["learner", "controller", "simulator"]
        pids = node_pids(launches)
        start_stats = {n: proc_stats(pids[n]) for n in watched}
        start = time.time()
        next_kill = start + args.kill_every
        kills = bad = republished = 0
        while time.time() - start < args.seconds:
            if train.poll() is not None:
                launch_process.fail(f"training ended during the soak; see {out / 'soak.log'}")
            if time.time() >= next_kill:
                worker = f"rollout_{rng.randrange(args.workers)}"
                pid = node_pids(launches).get(worker)
                if pid:
                    os.kill(pid, signal.SIGKILL)
                    kills += 1
                    time.sleep(1.0)
                    # Its parameters stay on the master: the same node starts again.
                    launch(["rosrun", "trpo_ros", "rollout_node", f"__name:={worker}"])
                next_kill += args.kill_every
            if "policy" in latest:
                policy_pub.publish(latest["policy"])
                republished += 1
                broken = latest["policy"]
                broken.obs_mean = [float("nan")] * len(broken.obs_mean)
                policy_pub.publish(broken)
                policy_pub.publish(latest["policy"])
            request = latest.get("request")
            if request is not None and request.mode:
                n = 100
                batch = TrajectoryBatch(policy_version=request.policy_version,
                                        request_id=request.request_id, run_id=request.run_id,
                                        worker="/soak_rogue", task=args.task, observation_size=4,
                                        action_size=1, distribution_size=2, num_steps=n,
                                        observations=[1e300] * (4 * n), actions=[1e300] * n,
                                        rewards=[1e300] * n, distributions=[0.0] * (2 * n),
                                        segment_ends=[n], segment_terminal=[0],
                                        final_observations=[1e300] * 4)
                batch_pub.publish(batch)
                batch.worker, batch.run_id = "/soak_stale", "an-earlier-run"
                batch.observations, batch.actions, batch.rewards = [0.0] * (4 * n), [0.0] * n, [1.0] * n
                batch.final_observations = [0.0] * 4
                batch_pub.publish(batch)
            joints_pub.publish(JointState(name=["no_such_joint"], position=[0.0], velocity=[0.0]))
            command_pub.publish(Float64MultiArray(data=[0.0] * 7))
            bad += 5
            time.sleep(2.0)
        pids = node_pids(launches)
        end_stats = {n: proc_stats(pids[n]) for n in watched}
        rows = returns(progress)
    first, last = rows[0], max(rows[-5:])
    print(f"soak: {args.seconds:.0f} s, {len(rows)} iterations, {kills} worker kills, "
          f"{republished} policy republishes, {bad} bad messages; run folder {out}")
    print(f"{'node':<12}{'RSS start kB':>14}{'RSS end kB':>12}{'ratio':>8}{'fds start':>11}{'fds end':>9}")
    for n in watched:
        (r0, f0), (r1, f1) = start_stats[n], end_stats[n]
        print(f"{n:<12}{r0:>14}{r1:>12}{r1 / r0:>8.2f}{f0:>11}{f1:>9}")
    print(f"mean return: first iteration {first:.1f}, best of the last 5 {last:.1f}")
    learns = last > first
    print("BENCH soak " + " ".join(
        [f"seconds={args.seconds:.0f}", f"iterations={len(rows)}", f"kills={kills}"]
        + [f"{n}_rss_kb={start_stats[n][0]}->{end_stats[n][0]}" for n in watched]
        + [f"{n}_fds={start_stats[n][1]}->{end_stats[n][1]}" for n in watched]
        + [f"return_first={first:.1f}", f"return_last={last:.1f}", f"learns={int(learns)}"]))
    return 0 if learns else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
