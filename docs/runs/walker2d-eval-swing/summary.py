#!/usr/bin/python3
"""How far the walker's mean-action evaluation moves between nearby iterations (run.sh),
whether averaging theta steadies it (s*/ema_probe.txt), what keeping the best-evaluated
policy gives on fresh start states (selection/, select_queue.sh), and each final policy
on 50 start states (evaluate50.csv, evaluate50.sh); draws docs/walker2d_eval_swing.png.

    /usr/bin/python3 docs/runs/walker2d-eval-swing/summary.py
"""
import csv
import math
import pathlib
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
SEEDS = sorted(int(d.name[1:]) for d in HERE.glob("s[0-9]*") if d.is_dir())


def curves(seed):
    rows = list(csv.DictReader(open(HERE / f"s{seed}" / "progress.csv")))
    train = [(int(r["iteration"]), float(r["mean_return"])) for r in rows
             if not math.isnan(float(r["mean_return"]))]
    evals = [(int(r["iteration"]), float(r["eval_return"])) for r in rows
             if not math.isnan(float(r["eval_return"]))]
    return train, evals


def probe(seed):
    """{iteration: {"current": x, "ema5": ..., "ema10": ..., "ema20": ...}}"""
    out = {}
    for line in open(HERE / f"s{seed}" / "ema_probe.txt"):
        f = line.split()
        out[int(f[1])] = {f[i]: float(f[i + 1]) for i in range(2, len(f), 2)}
    return out


rows = (len(SEEDS) + 1) // 2
fig, axes = plt.subplots(rows, 2, figsize=(12, 4 * rows), squeeze=False)
for ax, seed in zip(axes.flat, SEEDS):
    train, evals = curves(seed)
    late = [e for i, e in evals if i > 389]  # the last 100 iterations
    print(f"seed {seed}: last 100 iterations, {len(late)} evaluations: min {min(late):.0f}, "
          f"max {max(late):.0f}, {sum(e < 3000 for e in late)} below 3000; "
          f"final {evals[-1][1]:.1f}")
    if not (HERE / f"s{seed}" / "ema_probe.txt").exists():
        p = {}
    else:
        p = probe(seed)
    for key in ("current", "ema5", "ema10", "ema20") if p else ():
        values = [p[i][key] for i in p if i > 389]
        print(f"  {key:7s} last 100 iterations: mean {statistics.fmean(values):.0f}, "
              f"{sum(v < 3000 for v in values)} of {len(values)} below 3000, "
              f"final {p[max(p)][key]:.1f}")
    ax.plot(*zip(*train), lw=0.8, color="0.6", label="training return (stochastic policy)")
    ax.plot(*zip(*evals), marker=".", color="C0", label="mean-action evaluation (5 episodes)")
    ax.axhline(3000, color="C3", lw=0.8, ls="--", label="3000")
    ax.set_title(f"walker2d, config/walker2d.yaml, seed {seed}")
    ax.set_xlabel("iteration (2048 steps each)")
    ax.set_ylabel("return")
    ax.legend(loc="upper left", fontsize=8)
fig.tight_layout()
fig.savefig(HERE.parent.parent / "walker2d_eval_swing.png", dpi=80)

# The selection probe (selection_probe.patch, select_queue.sh): per seed, the last policy
# and the best-evaluated one of the budget's second half, each on 5 fresh start states.
selection = {}
for f in sorted((HERE / "selection").glob("s*.txt")):
    fields = open(f).read().split()
    probe_at = fields.index("probe")
    values = dict(zip(fields[probe_at + 1::2][:4], fields[probe_at + 2::2][:4]))
    selection[int(f.stem[1:])] = {k: float(v) for k, v in values.items()}
if selection:
    def describe(name, values):
        sd = statistics.stdev(values) if len(values) > 1 else 0.0
        print(f"  {name}: {statistics.fmean(values):.1f} ± {sd:.1f}, median "
              f"{statistics.median(values):.1f}, lowest {min(values):.1f}, "
              f"{sum(v < 3000 for v in values)} of {len(values)} below 3000")
    seeds = sorted(selection)
    print(f"\nselection probe, seeds {seeds[0]}-{seeds[-1]} ({len(seeds)})")
    print("| seed | last, fresh episodes | best-evaluated, its selection episodes | "
          "best-evaluated, fresh episodes | its iteration |")
    print("|---|---|---|---|---|")
    for s in seeds:
        v = selection[s]
        print(f"| {s} | {v['last_fresh']:.1f} | {v['best_selection']:.1f} | "
              f"{v['best_fresh']:.1f} | {v['best_iteration']:.0f} |")
    describe("last policy, fresh episodes", [selection[s]["last_fresh"] for s in seeds])
    describe("best-evaluated, fresh episodes", [selection[s]["best_fresh"] for s in seeds])
    describe("best-evaluated, its selection episodes (biased)",
             [selection[s]["best_selection"] for s in seeds])

# evaluate50.sh: each policy's 50-episode mean-action return on its nominal model.
fifty = {}
if (HERE / "evaluate50.csv").exists():
    for line in open(HERE / "evaluate50.csv"):
        label, seed, mean, std, low, falls = line.strip().split(",")
        fifty.setdefault(label, {})[int(seed)] = (float(mean), int(falls))
for label, by_seed in fifty.items():
    means = [m for m, _ in by_seed.values()]
    falls = [f for _, f in by_seed.values()]
    print(f"\n{label}, 50 episodes per policy, {len(means)} policies: mean "
          f"{statistics.fmean(means):.1f} ± {statistics.stdev(means):.1f}, median "
          f"{statistics.median(means):.1f}, {sum(m < 3000 for m in means)} below 3000; "
          f"policies that fell at least once: {sum(f > 0 for f in falls)}, falls "
          f"{sum(falls)} of {50 * len(falls)} episodes")
    print("  " + ", ".join(f"s{s} {by_seed[s][0]:.0f} ({by_seed[s][1]})" for s in sorted(by_seed)))
