#!/usr/bin/python3
"""./trpo train: trains a policy through the ROS graph (launch/train.launch).

Prints one progress line per iteration, writes progress.csv, the policy file and
learning_curve.png into the output folder, then deploys the trained policy in the
simulator node for evaluation episodes and prints "evaluation return: <x>".
"""
import argparse
import datetime
import os
import pathlib
import subprocess
import sys
import time

import yaml

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import launch_process  # noqa: E402  (this folder's helpers)

ROOT = pathlib.Path(__file__).resolve().parent.parent


def parse_args(argv):
    p = argparse.ArgumentParser(prog="./trpo train", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="hopper", help="task name (default hopper); one of: "
                   + ", ".join(launch_process.known_tasks()))
    p.add_argument("--task-file", help="a task file (YAML, config/tasks.md) to train instead of "
                   "--task; the task is the name it declares")
    p.add_argument("--mode", default="single_path", choices=["single_path", "vine"])
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--steps", type=float, help="environment steps (default: the config's)")
    budget.add_argument("--iterations", type=int, help="TRPO iterations")
    p.add_argument("--workers", type=int, default=2, help="rollout nodes (default 2)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the policy, the value function and the workers' noise (default 0)")
    p.add_argument("--config", help="YAML parameter file (default: training.yaml beside "
                   "the task file, else config/<task>.yaml, else config/hopper.yaml)")
    p.add_argument("--output", "--out", dest="output",
                   help="output folder (default runs/<date>-<task>-<mode>-s<seed>); a checkpoint "
                        "in it is resumed if it was made with the same settings")
    p.add_argument("--resume", action="store_true",
                   help="resume the output folder's checkpoint even if it was made with other "
                        "settings (seed, task, mode, config)")
    p.add_argument("--rviz", action="store_true", help="watch the latest policy in rviz")
    p.add_argument("--eval-episodes", type=int, default=5,
                   help="evaluation episodes after training (default 5; 0 skips)")
    return p.parse_args(argv)


def check_args(args):
    """Stops with a clear message before anything starts."""
    if args.task_file:
        args.task_file = str(pathlib.Path(args.task_file).resolve())
        args.task = launch_process.task_file_name(args.task_file)
    else:
        args.task_file = ""
        tasks = launch_process.known_tasks()
        if args.task not in tasks:
            launch_process.fail(f"unknown task '{args.task}'; known tasks: {', '.join(tasks)} "
                        "(or give --task-file)")
    config = pathlib.Path(args.config) if args.config else launch_process.default_config(args.task, args.task_file)
    if not config.is_file():
        launch_process.fail(f"config file not found: {config}")
    try:
        params = yaml.safe_load(config.read_text()) or {}
    except yaml.YAMLError as err:
        launch_process.fail(f"config file {config} is not valid YAML: {err}")
    if not isinstance(params, dict):
        launch_process.fail(f"config file {config} must hold a mapping of parameters")
    if args.workers < 1:
        launch_process.fail("--workers must be at least 1")
    if args.steps is not None and args.steps <= 0 or args.iterations is not None and args.iterations <= 0:
        launch_process.fail("--steps and --iterations must be positive")
    out = pathlib.Path(args.output) if args.output else launch_process.RUNS / (
        f"{datetime.datetime.now():%Y%m%d-%H%M%S}-{args.task}-{args.mode}-s{args.seed}")
    launch_process.check_writable(out)
    return config.resolve(), params, out.resolve()


def iterations_for(args, params):
    if args.iterations:
        return args.iterations
    if args.mode == "single_path":
        batch = int(params.get("batch_steps", 0))
    else:  # simulator steps of one vine iteration: trunks, then every branch
        vine = params.get("vine", {})
        batch = (int(vine.get("trunks", 0)) * int(vine.get("trunk_length", 0))
                 + int(vine.get("q_values", 0)) * int(vine.get("rollout_length", 0)))
    if batch <= 0:
        launch_process.fail("the config gives no steps per iteration (batch_steps, or vine sizes); "
                    "give --iterations")
    steps = args.steps if args.steps else float(params.get("total_steps", 1e6))
    # Rounded, where the learner alone (and trpo_experiment --steps) rounds up: 1M steps of
    # 2048 are 488 iterations here and 489 there. The recorded ./trpo train results (hopper
    # seed 0: 3602.67) are 488 iterations.
    return max(1, int(round(steps / batch)))


def follow_progress(progress, launch, iterations, start):
    """Prints a line per new row of progress.csv until the launch exits."""
    printed = 0
    while True:
        rows = launch_process.read_csv(progress)
        for row in rows[printed:]:
            it = int(row["iteration"])
            elapsed = time.time() - start
            eta = elapsed / max(it, 1) * max(iterations - it, 0)
            print(f"iter {it:4d}/{iterations}  steps {int(float(row['env_steps'])):>9,d}  "
                  f"return {float(row['mean_return']):9.2f}  kl {float(row['kl']):.4f}  "
                  f"elapsed {launch_process.clock(elapsed)}  eta {launch_process.clock(eta)}", flush=True)
        printed = len(rows)
        if launch.poll() is not None:
            return printed
        time.sleep(0.5)


def main(argv):
    args = parse_args(argv)
    config, params, out = check_args(args)
    iterations = iterations_for(args, params)
    out.mkdir(parents=True, exist_ok=True)
    source = f" (task file {args.task_file})" if args.task_file else ""
    print(f"trpo train: task {args.task}{source}, mode {args.mode}, {iterations} iterations, "
          f"{args.workers} workers, seed {args.seed}, config {config}\n  output {out}", flush=True)
    env = launch_process.private_master_env()
    launch_args = [f"task:={args.task}", f"task_file:={args.task_file}", f"mode:={args.mode}",
                   f"workers:={args.workers}",
                   f"iterations:={iterations}", f"output:={out}", f"seed:={args.seed}",
                   f"config:={config}", f"rviz:={'true' if args.rviz else 'false'}", "auto:=true",
                   f"resume:={'true' if args.resume else 'false'}"]
    start = time.time()
    try:
        launch_process.stop_on_signals()
        # roslaunch starts its own master on the private port of ROS_MASTER_URI.
        with open(out / "train.log", "w") as log, launch_process.Launch(
                ["roslaunch", "trpo_ros", "train.launch"] + launch_args, env=env, stdout=log,
                stderr=subprocess.STDOUT) as launch:
            done = follow_progress(out / "progress.csv", launch, iterations, start)
    except KeyboardInterrupt as interrupt:
        print(f"\ninterrupted ({interrupt}): the training graph is stopped (the last "
              "checkpoint is kept)", flush=True)
        return launch_process.exit_status(interrupt)
    if launch.returncode != 0 or done < iterations:
        for line in launch_process.errors(out / "train.log"):
            print(line, file=sys.stderr)
        print(f"training stopped after {done} of {iterations} iterations "
              f"(roslaunch exit {launch.returncode}); see {out / 'train.log'}", file=sys.stderr)
        return 1
    print(f"trained in {launch_process.clock(time.time() - start)}")
    launch_process.plot_curve(out / "progress.csv", out / "learning_curve.png",
                              f"{args.task} ({args.mode}, seed {args.seed})")
    policy = launch_process.policy_file(out)
    print(f"wrote {out / 'progress.csv'}, {policy}, {out / 'learning_curve.png'}")
    if args.eval_episodes > 0:
        try:
            returns = launch_process.evaluate(args.task, policy, args.eval_episodes,
                                              out / "evaluate.log", task_file=args.task_file)
        except KeyboardInterrupt as interrupt:
            print(f"\ninterrupted ({interrupt}) during the evaluation", flush=True)
            return launch_process.exit_status(interrupt)
        mean = sum(returns) / len(returns)
        print(f"evaluation episodes: {', '.join(f'{r:.1f}' for r in returns)}")
        (out / "evaluation.txt").write_text(
            f"{mean:.6f} mean over {len(returns)} mean-action episodes: "
            + " ".join(f"{r:.6f}" for r in returns) + "\n")
        print(f"evaluation return: {mean:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
