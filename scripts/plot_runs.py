#!/usr/bin/python3
"""Learning curves over seeds, as in the paper's Figure 4, and a table of final returns.

    plot_runs.py --out docs/hopper.png --title Hopper \
        "single path=runs/hopper-sp-s*" "vine=runs/hopper-vine-s*"

Each LABEL=GLOB[,GLOB...] names one curve: the run folders matching (one per seed) are
read from their progress.csv, put on a common env-step grid, and plotted as the mean
over seeds with a band of one standard deviation (--spread band), every seed as a thin
line (--spread seeds) or both (the default); --reference VALUE=LABEL draws a labelled
horizontal line, e.g. a published result:

    plot_runs.py --out w.png --reference "4502=sb3-contrib TRPO, 3 seeds" --below 3000 \
        "default=runs/walker2d-base-s*" "reward normalisation=runs/walker2d-rn-s*"

The table gives, per curve, the seeds, the env steps reached, and the mean +- std over
seeds of the final training return (mean of the last --last iterations of each run)
and, where the run has one, of the evaluation return (the first number of its
evaluation.txt, as ./trpo train and trpo_experiment's final line write it), with the
median and, with --below X, the number of runs that evaluate below X.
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


def evaluation(folder):
    """The first number in FOLDER/evaluation.txt (./trpo train's) or else FOLDER/final.txt
    (trpo_experiment's final line), or None without either."""
    for name in ("evaluation.txt", "final.txt"):
        e = pathlib.Path(folder) / name
        if not e.is_file():
            continue
        for token in e.read_text().split():
            try:
                return float(token)
            except ValueError:
                continue
    return None


def reference(spec):
    """VALUE=LABEL of --reference as (value, label)."""
    value, _, label = spec.partition("=")
    try:
        return float(value), label or value
    except ValueError:
        raise argparse.ArgumentTypeError(f"--reference wants VALUE=LABEL, got '{spec}'")


def mean_std(values):
    if not values:
        return float("nan"), float("nan")
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("curves", nargs="+", help="LABEL=GLOB[,GLOB...]")
    p.add_argument("--out", required=True, help="PNG file")
    p.add_argument("--title", default="")
    p.add_argument("--ylabel", default="mean episode return")
    p.add_argument("--last", type=int, default=5, help="iterations averaged for the final value")
    p.add_argument("--spread", choices=("band", "seeds", "both"), default="both",
                   help="over seeds: mean with a +-1 std band, every seed thinly, or both")
    p.add_argument("--reference", type=reference, action="append", default=[],
                   metavar="VALUE=LABEL", help="a labelled horizontal line (repeatable)")
    p.add_argument("--below", type=float, help="count the runs that evaluate below this")
    args = p.parse_args(argv)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    below = f" below {args.below:g} |" if args.below is not None else ""
    print("| curve | seeds | env steps | final training return | evaluation return | median |"
          + below)
    print("|---|---|---|---|---|---|" + ("---|" if below else ""))
    for spec in args.curves:
        label, _, pattern = spec.partition("=")
        folders = sorted(f for p in pattern.split(",") for f in glob.glob(p))
        curves = [c for c in (load(f) for f in folders) if c]
        if not curves:
            print(f"| {label} | 0 | - | no runs match {pattern} | - | - |" + (" - |" if below else ""))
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
        if args.spread in ("band", "both"):
            ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.2)
        if args.spread in ("seeds", "both") and len(curves) > 1:
            for c in curves:
                ax.plot([x for x, _ in c], [y for _, y in c], color=line.get_color(),
                        linewidth=0.5, alpha=0.35)
        finals = [statistics.fmean(y for _, y in c[-args.last:]) for c in curves]
        evals = [e for e in (evaluation(f) for f in folders) if e is not None]
        fm, fs = mean_std(finals)
        em, es = mean_std(evals)
        ev = f"{em:.1f} ± {es:.1f} ({len(evals)})" if evals else "-"
        median = f"{statistics.median(evals):.1f}" if evals else "-"
        count = ""
        if below:
            count = f" {sum(e < args.below for e in evals)} of {len(evals)} |" if evals else " - |"
        print(f"| {label} | {len(curves)} | {int(end):,} | {fm:.1f} ± {fs:.1f} | {ev} | {median} |"
              + count)
    for value, text in args.reference:
        ax.axhline(value, color="black", linestyle="--", linewidth=1.0, label=text)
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
