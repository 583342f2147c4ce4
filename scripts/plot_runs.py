#!/usr/bin/python3
"""Learning curves over seeds, as in the paper's Figure 4, and a table of final returns.

    plot_runs.py --out docs/hopper.png --title Hopper \
        "single path=runs/hopper-sp-s*" "vine=runs/hopper-vine-s*"

Each LABEL=GLOB names one curve: the run folders matching GLOB (one per seed) are
read from their progress.csv, put on a common env-step grid, and plotted as the mean
over seeds with a band of one standard deviation. The table gives, per curve, the seeds,
the env steps reached, and the mean +- std over seeds of the final training return
(mean of the last --last iterations of each run) and, where the run has one, of the
evaluation return (evaluation.txt written by ./trpo train).
"""
import argparse
import glob
import pathlib
import statistics
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import launch_process  # noqa: E402


def load(folder):
    rows = launch_process.read_csv(pathlib.Path(folder) / "progress.csv")
    return [(float(r["env_steps"]), float(r["mean_return"])) for r in rows
            if r["mean_return"] not in ("nan", "")]


def interpolate(curve, grid):
    out, j = [], 0
    for x in grid:
        while j + 1 < len(curve) and curve[j + 1][0] <= x:
            j += 1
        if x < curve[0][0] or x > curve[-1][0]:
            out.append(None)
        elif j + 1 < len(curve):
            (x0, y0), (x1, y1) = curve[j], curve[j + 1]
            out.append(y0 + (y1 - y0) * (x - x0) / (x1 - x0) if x1 > x0 else y0)
        else:
            out.append(curve[j][1])
    return out


def mean_std(values):
    if not values:
        return float("nan"), float("nan")
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("curves", nargs="+", help="LABEL=GLOB")
    p.add_argument("--out", required=True, help="PNG file")
    p.add_argument("--title", default="")
    p.add_argument("--ylabel", default="mean episode return")
    p.add_argument("--last", type=int, default=5, help="iterations averaged for the final value")
    args = p.parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    print("| curve | seeds | env steps | final training return | evaluation return |")
    print("|---|---|---|---|---|")
    for spec in args.curves:
        label, _, pattern = spec.partition("=")
        folders = sorted(glob.glob(pattern))
        curves = [c for c in (load(f) for f in folders) if c]
        if not curves:
            print(f"| {label} | 0 | - | no runs match {pattern} | - |")
            continue
        end = min(c[-1][0] for c in curves)
        grid = [end * i / 100 for i in range(101)]
        columns = list(zip(*(interpolate(c, grid) for c in curves)))
        xs, mean, lo, hi = [], [], [], []
        for x, col in zip(grid, columns):
            vals = [v for v in col if v is not None]
            if len(vals) == len(curves):
                m, s = mean_std(vals)
                xs.append(x); mean.append(m); lo.append(m - s); hi.append(m + s)
        line, = ax.plot(xs, mean, label=f"{label} ({len(curves)} seeds)")
        ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.2)
        finals = [statistics.fmean(y for _, y in c[-args.last:]) for c in curves]
        evals = []
        for f in folders:
            e = pathlib.Path(f) / "evaluation.txt"
            if e.is_file():
                evals.append(float(e.read_text().split()[0]))
        fm, fs = mean_std(finals)
        em, es = mean_std(evals)
        ev = f"{em:.1f} ± {es:.1f} ({len(evals)})" if evals else "-"
        print(f"| {label} | {len(curves)} | {int(end):,} | {fm:.1f} ± {fs:.1f} | {ev} |")
    ax.set_xlabel("environment steps")
    ax.set_ylabel(args.ylabel)
    ax.set_title(args.title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
