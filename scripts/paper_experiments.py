#!/usr/bin/python3
"""./trpo paper [NAME...]: the TRPO paper's section 8.1 experiments, in-process.

    ./trpo paper                 every experiment below, in order
    ./trpo paper cartpole        one experiment (several names: several experiments)
    ./trpo paper --list          the experiments, their runs and budgets
    ./trpo paper --plot-only     redraw the pictures and tables from the runs on disk

An experiment is a task x algorithms x seeds x budget. Each run is one
`trpo_experiment` process (src/tools/trpo_experiment.cpp: the learner's Trainer and
samplers, no ROS) whose settings are config/<config>.yaml, flattened to the learner's
parameter names, plus the experiment's overrides below (the reduced budgets); nothing
here repeats a default of the config files. Runs write
docs/runs/paper/<experiment>/<label>-s<seed>/progress.csv (their logs go to
runs/paper/, git-ignored); a run whose progress.csv exists is complete
(trpo_experiment renames it into place only at the end) and is skipped, so an
interrupted `./trpo paper` resumes; a run that a trpo_experiment process on this machine
is writing (another `./trpo paper`) is left to it. At most --jobs runs at a time, under
nice.

Then, per experiment, docs/paper_<experiment>.png in the style of the paper's
Figure 4: the mean over seeds with a band of one standard deviation, one curve per
algorithm, against iterations (the paper's x-axis) and against environment steps.
The y value is eval_return, the same metric for every algorithm: the undiscounted
return of the current policy's mean action (TRPO: the trained policy; CEM/CMA-ES: the
search mean), averaged over 3 episodes (sim/experiment.h). For the natural gradient,
the step sizes are swept in factors of three and the best by final return is drawn (the
paper's choice); the table lists every step. Tables are printed as Markdown.
"""
import argparse
import concurrent.futures
import math
import os
import pathlib
import shlex
import statistics
import subprocess
import sys
import time

import yaml

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import plot_runs  # noqa: E402  (mean_std, interpolate)
import launch_process  # noqa: E402  (read_csv)
from experiment_params import flatten  # noqa: E402  (a config's knobs by name)

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS_RUNS = ROOT / "docs" / "runs" / "paper"
LOGS = ROOT / "runs" / "paper"
FINAL_ITERATIONS = 5  # evaluations averaged per seed for the final return (default)

# Natural-gradient fixed steps (1/lambda of eq. 17), factors of three.
def steps_of_three(low, high):
    return [3.0 ** k for k in range(low, high + 1)]


def natural_gradient_sweep(steps, seeds=None):
    return [(f"natural_gradient-{s:.4g}", "natural_gradient", {"trpo/natural_step_size": s},
             seeds) for s in steps]


# name -> task, config file, seeds, iterations (or steps), overrides, and the runs:
# (label, algorithm, overrides of that run[, seeds of that run if fewer]).
EXPERIMENTS = {
    # a. Cart-pole, the paper's linear policy (6 parameters), config/cartpole.yaml as is.
    "cartpole": dict(
        task="cartpole", config="cartpole.yaml", seeds=5, iterations=50, params={},
        runs=[("single_path", "single_path", {}), ("vine", "vine", {})]
        + natural_gradient_sweep(steps_of_three(-6, 0))
        + [("empirical_fisher", "empirical_fisher", {}), ("max_kl", "max_kl", {}),
           ("cem", "cem", {}), ("cma_es", "cma_es", {})]),
    # b. Swimmer (paper variant, 30 hidden units). Reduced: 10k steps per single-path
    # iteration (paper 50k); vine 8 x 1000 trunk steps and 250 Q-values of 50 steps
    # (paper 16 x 1000, 500); CEM / CMA-ES populations of 20 episodes (20k steps).
    "swimmer_paper": dict(
        task="swimmer_paper", config="swimmer_paper.yaml", seeds=5, iterations=50,
        params={"batch_steps": 10000, "vine/trunks": 8, "vine/q_values": 250},
        runs=[("single_path", "single_path", {}), ("vine", "vine", {}),
              ("cem", "cem", {"cem/population": 20}),
              ("cma_es", "cma_es", {"cma_es/population": 20})]
        + natural_gradient_sweep(steps_of_three(-3, 1))
        + [("empirical_fisher", "empirical_fisher", {})]),
    # c. Hopper and walker (paper variants, 50 hidden units). Reduced: 15k steps per
    # single-path iteration and 40 iterations (paper 1M x 200); vine 4 x 1000 trunk steps
    # and 250 Q-values of 100 steps (paper 16 x 1000, 2500); CEM population 20 episodes;
    # the natural gradient swept over steps 1/9 to 3 (on the swimmer, step 1 gives about
    # TRPO's KL of 0.01 per iteration; the KL grows as the step squared).
    "hopper_paper": dict(
        task="hopper_paper", config="hopper_paper.yaml", seeds=5, iterations=40,
        params={"batch_steps": 15000, "vine/trunks": 4, "vine/q_values": 250},
        runs=[("single_path", "single_path", {}), ("vine", "vine", {})]
        + natural_gradient_sweep(steps_of_three(-2, 1))
        + [("cem", "cem", {"cem/population": 20})]),
    # d. Vine against single path on the standard hopper at equal simulator steps
    # (1M, vine branches counted), config/hopper.yaml with the discount and GAE lambda it
    # had when these runs were made (before commit 27c3ca2; the default is now 0.995 / 0.97).
    "hopper": dict(
        task="hopper", config="hopper.yaml", seeds=3, steps=1e6,
        params={"gamma": 0.99, "gae_lambda": 0.95},
        runs=[("single_path", "single_path", {}), ("vine", "vine", {})]),
    # Not in the paper: single path with a KL bound of 0.1, about the KL per iteration of
    # the natural gradient's step 3 there (median 0.085), for a comparison at equal speed.
    "walker2d_paper": dict(
        task="walker2d_paper", config="walker2d_paper.yaml", seeds=5, iterations=40,
        params={"batch_steps": 15000, "vine/trunks": 4, "vine/q_values": 250},
        runs=[("single_path", "single_path", {}), ("vine", "vine", {})]
        + natural_gradient_sweep(steps_of_three(-2, 1))
        + [("cem", "cem", {"cem/population": 20}),
           ("single_path-max_kl0.1", "single_path", {"trpo/max_kl": 0.1})]),
    # e. Not in the paper: the discount and GAE lambda of config/hopper.yaml and
    # config/walker2d.yaml, RL-Zoo's 0.99 / 0.95 against modular_rl's 0.995 / 0.97, 1M
    # steps. Evaluated every 50 iterations and at the end over 5 episodes; the final
    # return is the end's, the metric `./trpo train` reports.
    "hopper_discount": dict(
        task="hopper", config="hopper.yaml", seeds=12, steps=1e6, params={},
        title="discount and GAE lambda", eval_every=50, eval_episodes=5, final_evaluations=1,
        runs=[("gamma0.99-lambda0.95", "single_path", {"gamma": 0.99, "gae_lambda": 0.95}, 6),
              ("gamma0.995-lambda0.97", "single_path", {"gamma": 0.995, "gae_lambda": 0.97})]),
    # f. Swimmer (paper variant) at Table 2's exact settings, one config file per
    # algorithm (config/paper/swimmer_exact_<algorithm>.yaml, 50 iterations each):
    # 50k single-path steps per iteration with lambda 1 (section 5.1's Monte Carlo
    # returns); vine 16 x 1000 trunk steps and 500 Q-values (K = 4) of 50 steps; CEM and
    # CMA-ES 50 candidate episodes (50k steps). Tables and pictures also in the paper's
    # Figure 4 units: cost per time step, -(return) / 1000 (the swimmer never terminates).
    "swimmer_exact": dict(
        task="swimmer_paper", seeds=5, params={}, cost_episode_steps=1000,
        title="Table 2's settings, cf. the paper's Figure 4 swimmer panel",
        config={a: f"paper/swimmer_exact_{a}.yaml" for a in
                ("single_path", "vine", "natural_gradient", "empirical_fisher", "cem", "cma_es")},
        # Natural-gradient steps 1/27 .. 9: at 50k steps step 1 moved the policy by a
        # median KL of 0.001 per iteration, 3 by 0.012 (TRPO: 0.008, within its 0.01),
        # and 3 was the best of 1/27 .. 3, so 9 was added to bracket the best step.
        runs=[("single_path", "single_path", {}), ("vine", "vine", {})]
        + natural_gradient_sweep(steps_of_three(-3, 2))
        + [("empirical_fisher", "empirical_fisher", {}), ("cem", "cem", {}),
           ("cma_es", "cma_es", {})]),
    # Hopper and walker (paper variants, 50 hidden units) at Table 2's per-iteration vine
    # settings, config/<task>_paper.yaml's vine block as is: 16 x 1000 trunk steps and
    # 2500 Q-values (K = 4) of 100 steps, at most 266,000 simulator steps per iteration;
    # single path at that budget (266,000 steps) with lambda 1 as in swimmer_exact. The
    # iterations are what fit in this machine's time (Table 2: 200; see docs/results.md).
    **{f"{task}_vine_budget": dict(
        task=f"{task}_paper", config=f"{task}_paper.yaml", seeds=3, iterations=iterations,
        params={"batch_steps": 266000, "gae_lambda": 1.0},
        title="Table 2's vine settings, single path at the same steps per iteration",
        training_panel=True,
        runs=[("single_path", "single_path", {}), ("vine", "vine", {})])
       for task, iterations in (("hopper", 30), ("walker2d", 20))},
    "walker2d_discount": dict(
        task="walker2d", config="walker2d.yaml", seeds=3, steps=1e6, params={},
        title="discount and GAE lambda", eval_every=50, eval_episodes=5, final_evaluations=1,
        runs=[("gamma0.99-lambda0.95", "single_path", {"gamma": 0.99, "gae_lambda": 0.95}),
              ("gamma0.995-lambda0.97", "single_path", {"gamma": 0.995, "gae_lambda": 0.97})]),
    # g. Not in the paper: the rollout workers' persistent episodes (issue 12) against
    # their old reset at every batch (continue_episodes false), both with 15 CG iterations
    # and 10 critic epochs (the configs' before commits 7f2ed57 and be6eb77), and
    # persistent with RL-Zoo's 25 and 20 (the swimmer's and walker's configs' since), 1M
    # steps. In-process: one sampler of 2048 steps per batch (the graph has two of 1024).
    **{f"{task}_episodes": dict(
        task=task, config=f"{task}.yaml", seeds=5, steps=1e6,
        params={"trpo/cg_iterations": 15, "value_function/epochs": 10},
        title="episodes across batches", eval_every=50, eval_episodes=5, final_evaluations=1,
        runs=[("persistent", "single_path", {}),
              ("reset-per-batch", "single_path", {"continue_episodes": False}),
              ("persistent-cg25-critic20", "single_path",
               {"trpo/cg_iterations": 25, "value_function/epochs": 20})])
       for task in ("walker2d", "swimmer")},
}


def text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(text(v) for v in value) + "]"
    return repr(value) if isinstance(value, float) else str(value)


def run_folder(name, label, seed):
    return DOCS_RUNS / name / f"{label}-s{seed}"


def config_name(spec, algorithm):
    """The config file (under config/) of one algorithm's runs: the experiment's one file,
    or its file for that algorithm."""
    config = spec["config"]
    return config[algorithm] if isinstance(config, dict) else config


def commands(name, spec, binary):
    """(folder, command) of every run of one experiment. The budget is the experiment's
    iterations or steps, else the config file's iterations."""
    out = []
    for label, algorithm, extra, *seeds in spec["runs"]:
        config = ROOT / "config" / config_name(spec, algorithm)
        params = flatten(yaml.safe_load(config.read_text()) or {})
        iterations = spec.get("iterations", params.get("iterations"))
        params.pop("iterations", None)
        params.pop("total_steps", None)
        params.update(spec["params"])
        run_params = dict(params, **extra)
        for seed in range(seeds[0] if seeds and seeds[0] else spec["seeds"]):
            folder = run_folder(name, label, seed)
            cmd = [str(binary), "--task", spec["task"], "--algorithm", algorithm,
                   "--seed", str(seed), "--out", str(folder)]
            if "steps" in spec:
                cmd += ["--steps", str(int(spec["steps"]))]
            else:
                cmd += ["--iterations", str(iterations)]
            for option in ("eval_every", "eval_episodes"):
                if option in spec:
                    cmd += ["--" + option.replace("_", "-"), str(spec[option])]
            for key, value in sorted(run_params.items()):
                cmd += ["--param", f"{key}={text(value)}"]
            out.append((folder, cmd))
    return out


def running_elsewhere(folder):
    """Whether a trpo_experiment process on this machine writes to `folder` (an
    iteration can take minutes, so the age of progress.csv.partial cannot tell)."""
    for cmdline in pathlib.Path("/proc").glob("[0-9]*/cmdline"):
        try:
            args = cmdline.read_bytes().split(b"\0")
        except OSError:  # the process ended meanwhile
            continue
        if any(a == b"--out" and b == bytes(folder) for a, b in zip(args, args[1:])):
            return True
    return False


def taken(folder):
    """A run that is done, or that another `./trpo paper` is running."""
    return (folder / "progress.csv").is_file() or running_elsewhere(folder)


def run_one(folder, cmd):
    if taken(folder):  # checked again at its turn: another `./trpo paper` may have taken it
        return folder, None, 0.0, None
    log = LOGS / folder.relative_to(DOCS_RUNS) / "log.txt"
    log.parent.mkdir(parents=True, exist_ok=True)
    start = time.time()
    with open(log, "w") as f:
        f.write(" ".join(cmd) + "\n")
        f.flush()
        code = subprocess.call(["nice", "-n", "10"] + cmd, stdout=f, stderr=subprocess.STDOUT)
    return folder, code, time.time() - start, log


def label_of(name, folder):
    """The run label of a run folder: docs/runs/paper/<name>/<label>-s<seed>."""
    return folder.relative_to(DOCS_RUNS / name).name.rsplit("-s", 1)[0]


def run_all(names, binary, jobs, labels=None):
    pending = []
    for name in names:
        for folder, cmd in commands(name, EXPERIMENTS[name], binary):
            if (labels and label_of(name, folder) not in labels) or taken(folder):
                continue
            pending.append((folder, cmd))
    print(f"paper: {len(pending)} runs to do, {jobs} at a time", flush=True)
    failed = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(run_one, folder, cmd) for folder, cmd in pending]
        for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
            folder, code, seconds, log = future.result()
            if code is None:
                status = "done or running elsewhere, skipped"
            else:
                status = "ok" if code == 0 else f"FAILED (exit {code}, log {log})"
                failed += code != 0
            print(f"  [{done}/{len(pending)}] {folder.relative_to(DOCS_RUNS)}: {status}, "
                  f"{seconds:.0f} s", flush=True)
    return failed


def load(folder):
    rows = launch_process.read_csv(folder / "progress.csv")
    return [(int(r["iteration"]), float(r["env_steps"]), float(r["eval_return"]),
             float(r["mean_return"])) for r in rows]


def evaluated(values):
    """The values of the iterations that evaluated (the others are NaN, see --eval-every)."""
    return [v for v in values if not math.isnan(v)]


def final(values, count=FINAL_ITERATIONS):
    values = evaluated(values)
    return statistics.fmean(values[-count:]) if values else math.nan


def summarize(name, spec):
    """label -> per-seed curves; only labels with every seed complete."""
    curves = {}
    for label, *_ in spec["runs"]:
        runs = [load(run_folder(name, label, s)) for s in range(spec["seeds"])]
        runs = [r for r in runs if r]
        if runs:
            curves[label] = runs
    return curves


def best_natural_gradient(curves):
    """The step with the best final eval return; ties (cart-pole's 500-step limit) go to
    the best mean over the whole curve, i.e. the fastest."""
    sweep = {k: v for k, v in curves.items() if k.startswith("natural_gradient-")}
    if not sweep:
        return None

    def score(label):
        runs = sweep[label]
        return (round(statistics.fmean(final([p[2] for p in r]) for r in runs), 1),
                statistics.fmean(evaluated([p[2] for r in runs for p in r])))
    return max(sweep, key=score)


def table(name, spec, curves, best):
    configs = spec["config"] if isinstance(spec["config"], str) else "paper/" + name + "_*.yaml"
    print(f"\n### {name} ({spec['task']}, config/{configs})\n")
    cost = "cost_episode_steps" in spec
    print("| algorithm | seeds | iterations | env steps per run | final eval return | "
          "final training return |" + (" final eval cost | final training cost |" if cost else ""))
    print("|---|---|---|---|---|---|" + ("---|---|" if cost else ""))
    for label, runs in curves.items():
        evals = [final([p[2] for p in r], spec.get("final_evaluations", FINAL_ITERATIONS))
                 for r in runs]
        trains = [final([p[3] for p in r]) for r in runs]
        em, es = plot_runs.mean_std(evals)
        tm, ts = plot_runs.mean_std(trains)
        steps = statistics.fmean(r[-1][1] for r in runs)
        mark = " (best step)" if label == best else ""
        row = (f"| {label}{mark} | {len(runs)} | {runs[0][-1][0]} | {steps:,.0f} | "
               f"{em:.1f} ± {es:.1f} | {tm:.1f} ± {ts:.1f} |")
        if "cost_episode_steps" in spec:
            # The paper's Figure 4 units: cost per time step, -(return) / episode steps.
            n = spec["cost_episode_steps"]
            ecost = plot_runs.mean_std([-e / n for e in evals])
            tcost = plot_runs.mean_std([-r / n for r in trains])
            row += f" {ecost[0]:.4f} ± {ecost[1]:.4f} | {tcost[0]:.4f} ± {tcost[1]:.4f} |"
        print(row)


def plot(name, spec, curves, best):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (by_iteration, by_steps) = plt.subplots(1, 2, figsize=(11, 4), dpi=100)
    for label, runs in curves.items():
        if label.startswith("natural_gradient-") and label != best:
            continue
        shown = label.replace("natural_gradient-", "natural gradient, step ").replace("_", " ")
        # Against iterations: every seed has the same iterations and evaluation schedule.
        n = min(len(r) for r in runs)
        rows = [i for i in range(n) if not any(math.isnan(r[i][2]) for r in runs)]
        its = [i + 1 for i in rows]
        cols = [[r[i][2] for r in runs] for i in rows]
        mean = [plot_runs.mean_std(c)[0] for c in cols]
        std = [plot_runs.mean_std(c)[1] for c in cols]
        line, = by_iteration.plot(its, mean, label=f"{shown} ({len(runs)})")
        by_iteration.fill_between(its, [m - s for m, s in zip(mean, std)],
                                  [m + s for m, s in zip(mean, std)],
                                  color=line.get_color(), alpha=0.2)
        # Against env steps: a common grid up to the shortest run.
        end = min(r[-1][1] for r in runs)
        grid = [end * i / 100 for i in range(101)]
        per_seed = [plot_runs.interpolate([(p[1], p[2]) for p in r if not math.isnan(p[2])], grid)
                    for r in runs]
        xs, ms, lo, hi = [], [], [], []
        for x, col in zip(grid, zip(*per_seed)):
            if all(v is not None for v in col):
                m, s = plot_runs.mean_std(list(col))
                xs.append(x); ms.append(m); lo.append(m - s); hi.append(m + s)
        by_steps.plot(xs, ms, color=line.get_color())
        by_steps.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.2)
    for ax, xlabel in ((by_iteration, "iteration"), (by_steps, "environment steps")):
        ax.set_xlabel(xlabel)
        ax.set_ylabel("return of the mean action")
        ax.grid(alpha=0.3)
    by_steps.set_xscale("log")
    by_iteration.legend(fontsize=8)
    about = spec.get("title", "cf. the paper's Figure 4")
    fig.suptitle(f"{spec['task']}: {about}, mean over seeds, band one std")
    fig.tight_layout()
    out = ROOT / "docs" / f"paper_{name}.png"
    fig.savefig(out)
    print(f"\nwrote {out.relative_to(ROOT)}")


def plot_training_and_eval(name, spec, curves, best):
    """Both metrics against iterations: the policy being trained (stochastic: the
    training return; CEM/CMA-ES: the mean candidate), as the paper's Figure 4 plots it,
    and its mean action (the evaluation). With cost_episode_steps, in the paper's swimmer
    units, cost per time step (-velocity + control cost, i.e. -(return) / episode steps),
    docs/paper_<name>_cost.png; otherwise returns, docs/paper_<name>_training.png."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = spec.get("cost_episode_steps")
    value = (lambda r: -r / n) if n else (lambda r: r)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), dpi=100, sharey=True)
    for label, runs in curves.items():
        if label.startswith("natural_gradient-") and label != best:
            continue
        shown = label.replace("natural_gradient-", "natural gradient, step ").replace("_", " ")
        length = min(len(r) for r in runs)
        color = None
        for ax, column in ((axes[0], 3), (axes[1], 2)):
            rows = [i for i in range(length) if not any(math.isnan(r[i][column]) for r in runs)]
            its = [i + 1 for i in rows]
            stats = [plot_runs.mean_std([value(r[i][column]) for r in runs]) for i in rows]
            line, = ax.plot(its, [m for m, _ in stats], color=color,
                            label=f"{shown} ({len(runs)})")
            color = line.get_color()
            ax.fill_between(its, [m - s for m, s in stats], [m + s for m, s in stats],
                            color=color, alpha=0.2)
    axes[0].set_title("policy being trained (stochastic; CEM/CMA-ES: candidates)", fontsize=9)
    axes[1].set_title("its mean action (evaluation)", fontsize=9)
    for ax in axes:
        ax.set_xlabel("iteration")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("cost per time step (-velocity + ctrl)" if n else "return per episode")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{spec['task']}: {spec.get('title', '')}, mean over seeds, band one std")
    fig.tight_layout()
    out = ROOT / "docs" / f"paper_{name}_{'cost' if n else 'training'}.png"
    fig.savefig(out)
    print(f"wrote {out.relative_to(ROOT)}")


def report(names):
    for name in names:
        spec = EXPERIMENTS[name]
        curves = summarize(name, spec)
        if not curves:
            print(f"\n{name}: no complete runs yet")
            continue
        best = best_natural_gradient(curves)
        table(name, spec, curves, best)
        plot(name, spec, curves, best)
        if "cost_episode_steps" in spec or spec.get("training_panel"):
            plot_training_and_eval(name, spec, curves, best)


def main(argv):
    p = argparse.ArgumentParser(prog="./trpo paper", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("names", nargs="*", help="experiments (default: all): " + ", ".join(EXPERIMENTS))
    p.add_argument("--binary", default=str(ROOT / ".ws" / "devel" / "lib" / "trpo_ros" /
                                             "trpo_experiment"),
                   help="the trpo_experiment executable (./trpo passes its workspace's)")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    p.add_argument("--list", action="store_true",
                   help="print every run's command (shell-quoted) and whether it is done")
    p.add_argument("--plot-only", action="store_true", help="only the pictures and tables")
    p.add_argument("--params", nargs=2, metavar=("EXPERIMENT", "LABEL"),
                   help="print the --param options of one run (e.g. swimmer_exact vine), for "
                        "the other tools that take them (vine_gradient_check); they are "
                        "shell-quoted, so pass them through eval")
    p.add_argument("--labels", nargs="+", metavar="LABEL",
                   help="run only the runs of these labels (e.g. single_path vine); the "
                        "pictures and tables still cover every finished run")
    args = p.parse_args(argv)
    unknown = [n for n in args.names if n not in EXPERIMENTS]
    if unknown:
        print(f"paper: unknown experiment {', '.join(unknown)}; known: {', '.join(EXPERIMENTS)}",
              file=sys.stderr)
        return 2
    if args.jobs < 1:
        print("paper: --jobs must be >= 1", file=sys.stderr)
        return 2
    names = args.names or list(EXPERIMENTS)
    if args.params:
        name, label = args.params
        if name not in EXPERIMENTS:
            print(f"paper: unknown experiment {name}; known: {', '.join(EXPERIMENTS)}",
                  file=sys.stderr)
            return 2
        for folder, cmd in commands(name, EXPERIMENTS[name], args.binary):
            if label_of(name, folder) == label:
                print(shlex.join(cmd[cmd.index("--param"):]))
                return 0
        labels = sorted({label_of(name, f) for f, _ in commands(name, EXPERIMENTS[name], "")})
        print(f"paper: {name} has no run {label}; its runs: {', '.join(labels)}", file=sys.stderr)
        return 2
    if args.list:
        for name in names:
            for folder, cmd in commands(name, EXPERIMENTS[name], args.binary):
                done = "done" if (folder / "progress.csv").is_file() else "pending"
                print(f"{done}  {shlex.join(cmd)}")
        return 0
    failed = 0
    if not args.plot_only:
        if not os.access(args.binary, os.X_OK):
            print(f"paper: {args.binary} is not built (./trpo setup)", file=sys.stderr)
            return 2
        failed = run_all(names, args.binary, args.jobs, args.labels)
    report(names)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
