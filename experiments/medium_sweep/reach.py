"""Issue 22's third goal: does a teacher reach, in at most half the env steps, the test score the flagship open
generalist's `long` run had at 5 M charged steps?

The score at N steps is the mean hand-made test distance over a run's tests in the 1 M charged steps up to N
(as results/medium_budget reads the long runs: one test's mean moves by up to 0.5 m from the next). The target
is the flagship's at 5 M; for each run of the sweep, the first number of charged steps at which its own
trailing score reaches the target, and the IQM over the algorithm's runs x terrains (poet plot compare's curve)
at 2.5 M. The trailing score changes where a test enters the window and where one leaves it (1 M steps after
it), so both kinds of point are candidates.

usage: python experiments/medium_sweep/reach.py results/flagship_long OUT.csv DIR [DIR ...]  (runs, sweeps or folders of runs)
"""

from __future__ import annotations

import sys

import pandas as pd

from poet.analysis.curves import compare_table, test_curve
from poet.analysis.runs import read_labelled_runs, read_run

WINDOW = 1_000_000
TARGET_AT = 5_000_000
HALF = TARGET_AT // 2


def trailing(curve: pd.DataFrame, at: float) -> float:
    """The mean test score over the tests in (at - WINDOW, at]."""
    own = curve[(curve["env_steps"] > at - WINDOW) & (curve["env_steps"] <= at)]
    return float(own["value"].mean()) if len(own) else float("nan")


def first_reached(curve: pd.DataFrame, target: float) -> float | None:
    """The fewest charged steps at which ``trailing`` reaches ``target`` (None if it never does): it can change
    only where a test enters the window (at the test) or leaves it (``WINDOW`` steps later)."""
    tests = curve["env_steps"].astype(float)
    end = float(tests.max())
    candidates = sorted({*tests, *(t + WINDOW for t in tests if t + WINDOW <= end)})
    return next((steps for steps in candidates if trailing(curve, steps) >= target), None)


def main(flagship_dir: str, out: str, *dirs: str) -> None:
    flagship = test_curve(read_run(flagship_dir), within_budget=False)
    target = trailing(flagship, TARGET_AT)
    print(f"target: the flagship's mean hand-made test distance over its tests in ({(TARGET_AT - WINDOW) / 1e6:.0f} M, "
          f"{TARGET_AT / 1e6:.0f} M]: {target:.3f} m")
    runs = read_labelled_runs(list(dirs))
    rows = []
    for run in runs:
        label = run["label"]
        curve = test_curve(run)
        reached = first_reached(curve, target)
        rows.append({"algorithm": label, "seed": run["seed"], "target_m": round(target, 4),
                     "score_at_half_m": round(trailing(curve, HALF), 4),
                     "score_at_budget_m": round(trailing(curve, float(curve["env_steps"].max())), 4),
                     "first_reached_env_steps": int(reached) if reached is not None else None,
                     "reached_within_half": reached is not None and reached <= HALF})
    table = pd.DataFrame(rows)
    curves, _ = compare_table(list(dirs), metric="distance")
    for label in table["algorithm"].unique():
        own = curves[(curves["algorithm"] == label) & (curves["env_steps"] <= HALF)]
        table.loc[table["algorithm"] == label, "iqm_at_half_m"] = round(float(own["iqm"].iloc[-1]), 4) if len(own) else None
    table.to_csv(out, index=False)
    print(table.to_string(index=False))


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__.strip().splitlines()[-1])
    main(*sys.argv[1:])
