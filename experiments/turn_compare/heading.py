"""The heading table of issue 19's comparison: per init and test set, at iteration 0 and at the budget, the
mean distance, the falls and the median |final heading| over every test episode of every finished seed.

    python experiments/turn_compare/heading.py results/turn_compare > results/turn_compare/heading.csv
"""

import sys
from pathlib import Path

import pandas as pd


def budget_iteration(test: pd.DataFrame) -> int:
    """The iteration of the budget test (rows marked at_budget)."""
    marked = test[test["at_budget"] == 1]
    return int(marked["iteration"].iloc[0])


def main(folder: str) -> None:
    rows = []
    for run in sorted(Path(folder).glob("*_s[0-9]*")):
        if not (run / "test.csv").is_file():
            continue
        init, seed = run.name.rsplit("_s", 1)
        test = pd.read_csv(run / "test.csv")
        if not (test["at_budget"] == 1).any():  # not finished: no budget test yet
            continue
        for when, iteration in (("start", 0), ("budget", budget_iteration(test))):
            for test_set, part in test[test["iteration"] == iteration].groupby("test_set"):
                rows.append(part.assign(init=init, seed=int(seed), when=when))
    episodes = pd.concat(rows)
    episodes["abs_heading"] = episodes["final_heading_deg"].abs()
    table = (episodes.groupby(["init", "test_set", "when"], sort=False)
             .agg(seeds=("seed", "nunique"), episodes=("distance_m", "size"), distance_m=("distance_m", "mean"),
                  falls=("fell", "sum"), median_abs_heading_deg=("abs_heading", "median"))
             .reset_index())
    print(table.round(3).to_csv(index=False), end="")


if __name__ == "__main__":
    main(sys.argv[1])
