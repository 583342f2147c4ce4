#!/usr/bin/python3
"""./trpo bench multihost: one learner fed by rollout nodes on two hosts, more nodes than
cores, as the README's "Rollout nodes on other machines" sets it up, against the same
nodes on one host, in one run.

The hosts are two network namespaces joined by a veth pair (scripts/netns_hosts.py, as
test/ros/multihost.test). Two trainings of the task's config with --batch-steps, each
on a fresh master on host A: first every rollout node on host A (`roslaunch trpo_ros
train.launch workers:=A+B`), then the README's split: host B runs `roslaunch trpo_ros
rollout_workers.launch index:=A count:=A+B`, started and registered first, and host A
`train.launch workers:=A` (the learner and A local nodes). Both hosts share this
machine's cores, so sampling is CPU-bound either way: what is measured is whether the
learner gets every batch in the time the physics needs, and loses none, across hosts as
on one.

Per iteration from the second on (the split run's first request goes to train.launch's
A workers; from then on to every worker that answered): progress.csv's
sampling_seconds (the learner waiting for its batch) against the physics time of the
batch (batch_steps / (raw MuJoCo steps per CPU second of one core, `./trpo bench
sampler`'s, the faster of before and after) / cores), its update_seconds, and the
requests the learner published for the version (recorded from /learner/sample_request
by `rostopic echo` on host A). Request 1 alone means every worker's batch came in whole
at the first asking; a request 2, 3, ... is a top-up (a batch lost, rejected or late: the
rest asked again); request 1 published again is a resend (resend_seconds without any
batch; harmless, each worker answers a request once). env_steps grows by batch_steps.

Usage: ./trpo bench multihost [--task T] [--workers-a A] [--workers-b B]
           [--batch-steps N] [--iterations K] [--out DIR]
Needs root (ip netns). Last line (the two-host run; one_host_sampling_s the other):
BENCH multihost task=<T> nodes=<A+B> cores=<n> batch_steps=<N> iterations=<K-1>
  top_ups=<n> resends=<n> lost_steps=<n> physics_s=<x> sampling_s=<x>
  one_host_sampling_s=<x> update_s=<x> wait_over_physics=<sampling/physics>
  two_over_one_host=<sampling/one_host_sampling> absorb_steps_per_s=<x>
"""
import argparse
import csv
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

import yaml

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
import launch_process  # noqa: E402
from netns_hosts import ADDR_A, ADDR_B, TwoHosts  # noqa: E402

PORT = 11412


def fail(message):
    print(f"bench multihost: {message}", file=sys.stderr)
    sys.exit(1)


def raw_steps_per_core(task):
    """Raw MuJoCo env steps per CPU second of one core (bench_sampler's raw_steps_per_s)."""
    from catkin.find_in_workspaces import find_in_workspaces
    found = find_in_workspaces(search_dirs=["libexec"], project="trpo_ros", path="bench_sampler",
                               first_match_only=True)
    if not found:
        fail("bench_sampler is not built")
    out = subprocess.run([found[0], "--task", task], capture_output=True, text=True, timeout=600)
    match = re.search(r"raw_steps_per_s=([0-9.]+)", out.stdout)
    if out.returncode != 0 or not match:
        fail(f"bench_sampler --task {task} failed: {out.stdout[-500:]}{out.stderr[-500:]}")
    return float(match.group(1))


def requests_per_version(echo_csv):
    """policy version -> [request id of each non-idle message on sample_request, in order]."""
    with open(echo_csv, newline="") as f:
        lines = f.read().splitlines()
    header = next((i for i, line in enumerate(lines) if line.startswith("%time")), len(lines))
    requests = {}
    for row in csv.DictReader(lines[header:]):
        if row.get("field.mode", "") != "":  # else an idle request
            requests.setdefault(int(row["field.policy_version"]), []).append(int(row["field.request_id"]))
    return requests


def run_graph(hosts, out, args, on_b):
    """One training of args.iterations iterations with `on_b` of the rollout nodes on host
    B (started and registered first) and the rest on A with the learner; the run's
    progress.csv rows and its requests per version. Logs go to out/NAME.log."""
    nodes = args.workers_a + args.workers_b
    on_a = nodes - on_b
    logs = []

    def start(ns, address, name, command):
        logs.append(open(out / f"{name}.log", "w"))
        return hosts.start(ns, address, command, logs[-1])

    try:
        hosts.create()
        start(hosts.ns_a, ADDR_A, "master", ["rosmaster", "--core", "-p", str(PORT)])
        if not hosts.wait_for_master():
            fail(f"the master on host A did not start; see {out / 'master.log'}")
        start(hosts.ns_a, ADDR_A, "requests",
              ["rostopic", "echo", "-p", "/learner/sample_request"])
        if on_b > 0:
            start(hosts.ns_b, ADDR_B, "host_b",
                  ["roslaunch", "trpo_ros", "rollout_workers.launch", f"task:={args.task}",
                   f"index:={on_a}", f"count:={nodes}", f"config:={out / 'config.yaml'}"])
            deadline = time.time() + 60
            while True:
                listed = hosts.on(hosts.ns_a, ADDR_A, "rosnode", "list", timeout=20).stdout.split()
                if all(f"/rollout_{w}" in listed for w in range(on_a, nodes)):
                    break
                if time.time() > deadline:
                    fail(f"host B's rollout nodes did not register; see {out / 'host_b.log'}")
                time.sleep(0.5)
        train = start(hosts.ns_a, ADDR_A, "host_a",
                      ["roslaunch", "trpo_ros", "train.launch", f"task:={args.task}",
                       f"workers:={on_a}", f"iterations:={args.iterations}",
                       f"config:={out / 'config.yaml'}", f"output:={out / 'run'}"])
        try:
            train.wait(timeout=120 + 60 * args.iterations)
        except subprocess.TimeoutExpired:
            fail(f"training did not end in time; see {out / 'host_a.log'}")
        time.sleep(1.0)  # the last request reaches the recorder
    finally:
        hosts.stop()
        hosts.remove()
        for log in logs:
            log.close()
    rows = launch_process.read_csv(out / "run" / "progress.csv")
    if len(rows) != args.iterations or train.returncode != 0:
        fail(f"{len(rows)} of {args.iterations} iterations in progress.csv, train.launch status "
             f"{train.returncode}; see {out / 'host_a.log'}")
    return rows, requests_per_version(out / "requests.log")


def summarise(label, rows, requests, batch_steps):
    """Per iteration from the second: requests, steps, sampling and update; the totals."""
    lost = top_ups = resends = 0
    sampling = update = 0.0
    previous = int(rows[0]["env_steps"])
    for row in rows[1:]:
        # The row's policy_version is the one after its update: sampled with the one before.
        asked = requests.get(int(row["policy_version"]) - 1, [])
        grown = int(row["env_steps"]) - previous
        previous = int(row["env_steps"])
        lost += max(0, batch_steps - grown)
        top_ups += max(0, len(set(asked)) - 1)
        resends += len(asked) - len(set(asked))
        sampling += float(row["sampling_seconds"])
        update += float(row["update_seconds"])
        print(f"{label} iteration {row['iteration']}: request ids {asked}, steps {grown}, "
              f"sampling {float(row['sampling_seconds']):.3f} s, update "
              f"{float(row['update_seconds']):.3f} s")
    n = len(rows) - 1
    wall = float(rows[-1]["wall_seconds"]) - float(rows[0]["wall_seconds"])
    absorbed = (int(rows[-1]["env_steps"]) - int(rows[0]["env_steps"])) / wall
    return dict(top_ups=top_ups, resends=resends, lost_steps=lost, sampling_s=sampling / n,
                update_s=update / n, absorb_steps_per_s=absorbed)


def main(argv):
    p = argparse.ArgumentParser(prog="./trpo bench multihost", description=__doc__.split("\n\n")[0])
    p.add_argument("--task", default="hopper")
    p.add_argument("--workers-a", type=int, default=2, help="rollout nodes on host A (with the learner)")
    p.add_argument("--workers-b", type=int, default=4, help="rollout nodes on host B")
    p.add_argument("--batch-steps", type=int, default=24000, help="environment steps per iteration")
    p.add_argument("--iterations", type=int, default=12, help="iterations (the first is not counted)")
    p.add_argument("--out", help="folder for logs and the runs (default: a temporary one, removed)")
    args = p.parse_args(argv)
    if args.workers_a < 1 or args.workers_b < 1 or args.batch_steps < 1 or args.iterations < 2:
        fail("--workers-a and --workers-b must be >= 1, --batch-steps >= 1, --iterations >= 2")
    if os.geteuid() != 0 or shutil.which("ip") is None:
        fail("needs root and iproute2 (ip netns) to create the second host")
    config_path = launch_process.CONFIG / f"{args.task}.yaml"
    if not config_path.is_file():
        fail(f"no config/{args.task}.yaml; known tasks: {' '.join(launch_process.known_tasks())}")

    keep = args.out is not None
    out = pathlib.Path(args.out or tempfile.mkdtemp(prefix="trpo_bench_multihost_"))
    nodes = args.workers_a + args.workers_b
    cores = os.cpu_count() or 1
    config = yaml.safe_load(config_path.read_text())
    config["batch_steps"] = args.batch_steps
    config["max_request_steps"] = max(int(config.get("max_request_steps", 0)), args.batch_steps)
    launch_process.stop_on_signals()
    os.environ["PYTHONUNBUFFERED"] = "1"  # the request recorder's lines reach its file as they come
    hosts = TwoHosts(str(os.getpid() % 100000), PORT)

    raw_before = raw_steps_per_core(args.task)
    results = {}
    for label, on_b in (("one host", 0), ("two hosts", args.workers_b)):
        folder = out / label.replace(" ", "_")
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "config.yaml").write_text(yaml.safe_dump(config))
        rows, requests = run_graph(hosts, folder, args, on_b)
        results[label] = summarise(label, rows, requests, args.batch_steps)
    raw = max(raw_before, raw_steps_per_core(args.task))
    physics = args.batch_steps / raw / cores
    if not keep:
        shutil.rmtree(out, ignore_errors=True)

    print(f"task {args.task}, {nodes} rollout nodes on {cores} cores, batch {args.batch_steps} "
          f"steps: physics {physics:.3f} s per batch ({raw:.0f} raw steps per CPU s per core); "
          f"load average now {' '.join(open('/proc/loadavg').read().split()[:3])}")
    for label, r in results.items():
        where = "all on host A" if label == "one host" else \
            f"{args.workers_a} on host A with the learner, {args.workers_b} on host B"
        print(f"{label} ({where}): top-ups {r['top_ups']}, resends {r['resends']}, steps lost "
              f"{r['lost_steps']}; sampling {r['sampling_s']:.3f} s ({r['sampling_s'] / physics:.2f}x "
              f"physics), update {r['update_s']:.3f} s, {r['absorb_steps_per_s']:.0f} steps/s")
    two, one = results["two hosts"], results["one host"]
    print(f"BENCH multihost task={args.task} nodes={nodes} cores={cores} "
          f"batch_steps={args.batch_steps} iterations={args.iterations - 1} "
          f"top_ups={two['top_ups']} resends={two['resends']} lost_steps={two['lost_steps']} "
          f"physics_s={physics:.3f} sampling_s={two['sampling_s']:.3f} "
          f"one_host_sampling_s={one['sampling_s']:.3f} update_s={two['update_s']:.3f} "
          f"wait_over_physics={two['sampling_s'] / physics:.3f} "
          f"two_over_one_host={two['sampling_s'] / one['sampling_s']:.3f} "
          f"absorb_steps_per_s={two['absorb_steps_per_s']:.0f}")


if __name__ == "__main__":
    main(sys.argv[1:])
