#!/usr/bin/python3
"""Tables of docs/results.md ("Robustness to the real robot") from the runs' robustness.csv:
    summarize.py TASK LABEL... (run folders docs/runs/robust-r11/TASK-LABEL-s*, or
    ROOT/TASK-LABEL-s* with ROOT set, e.g. ROOT=runs/robust)
Per label: each seed's nominal-model return, worst cell and its fraction of the seed's own
nominal return; then every cell's mean over seeds (mean of the seeds' cell means) and its
fraction of the mean nominal return, side by side for the labels."""
import csv
import glob
import os
import pathlib
import statistics
import sys

ROOT = os.environ.get("ROOT", str(pathlib.Path(__file__).resolve().parent))

task, labels = sys.argv[1], sys.argv[2:]


def describe(row):
    if row["swept"] == "nominal":
        return "nominal"
    key = row["swept"]
    value = float(row[key])
    return f"{key} {value * 1000:g} ms" if key == "action_delay" else f"{key} {value:g}"


runs = {}
for label in labels:
    for folder in sorted(glob.glob(f"{ROOT}/{task}-{label}-s*[0-9]")):
        try:
            with open(f"{folder}/robustness.csv", newline="") as f:
                runs.setdefault(label, []).append((folder.rsplit("-s", 1)[1], list(csv.DictReader(f))))
        except (FileNotFoundError, NotADirectoryError):
            pass

print("| policy | seed | nominal-model return | worst cell | worst return | worst / own nominal "
      "| falls in worst | worst without pushes (issue's five knobs) |")
print("|---|---|---|---|---|---|---|---|")
for label in labels:
    for seed, rows in runs.get(label, []):
        nominal = float(rows[0]["mean_return"])
        worst = min(rows, key=lambda r: float(r["mean_return"]))
        calm = min((r for r in rows if r["swept"] != "push"), key=lambda r: float(r["mean_return"]))
        print(f"| {label} | {seed} | {nominal:.1f} | {describe(worst)} | {float(worst['mean_return']):.1f} "
              f"| {float(worst['mean_return']) / nominal:.1%} | {worst['falls']}/{worst['episodes']} "
              f"| {describe(calm)}: {float(calm['mean_return']) / nominal:.1%} |")
print()
header = "| cell | " + " | ".join(f"{l}: mean over seeds (of nominal)" for l in labels) + " |"
print(header)
print("|---" * (len(labels) + 1) + "|")
first = runs[labels[0]][0][1]
for i, row in enumerate(first):
    cells = []
    for label in labels:
        seeds = runs.get(label, [])
        if not seeds:
            cells.append("")
            continue
        means = [float(rows[i]["mean_return"]) for _, rows in seeds]
        nominal = statistics.mean(float(rows[0]["mean_return"]) for _, rows in seeds)
        cells.append(f"{statistics.mean(means):.1f} ({statistics.mean(means) / nominal:.0%})")
    print(f"| {describe(row)} | " + " | ".join(cells) + " |")
for label in labels:
    seeds = runs.get(label, [])
    if not seeds:
        continue
    nominal = [float(rows[0]["mean_return"]) for _, rows in seeds]
    fractions = [min(float(r["mean_return"]) for r in rows) / float(rows[0]["mean_return"])
                 for _, rows in seeds]
    print(f"\n{label}: {len(seeds)} seeds, nominal-model return {statistics.mean(nominal):.1f} "
          f"± {statistics.pstdev(nominal):.1f}; worst cell / own nominal: mean "
          f"{statistics.mean(fractions):.1%}, lowest {min(fractions):.1%}")
