#!/usr/bin/python3
"""Reward normalisation against the default on hopper (seeds 0-4) and swimmer (seeds 0-9):
per-seed table and mean +- std, the lowest seed, and the paired difference. Every run here
is trpo_experiment in-process with ONE worker (the run script's default: no workers= was
given), 1M steps, 5 mean-action evaluation episodes, from the frozen build 393ed5b:

    TASK=hopper docs/runs/walker2d-reward-norm-r11/run.sh FROZEN rn S reward_normalization/enabled=true
    TASK=hopper docs/runs/walker2d-reward-norm-r11/run.sh FROZEN base S

(TASK=swimmer likewise), and the option with two workers (hopper-rnw2-s*: ... rnw2 S
workers=2 reward_normalization/enabled=true) against the README's hopper row. One worker is not `./trpo train`'s two, so these numbers compare
the option with the default on equal terms, not with the README's table.

    /usr/bin/python3 docs/runs/reward-norm-hopper-swimmer/summary.py
"""
import pathlib
import re
import statistics

HERE = pathlib.Path(__file__).resolve().parent


def runs(task, label):
    out = {}
    for d in HERE.glob(f"{task}-{label}-s*"):
        m = re.search(r"final eval_return (\S+)", (d / "evaluation.txt").read_text())
        if m:
            out[int(d.name.rsplit("-s", 1)[1])] = float(m.group(1))
    return out


def stats(values):
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.fmean(values):.1f} ± {sd:.1f} (lowest {min(values):.1f})"


for task, threshold in (("hopper", 3300.0), ("swimmer", 350.0)):
    rn, base = runs(task, "rn"), runs(task, "base")
    seeds = sorted(set(rn) & set(base))
    print(f"## {task}\n\n| seed | default | reward normalisation |\n|---|---|---|")
    for s in seeds:
        print(f"| {s} | {base[s]:.1f} | {rn[s]:.1f} |")
    if not seeds:
        print("no paired runs\n")
        continue
    diffs = [rn[s] - base[s] for s in seeds]
    se = statistics.stdev(diffs) / len(diffs) ** 0.5 if len(diffs) > 1 else float("nan")
    print(f"\nseeds {seeds[0]}-{seeds[-1]} ({len(seeds)}):")
    print(f"  default:              {stats([base[s] for s in seeds])}, "
          f"{sum(base[s] < threshold for s in seeds)} below {threshold:.0f}")
    print(f"  reward normalisation: {stats([rn[s] for s in seeds])}, "
          f"{sum(rn[s] < threshold for s in seeds)} below {threshold:.0f}")
    print(f"  paired difference:    {statistics.fmean(diffs):+.1f} (SE {se:.1f})\n")

# hopper-rnw2-s*: the option with workers=2, the training of `./trpo train`; its default is
# the README's hopper row (./trpo train --seed S, 2026-12-18, 7f8e77d).
DEFAULT_TRAIN = {0: 3602.7, 1: 3349.7, 2: 3665.0, 3: 3643.2, 4: 3626.0}
rnw2 = runs("hopper", "rnw2")
if rnw2:
    seeds = sorted(rnw2)
    print("## hopper, 2 workers (./trpo train's training)\n")
    print("| seed | default (./trpo train, recorded) | reward normalisation |\n|---|---|---|")
    for s in seeds:
        print(f"| {s} | {DEFAULT_TRAIN[s]:.1f} | {rnw2[s]:.1f} |")
    print(f"\n  default:              {stats([DEFAULT_TRAIN[s] for s in seeds])}")
    print(f"  reward normalisation: {stats([rnw2[s] for s in seeds])}, "
          f"{sum(rnw2[s] < 3300 for s in seeds)} below 3300")
