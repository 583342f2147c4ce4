#!/usr/bin/python3
"""The picture of a robustness grid (trpo_evaluate's robustness.csv): one panel per swept
knob, the mean-action return (mean +- std over the cell's episodes) against the knob's
value, the nominal cell marked (a star at the nominal value, a dashed line at its return)
and 80 % of it dotted. Cells of a product grid are shown against each knob they vary.

    plot_robustness.py robustness.csv robustness.png [--title TEXT]
"""
import argparse
import csv
import sys

KEYS = ["mass_scale", "friction_scale", "motor_strength", "action_delay",
        "observation_noise", "push"]
NOMINAL = {"mass_scale": 1.0, "friction_scale": 1.0, "motor_strength": 1.0,
           "action_delay": 0.0, "observation_noise": 0.0, "push": 0.0}
LABELS = {"mass_scale": "mass scale", "friction_scale": "friction scale",
          "motor_strength": "motor strength (gear scale)", "action_delay": "action delay (ms)",
          "observation_noise": "observation noise level", "push": "push size (m/s)"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("csv")
    parser.add_argument("png")
    parser.add_argument("--title", default="")
    args = parser.parse_args()
    with open(args.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or rows[0]["swept"] != "nominal":
        sys.exit(f"plot_robustness: {args.csv} has no nominal cell first")
    nominal = rows[0]
    product = [r for r in rows if r["swept"] == "product"]
    keys = [k for k in KEYS if any(r["swept"] == k for r in rows) or
            any(float(r[k]) != NOMINAL[k] for r in product)]
    if not keys:
        sys.exit(f"plot_robustness: {args.csv} sweeps nothing")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scale = {k: (1000.0 if k == "action_delay" else 1.0) for k in KEYS}
    nominal_return = float(nominal["mean_return"])
    columns = min(len(keys), 3)
    rows_of_panels = (len(keys) + columns - 1) // columns
    fig, axes = plt.subplots(rows_of_panels, columns, figsize=(3.6 * columns, 3.0 * rows_of_panels),
                             sharey=True, squeeze=False)
    for ax in axes.flat[len(keys):]:
        ax.set_visible(False)
    for ax, key in zip(axes.flat, keys):
        cells = [r for r in rows if r["swept"] == key] + [nominal]
        if product:
            cells = product + [nominal]
        cells.sort(key=lambda r: float(r[key]))
        x = [float(r[key]) * scale[key] for r in cells]
        y = [float(r["mean_return"]) for r in cells]
        e = [float(r["std_return"]) for r in cells]
        if product:
            ax.errorbar(x, y, yerr=e, fmt="o", ms=3, alpha=0.6, capsize=2)
        else:
            ax.errorbar(x, y, yerr=e, fmt="-o", ms=4, capsize=2)
        ax.plot([NOMINAL[key] * scale[key]], [nominal_return], "*", ms=14, color="tab:red",
                label="nominal")
        ax.axhline(nominal_return, ls="--", lw=0.8, color="tab:red")
        ax.axhline(0.8 * nominal_return, ls=":", lw=0.8, color="gray", label="80 % of nominal")
        ax.set_xlabel(LABELS[key])
        ax.grid(alpha=0.3)
    for row in axes:
        row[0].set_ylabel("mean-action return")
    axes[0][0].legend(fontsize=7, loc="lower left")
    if args.title:
        fig.suptitle(args.title)
    fig.tight_layout()
    fig.savefig(args.png, dpi=100)


if __name__ == "__main__":
    main()
