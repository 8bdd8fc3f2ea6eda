"""Mean test-set distance and falls of `long` runs over windows of charged env steps.

    python experiments/scripts/long_windows.py RUN_DIR [RUN_DIR ...] [--window 5e6]

For each run, each window [k*W, (k+1)*W) of charged env steps: the number of
tests in it, their mean distance (m) and mean falls (of the test's episodes), as scored by
`poet.curricula.engine.heldout.answers` (the same score as `metrics.csv` and `poet plot compare`).
"""
import argparse

import numpy as np

from poet import analysis

parser = argparse.ArgumentParser()
parser.add_argument("runs", nargs="+")
parser.add_argument("--window", type=float, default=5e6)
args = parser.parse_args()

for run_dir in args.runs:
    run = analysis.read_run(run_dir)
    # `answers` gives each terrain's fall share; a test runs this many episodes per terrain.
    episodes_per_terrain = run["config"]["test_terrain_seeds"] * run["config"]["test_episodes"]
    scored = analysis.answers(run["test"])
    per_test = scored.groupby("env_steps").agg(distance=("distance_m", "mean"), falls=("fell", "sum"))
    per_test["falls"] *= episodes_per_terrain
    window = np.floor(per_test.index.to_numpy() / args.window).astype(int)
    print(run_dir)
    for k, rows in per_test.groupby(window):
        print(f"  {k * args.window / 1e6:5.1f}-{(k + 1) * args.window / 1e6:5.1f} M: {len(rows):3d} tests, "
              f"{rows.distance.mean():.2f} m, {rows.falls.mean():.1f} falls")
    last = per_test.iloc[-1]
    print(f"  last test at {per_test.index[-1] / 1e6:.2f} M: {last.distance:.3f} m, {int(last.falls)} falls")
