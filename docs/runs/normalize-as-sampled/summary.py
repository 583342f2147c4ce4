#!/usr/bin/python3
"""Per-seed table and statistics of the normalize_as_sampled runs (queue.sh, and
../orthogonal-init/queue_graph.sh with walker2d_as_sampled.yaml into graph/) beside the
default on the same seeds: for the walker, the observation-clip-10 runs
(docs/runs/walker2d-observation-clip: config/walker2d.yaml's settings, the same
in-process and `./trpo train` commands); for the swimmer, the default in-process runs of
docs/runs/orthogonal-init.

    /usr/bin/python3 docs/runs/normalize-as-sampled/summary.py
"""
import importlib.util
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
DOCS = HERE.parent
# The orthogonal-init summary's helpers (its own module name, "summary", is taken).
sys.path.insert(0, str(DOCS / "walker2d-reward-norm-r11"))
spec = importlib.util.spec_from_file_location("orthogonal_init_summary",
                                              DOCS / "orthogonal-init" / "summary.py")
helpers = importlib.util.module_from_spec(spec)
spec.loader.exec_module(helpers)
compare, graph_runs, runs = helpers.compare, helpers.graph_runs, helpers.runs

compare("walker2d", 3000, [
    ("default", runs(DOCS / "walker2d-observation-clip", "walker2d", "clip10")),
    ("normalize_as_sampled", runs(HERE, "walker2d", "as-sampled")),
])
compare("walker2d through ./trpo train (graph/)", 3000, [
    ("default", graph_runs(DOCS / "walker2d-observation-clip" / "graph")),
    ("normalize_as_sampled", graph_runs(HERE / "graph")),
])
compare("swimmer", 350, [
    ("default", runs(DOCS / "orthogonal-init", "swimmer", "default")),
    ("normalize_as_sampled", runs(HERE, "swimmer", "as-sampled")),
])
