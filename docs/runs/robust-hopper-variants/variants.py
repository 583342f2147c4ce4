#!/usr/bin/python3
"""The variants table of docs/results.md ("Robustness to the real robot"): per run folder
(TASK-LABEL-sSEED beside this file, or under ROOT), its nominal-model return, its worst
cell over the issue's five knobs (mass, friction, motor strength, delay, noise) and over
every cell (pushes too), each as a fraction of its own nominal return:
    variants.py LABEL...   (e.g. variants.py robust3m robust3m-b8k)"""
import csv
import glob
import os
import pathlib
import sys

ROOT = os.environ.get("ROOT", str(pathlib.Path(__file__).resolve().parent))


def describe(row):
    key = row["swept"]
    value = float(row[key])
    return f"{key} {value * 1000:g} ms" if key == "action_delay" else f"{key} {value:g}"


print("| run | nominal-model return | worst of the five knobs (of nominal, falls) | worst with pushes |")
print("|---|---|---|---|")
for label in sys.argv[1:]:
    for folder in sorted(glob.glob(f"{ROOT}/*-{label}-s*[0-9]")):
        with open(f"{folder}/robustness.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        nominal = float(rows[0]["mean_return"])
        calm = min((r for r in rows if r["swept"] != "push"), key=lambda r: float(r["mean_return"]))
        worst = min(rows, key=lambda r: float(r["mean_return"]))
        print(f"| {os.path.basename(folder)} | {nominal:.1f} | {describe(calm)}: "
              f"{float(calm['mean_return']) / nominal:.1%} ({calm['falls']}/{calm['episodes']}) "
              f"| {describe(worst)}: {float(worst['mean_return']) / nominal:.1%} |")
