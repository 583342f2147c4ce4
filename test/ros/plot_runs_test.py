#!/usr/bin/python3
"""scripts/plot_runs.py on made-up runs: the table's mean, std, median and the count of
runs below a threshold; the picture's reference line (a dark horizontal row of pixels at
its value) and the seeds drawn thinly beside the band."""
import pathlib
import subprocess
import sys
import tempfile
import unittest

import matplotlib.image
import rostest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "plot_runs.py"


def write_run(folder, returns, evaluation_text):
    folder.mkdir(parents=True)
    lines = ["iteration,env_steps,mean_return"]
    lines += [f"{i + 1},{(i + 1) * 1000},{r}" for i, r in enumerate(returns)]
    (folder / "progress.csv").write_text("\n".join(lines) + "\n")
    if evaluation_text is not None:
        (folder / "evaluation.txt").write_text(evaluation_text + "\n")


def plot(out, *args):
    done = subprocess.run([sys.executable, str(SCRIPT), "--out", str(out), *args],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def dark_rows(png):
    """Rows of the picture with more than a third of their pixels near black."""
    image = matplotlib.image.imread(str(png))[:, :, :3]
    dark = (image.max(axis=2) < 0.25).sum(axis=1)
    return {row for row, n in enumerate(dark) if n > image.shape[1] / 3}


class PlotRuns(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)
        # Three seeds of 50 iterations rising to different levels; the evaluation files
        # in both formats (./trpo train's, trpo_experiment's final line) and one missing.
        for seed, level in enumerate([100.0, 200.0, 600.0]):
            returns = [level * (i + 1) / 50 for i in range(50)]
            text = {0: "1000.0 mean over 5 mean-action episodes: 1 2 3 4 5",
                    1: "final eval_return 2000.5 after 50 iterations, 50000 env steps",
                    2: "4000"}[seed]
            write_run(self.dir / f"a-s{seed}", returns, text)
        write_run(self.dir / "b-s0", [50.0] * 50, None)
        write_run(self.dir / "c-s0", [10.0] * 50, None)
        (self.dir / "c-s0" / "final.txt").write_text("final eval_return 12.5 after 50 iterations\n")

    def tearDown(self):
        self.tmp.cleanup()

    def test_table_gives_mean_std_median_and_runs_below(self):
        table = plot(self.dir / "t.png", "--below", "1500", "--last", "5",
                     f"a={self.dir}/a-s*", f"b={self.dir}/b-s*", f"none={self.dir}/x-s*")
        rows = [line for line in table.splitlines() if line.startswith("| ")]
        self.assertIn("below 1500", rows[0])
        a = [c.strip() for c in rows[1].split("|")[1:-1]]
        # evaluations 1000, 2000.5, 4000: mean 2333.5, sample std 1527.5, median 2000.5
        self.assertEqual(a[:3], ["a", "3", "50,000"])
        self.assertEqual(a[4:], ["2333.5 ± 1527.5 (3)", "2000.5", "1 of 3"])
        # final training return: the last 5 iterations average 0.96 x the levels: 96, 192, 576
        self.assertEqual(a[3], "288.0 ± 254.0")
        b = [c.strip() for c in rows[2].split("|")[1:-1]]
        self.assertEqual(b[4:], ["-", "-", "-"])
        self.assertIn("no runs match", rows[3])
        # Several globs make one curve; final.txt stands in for evaluation.txt.
        table = plot(self.dir / "u.png", f"a and c={self.dir}/a-s0,{self.dir}/c-s*")
        ac = [c.strip() for c in table.splitlines()[2].split("|")[1:-1]]
        self.assertEqual(ac[1], "2")
        self.assertEqual(ac[4:], ["506.2 ± 698.3 (2)", "506.2"])

    def test_reference_line_is_drawn_at_its_value(self):
        runs = f"a={self.dir}/a-s*"
        plot(self.dir / "without.png", runs)
        without = dark_rows(self.dir / "without.png")
        plot(self.dir / "with.png", "--reference", "300=peer, 3 seeds", runs)
        plot(self.dir / "higher.png", "--reference", "500=peer, 3 seeds", runs)
        line = dark_rows(self.dir / "with.png") - without
        higher = dark_rows(self.dir / "higher.png") - without
        self.assertTrue(line, "no horizontal line across the plot for --reference")
        self.assertTrue(higher)
        self.assertLess(min(higher), min(line))  # a larger value is drawn higher up
        with self.assertRaises(AssertionError):
            plot(self.dir / "bad.png", "--reference", "high=peer", runs)

    def test_seeds_are_drawn_beside_the_band(self):
        runs = f"a={self.dir}/a-s*"
        plot(self.dir / "band.png", "--spread", "band", runs)
        plot(self.dir / "both.png", runs)
        plot(self.dir / "seeds.png", "--spread", "seeds", runs)
        band = matplotlib.image.imread(str(self.dir / "band.png"))
        both = matplotlib.image.imread(str(self.dir / "both.png"))
        seeds = matplotlib.image.imread(str(self.dir / "seeds.png"))
        self.assertGreater(abs(both - band).sum(), 0.0)
        self.assertGreater(abs(seeds - band).sum(), 0.0)
        self.assertGreater(abs(seeds - both).sum(), 0.0)


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", "plot_runs", PlotRuns)
