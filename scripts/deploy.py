#!/usr/bin/python3
"""./trpo deploy: runs a saved policy as the controller of the simulator node
(launch/deploy.launch), printing each episode's return, until Ctrl-C or --episodes."""
import argparse
import os
import pathlib
import signal
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import launch_process  # noqa: E402


def main(argv):
    p = argparse.ArgumentParser(prog="./trpo deploy", description=__doc__)
    p.add_argument("--policy", required=True, help="policy file written by training")
    p.add_argument("--task", help="task (default: the one recorded in the policy file)")
    p.add_argument("--task-file", default="", help="the policy's task file, for a task that is "
                   "not built in")
    p.add_argument("--rviz", action="store_true", help="show the robot in rviz")
    p.add_argument("--realtime-factor", type=float, default=1.0,
                   help="simulated seconds per wall second (default 1)")
    p.add_argument("--episodes", type=int, default=0, help="stop after N episodes (0: never)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the simulator's reset noise (default 0)")
    args = p.parse_args(argv)

    policy = pathlib.Path(args.policy).resolve()
    if not policy.is_file():
        launch_process.fail(f"policy file not found: {policy}")
    recorded = launch_process.policy_task(policy)
    task = args.task or recorded
    if args.task_file:
        args.task_file = str(pathlib.Path(args.task_file).resolve())
        task = args.task or launch_process.task_file_name(args.task_file)
    elif task not in launch_process.known_tasks():
        launch_process.fail(f"unknown task '{task}'; known tasks: {', '.join(launch_process.known_tasks())} "
                    "(or give --task-file)")
    if task != recorded:
        launch_process.fail(f"{policy.name} is a policy for task '{recorded}', not '{task}'")
    if args.realtime_factor < 0:
        launch_process.fail("--realtime-factor must be >= 0")
    if args.episodes < 0 or args.seed < 0:
        launch_process.fail("--episodes and --seed must be >= 0")

    # A user's own master (ROS_MASTER_URI) is used, so rviz or a robot can join.
    env = dict(os.environ)
    print(f"deploying {policy} on {task} (Ctrl-C stops)", flush=True)
    launch_process.stop_on_signals()
    try:
        launch_process.deploy(task, policy, env, sys.stdout, episodes=args.episodes,
                              rviz=args.rviz, realtime_factor=args.realtime_factor,
                              seed=args.seed, task_file=args.task_file,
                              on_return=lambda n, r: print(f"episode {n}: return {r:.2f}", flush=True))
    except KeyboardInterrupt as interrupt:
        # Ctrl-C is how a deploy without --episodes ends; another signal is a stop from outside.
        status = launch_process.exit_status(interrupt)
        return 0 if status == 128 + signal.SIGINT and not args.episodes else status
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
