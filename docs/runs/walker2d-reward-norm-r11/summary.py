#!/usr/bin/python3
"""Per-seed table of the reward-normalisation walker runs in this folder beside the
default config's runs on the same seeds (docs/results.md: 2026-12-18, 6aa8cad to b8272ec), and the
statistics over the seeds that both have: mean +- std, median, runs below 3000.

    /usr/bin/python3 docs/runs/walker2d-reward-norm-r11/summary.py [FOLDER LABEL NAME]

FOLDER LABEL NAME: the runs FOLDER/walker2d-LABEL-s* instead, called NAME in the table
(e.g. docs/runs/walker2d-observation-clip clip10 "observation clip 10").
"""
import pathlib
import re
import statistics
import sys

HERE = pathlib.Path(__file__).resolve().parent
DOCS = HERE.parent
# config/walker2d.yaml, 2 workers, 1M steps, 5 mean-action episodes: seeds 0-12 through
# the graph (docs/runs/walker2d-final-s*/evaluation.txt), 13-19 in-process
# (walker2d-inproc-r9/workers2-s*/final.txt), 20-39 in-process (walker2d-variants-r10).
def default_returns():
    out = {}
    for s in range(13):
        out[s] = float((DOCS / f"walker2d-final-s{s}" / "evaluation.txt").read_text().split()[0])
    for s in range(13, 20):
        out[s] = float((DOCS / "walker2d-inproc-r9" / f"workers2-s{s}" / "final.txt").read_text().split()[2])
    for line in (DOCS / "walker2d-variants-r10" / "evaluations.txt").read_text().splitlines():
        f = line.split()
        if len(f) == 3 and f[0] == "base":
            out[int(f[1])] = float(f[2])
    return out


def runs(folder, task, label):
    out = {}
    for d in folder.glob(f"{task}-{label}-s*"):
        e = d / "evaluation.txt"
        m = re.search(r"final eval_return (\S+)", e.read_text()) if e.is_file() else None
        if m:
            out[int(d.name.rsplit("-s", 1)[1])] = float(m.group(1))
    return out


def stats(values, threshold=3000.0):
    if not values:
        return "-"
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return (f"{statistics.fmean(values):.1f} ± {sd:.1f}, median {statistics.median(values):.1f}, "
            f"{sum(v < threshold for v in values)} of {len(values)} below {threshold:.0f}")


def main(argv):
    folder, label, name = (pathlib.Path(argv[0]), argv[1], argv[2]) if len(argv) == 3 else \
        (HERE, "rn", "reward normalisation")
    default = default_returns()
    variant = runs(folder, "walker2d", label)
    seeds = sorted(variant)
    print(f"| seed | default (config/walker2d.yaml) | {name} |")
    print("|---|---|---|")
    for s in seeds:
        print(f"| {s} | {default[s]:.1f} | {variant[s]:.1f} |")
    print()
    print(f"seeds {seeds[0]}-{seeds[-1]} ({len(seeds)}):" if seeds else "no runs")
    print("  default:             ", stats([default[s] for s in seeds]))
    print(f"  {name}:".ljust(23), stats([variant[s] for s in seeds]))
    diffs = [variant[s] - default[s] for s in seeds]
    if len(diffs) > 1:
        se = statistics.stdev(diffs) / len(diffs) ** 0.5
        print(f"  paired difference:    {statistics.fmean(diffs):+.1f} (standard error {se:.1f})")
    print("  default, seeds 0-39: ", stats([default[s] for s in range(40)]))


if __name__ == "__main__":
    main(sys.argv[1:])
