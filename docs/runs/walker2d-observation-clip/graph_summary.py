#!/usr/bin/python3
"""Walker2d at observation clip 10 through `./trpo train --task walker2d --seed S` (graph/sS.log,
488 iterations, 5 mean-action episodes in the simulator node) beside the in-process runs of
the same seeds (walker2d-clip10-sS, 489 iterations, trpo_experiment's episodes), and clip 5
through `./trpo train` where it ran so (docs/runs/walker2d-final-s0..12, 2026-12-18):
    /usr/bin/python3 docs/runs/walker2d-observation-clip/graph_summary.py"""
import pathlib
import re
import statistics

HERE = pathlib.Path(__file__).resolve().parent


def stats(values):
    return (f"{statistics.fmean(values):.1f} ± {statistics.stdev(values):.1f}, median "
            f"{statistics.median(values):.1f}, {sum(v < 3000 for v in values)} of {len(values)} below 3000")


graph, inproc, clip5 = {}, {}, {}
for log in HERE.glob("graph/s*.log"):
    m = re.search(r"evaluation return: (\S+)", log.read_text())
    if m:
        graph[int(log.stem[1:])] = float(m.group(1))
for seed in graph:
    text = (HERE / f"walker2d-clip10-s{seed}" / "evaluation.txt").read_text()
    inproc[seed] = float(re.search(r"final eval_return (\S+)", text).group(1))
    old = HERE.parent / f"walker2d-final-s{seed}" / "evaluation.txt"
    if old.is_file():
        clip5[seed] = float(old.read_text().split()[0])
seeds = sorted(graph)
print("| seed | clip 10, ./trpo train | clip 10, in-process | clip 5, ./trpo train |")
print("|---|---|---|---|")
for s in seeds:
    print(f"| {s} | {graph[s]:.2f} | {inproc[s]:.1f} | {clip5[s]:.1f} |" if s in clip5 else
          f"| {s} | {graph[s]:.2f} | {inproc[s]:.1f} | - |")
print()
print(f"seeds {seeds[0]}-{seeds[-1]}: ./trpo train {stats([graph[s] for s in seeds])}")
print(f"seeds {seeds[0]}-{seeds[-1]}: in-process   {stats([inproc[s] for s in seeds])}")
both = sorted(set(clip5) & set(graph))
print(f"seeds {both[0]}-{both[-1]}, both through ./trpo train: clip 10 {stats([graph[s] for s in both])}; "
      f"clip 5 {stats([clip5[s] for s in both])}")
