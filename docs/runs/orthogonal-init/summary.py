#!/usr/bin/python3
"""Per-seed table and statistics of the orthogonal-initialisation runs (queue.sh,
queue_graph.sh) beside the default on the same seeds: walker2d against the
observation-clip-10 runs (docs/runs/walker2d-observation-clip: config/walker2d.yaml's
settings, the same in-process and `./trpo train` commands), the swimmer's three
in-process variants against each other.

    /usr/bin/python3 docs/runs/orthogonal-init/summary.py
"""
import math
import pathlib
import re
import statistics
import sys

HERE = pathlib.Path(__file__).resolve().parent
DOCS = HERE.parent
sys.path.insert(0, str(DOCS / "walker2d-reward-norm-r11"))
from summary import runs  # noqa: E402  final evaluation per seed of FOLDER/TASK-LABEL-sSEED


def graph_runs(folder):
    """Evaluation return per seed of `./trpo train` logs folder/s<seed>.log."""
    out = {}
    for log in folder.glob("s*.log"):
        m = re.search(r"evaluation return: (\S+)", log.read_text())
        if m:
            out[int(log.stem[1:])] = float(m.group(1))
    return out


def evaluation_files(pattern):
    """The first number of each <folder>/evaluation.txt, per seed (./trpo train's runs)."""
    out = {}
    for e in DOCS.glob(pattern + "/evaluation.txt"):
        out[int(e.parent.name.rsplit("-s", 1)[1])] = float(e.read_text().split()[0])
    return out


def stats(values, threshold):
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return (f"{statistics.fmean(values):.1f} ± {sd:.1f}, median {statistics.median(values):.1f}, "
            f"lowest {min(values):.1f}, {sum(v < threshold for v in values)} of {len(values)} "
            f"below {threshold:g}")


def compare(task, threshold, columns):
    """columns: [(name, {seed: return})]; the first is the reference of the differences."""
    seeds = sorted(set.intersection(*(set(c) for _, c in columns)))
    print(f"\n{task}, seeds {seeds[0]}-{seeds[-1]} ({len(seeds)})" if seeds else f"\n{task}: no runs")
    if not seeds:
        return
    print("| seed | " + " | ".join(n for n, _ in columns) + " |")
    print("|---" * (len(columns) + 1) + "|")
    for s in seeds:
        print(f"| {s} | " + " | ".join(f"{c[s]:.1f}" for _, c in columns) + " |")
    for name, c in columns:
        print(f"{name}: {stats([c[s] for s in seeds], threshold)}")
    ref_name, ref = columns[0]
    for name, c in columns[1:]:
        d = [c[s] - ref[s] for s in seeds]
        se = statistics.stdev(d) / math.sqrt(len(d)) if len(d) > 1 else float("nan")
        print(f"{name} - {ref_name}: paired mean {statistics.fmean(d):+.1f}, standard error {se:.1f}")


if __name__ == "__main__":
    compare("walker2d", 3000, [
        ("normc (default)", runs(DOCS / "walker2d-observation-clip", "walker2d", "clip10")),
        ("orthogonal_init", runs(HERE, "walker2d", "ortho")),
    ])
    compare("walker2d through ./trpo train (graph/, queue_graph.sh)", 3000, [
        ("normc (default)", graph_runs(DOCS / "walker2d-observation-clip" / "graph")),
        ("orthogonal_init", graph_runs(HERE / "graph")),
    ])
    compare("swimmer", 350, [
        ("default", runs(HERE, "swimmer", "default")),
        ("orthogonal_init", runs(HERE, "swimmer", "ortho")),
        ("observation_clip 10", runs(HERE, "swimmer", "clip10")),
    ])
    compare("swimmer through ./trpo train (swimmer-graph-clip10/, queue_graph.sh)", 350, [
        ("default (docs/runs/swimmer-final-s*, 2026-12-18)", evaluation_files("swimmer-final-s*")),
        ("observation_clip 10", graph_runs(HERE / "swimmer-graph-clip10")),
    ])
