#!/usr/bin/python3
"""The picture of robustness grids (trpo_evaluate's robustness.csv): one panel per swept
knob, the mean-action return against the knob's value, the nominal cell marked (a star at
the nominal value, a dashed line at its return) and 80 % of it dotted.

    plot_robustness.py robustness.csv robustness.png [--title TEXT]
        one grid: mean +- std over the cell's episodes (a product grid's cells against
        each knob they vary)
    plot_robustness.py --out PNG [--title TEXT] LABEL=GLOB [LABEL=GLOB ...]
        several policies, one curve per LABEL: the mean over the CSVs matching GLOB (one
        per seed, the same grid) with a band of one standard deviation over them
"""
import argparse
import csv
import glob
import statistics
import sys

KEYS = ["mass_scale", "friction_scale", "motor_strength", "action_delay",
        "observation_noise", "push"]
NOMINAL = {"mass_scale": 1.0, "friction_scale": 1.0, "motor_strength": 1.0,
           "action_delay": 0.0, "observation_noise": 0.0, "push": 0.0}
LABELS = {"mass_scale": "mass scale", "friction_scale": "friction scale",
          "motor_strength": "motor strength (gear scale)", "action_delay": "action delay (ms)",
          "observation_noise": "observation noise level", "push": "push size (m/s)"}
SCALE = {k: (1000.0 if k == "action_delay" else 1.0) for k in KEYS}


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or rows[0]["swept"] != "nominal":
        sys.exit(f"plot_robustness: {path} has no nominal cell first")
    return rows


def swept_keys(rows):
    product = [r for r in rows if r["swept"] == "product"]
    return [k for k in KEYS if any(r["swept"] == k for r in rows) or
            any(float(r[k]) != NOMINAL[k] for r in product)]


def panels(keys, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    columns = min(len(keys), 3)
    rows = (len(keys) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(3.6 * columns, 3.0 * rows), sharey=True,
                             squeeze=False)
    for ax in axes.flat[len(keys):]:
        ax.set_visible(False)
    for row in axes:
        row[0].set_ylabel("mean-action return")
    if title:
        fig.suptitle(title)
    return fig, dict(zip(keys, axes.flat))


def mark_nominal(ax, key, nominal_return, color="tab:red", label="nominal"):
    ax.plot([NOMINAL[key] * SCALE[key]], [nominal_return], "*", ms=14, color=color, label=label)
    ax.axhline(nominal_return, ls="--", lw=0.8, color=color)
    ax.axhline(0.8 * nominal_return, ls=":", lw=0.8, color=color)


def one_grid(args):
    rows = read(args.csv)
    nominal = rows[0]
    product = [r for r in rows if r["swept"] == "product"]
    keys = swept_keys(rows)
    if not keys:
        sys.exit(f"plot_robustness: {args.csv} sweeps nothing")
    fig, axes = panels(keys, args.title)
    nominal_return = float(nominal["mean_return"])
    for key, ax in axes.items():
        cells = (product if product else [r for r in rows if r["swept"] == key]) + [nominal]
        cells.sort(key=lambda r: float(r[key]))
        x = [float(r[key]) * SCALE[key] for r in cells]
        y = [float(r["mean_return"]) for r in cells]
        e = [float(r["std_return"]) for r in cells]
        ax.errorbar(x, y, yerr=e, fmt="o" if product else "-o", ms=4, capsize=2)
        mark_nominal(ax, key, nominal_return)
        ax.set_xlabel(LABELS[key])
        ax.grid(alpha=0.3)
    next(iter(axes.values())).legend(fontsize=7, loc="lower left",
                                     title="dotted: 80 % of nominal", title_fontsize=7)
    fig.tight_layout()
    fig.savefig(args.png, dpi=100)


def compare(args):
    groups = []
    for spec in args.curves:
        label, _, pattern = spec.partition("=")
        paths = sorted(glob.glob(pattern))
        if not label or not paths:
            sys.exit(f"plot_robustness: '{spec}' is not LABEL=GLOB matching robustness CSVs")
        groups.append((label, [read(p) for p in paths]))
    first = groups[0][1][0]
    keys = swept_keys(first)
    fig, axes = panels(keys, args.title)
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:purple"]
    for (label, grids), color in zip(groups, colors):
        for grid in grids:
            if [(r["swept"], [r[k] for k in KEYS]) for r in grid] != \
                    [(r["swept"], [r[k] for k in KEYS]) for r in first]:
                sys.exit("plot_robustness: the CSVs are not of the same grid")
        nominal = statistics.mean(float(g[0]["mean_return"]) for g in grids)
        for key, ax in axes.items():
            index = [0] + [i for i, r in enumerate(first) if r["swept"] == key]
            index.sort(key=lambda i: float(first[i][key]))
            x = [float(first[i][key]) * SCALE[key] for i in index]
            per_seed = [[float(g[i]["mean_return"]) for g in grids] for i in index]
            y = [statistics.mean(v) for v in per_seed]
            s = [statistics.pstdev(v) for v in per_seed]
            ax.plot(x, y, "-o", ms=4, color=color, label=f"{label} ({len(grids)} seeds)")
            ax.fill_between(x, [a - b for a, b in zip(y, s)], [a + b for a, b in zip(y, s)],
                            color=color, alpha=0.2)
            mark_nominal(ax, key, nominal, color=color, label=None)
            ax.set_xlabel(LABELS[key])
            ax.grid(alpha=0.3)
    next(iter(axes.values())).legend(fontsize=7, loc="lower left",
                                     title="star: nominal; dotted: 80 %", title_fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--title", default="")
    parser.add_argument("--out", help="compare: the picture to write")
    parser.add_argument("items", nargs="+", help="CSV PNG, or with --out LABEL=GLOB ...")
    args = parser.parse_args()
    if args.out:
        args.curves = args.items
        compare(args)
    elif len(args.items) == 2 and "=" not in args.items[0]:
        args.csv, args.png = args.items
        one_grid(args)
    else:
        parser.error("give CSV PNG, or --out PNG LABEL=GLOB ...")


if __name__ == "__main__":
    main()
