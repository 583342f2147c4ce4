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


# The simulator's stand-in parameters (simulator_node ~NAME): name, unit, meaning.
STAND_IN = [
    ("mass_scale", "x, default 1", "every body's mass and inertia x this"),
    ("friction_scale", "x, default 1", "every geom's sliding friction x this"),
    ("motor_strength", "x, default 1", "every actuator's gear x this"),
    ("command_delay", "s, default 0", "latency before a command takes effect"),
    ("push", "m/s, default 0", "kicks of the robot's root body, U(-v, v) per horizontal axis "
     "every 2 s"),
    ("joint_state_delay", "s, default 0", "latency of the published joint states"),
    ("joint_position_noise", "rad or m, default 0", "U(-a, a) noise on each published joint "
     "position"),
    ("joint_velocity_noise", "rad/s or m/s, default 0", "U(-a, a) noise on each published joint "
     "velocity"),
]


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
    robot = p.add_argument_group(
        "stand-in robot", "the simulator as a robot that is not the model (README, Node API: "
        "simulator_node); the controller is unchanged")
    robot.add_argument("--robot-task-file", default="",
                       help="the simulator's own task file, e.g. the policy's task with fixed "
                       "randomization draws (default: the policy's task)")
    for name, unit, text in STAND_IN:
        robot.add_argument(f"--{name.replace('_', '-')}", type=float, default=None,
                           help=f"{text} ({unit})")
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
    launch_args = []
    if args.robot_task_file:
        robot_task_file = pathlib.Path(args.robot_task_file).resolve()
        if not robot_task_file.is_file():
            launch_process.fail(f"--robot-task-file: no file {robot_task_file}")
        launch_args.append(f"robot_task_file:={robot_task_file}")
    for name, _, _ in STAND_IN:
        value = getattr(args, name)
        if value is None:
            continue
        scale = name in ("mass_scale", "friction_scale", "motor_strength")
        if not (value > 0 if scale else value >= 0):
            launch_process.fail(f"--{name.replace('_', '-')} must be {'> 0' if scale else '>= 0'}, "
                        f"got {value}")
        launch_args.append(f"{name}:={value}")

    # A user's own master (ROS_MASTER_URI) is used, so rviz or a robot can join.
    env = dict(os.environ)
    print(f"deploying {policy} on {task} (Ctrl-C stops)", flush=True)
    launch_process.stop_on_signals()
    try:
        launch_process.deploy(task, policy, env, sys.stdout, episodes=args.episodes,
                              rviz=args.rviz, realtime_factor=args.realtime_factor,
                              seed=args.seed, task_file=args.task_file, launch_args=launch_args,
                              on_return=lambda n, r: print(f"episode {n}: return {r:.2f}", flush=True))
    except KeyboardInterrupt as interrupt:
        # Ctrl-C is how a deploy without --episodes ends; another signal is a stop from outside.
        status = launch_process.exit_status(interrupt)
        return 0 if status == 128 + signal.SIGINT and not args.episodes else status
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
