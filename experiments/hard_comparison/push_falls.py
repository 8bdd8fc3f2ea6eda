"""Falls against pushes per arm, from pushes.sh's tables: did recovery last through training without the kick?

usage: python experiments/hard_comparison/push_falls.py BUDGET   (pushes.sh runs it)

Reads results/hard_comparison/tables/BUDGET/pushes.csv (random N(0, 30 N) pushes at every action) and
robustness/robustness.csv (one push of 0-6000 N), and writes push_falls.csv there: per arm (the shipped
policy by its file name) and test, the policies, episodes, falls and mean distance. The one push is split
into no push at all (0 N: the gait alone on flat ground), the light pushes and the strong ones.
"""

from __future__ import annotations

import pathlib
import sys

import pandas as pd

ROOT = pathlib.Path(__file__).resolve().parents[2]
BANDS = {"one push, 0 N": (0.0, 0.0), "one push, 1000-2000 N": (1000.0, 2000.0),
         "one push, 3000-6000 N": (3000.0, 6000.0)}


def arm(policy: str) -> str:
    """results/hard_comparison/BUDGET/ARM/seed_S/... or ARM/seed_S/... -> ARM; a policy file -> its name."""
    parts = pathlib.PurePosixPath(policy).parts
    seeds = [i for i, part in enumerate(parts) if part.startswith("seed_")]
    return parts[seeds[-1] - 1] if seeds else pathlib.PurePosixPath(policy).stem


def push_falls(pushes: pd.DataFrame, robustness: pd.DataFrame) -> pd.DataFrame:
    rows = []
    pushes = pushes.assign(arm=pushes.policy.map(arm), distance=pushes.mean_distance_m * pushes.episodes)
    for name, group in pushes.groupby("arm"):
        rows.append({"arm": name, "test": "random N(0, 30 N) pushes", "policies": group.policy.nunique(),
                     "episodes": group.episodes.sum(), "falls": group.falls.sum(),
                     "mean_distance_m": group.distance.sum() / group.episodes.sum()})
    robustness = robustness[robustness.test == "push"].assign(arm=robustness.policy.map(arm))
    for test, (low, high) in BANDS.items():
        band = robustness[robustness.level.between(low, high)]
        for name, group in band.groupby("arm"):
            rows.append({"arm": name, "test": test, "policies": group.policy.nunique(), "episodes": len(group),
                         "falls": int(group.fell.sum()), "mean_distance_m": group.distance_m.mean()})
    return pd.DataFrame(rows).sort_values(["test", "arm"], kind="stable").reset_index(drop=True)


def main(budget: str) -> None:
    tables = ROOT / "results" / "hard_comparison" / "tables" / budget
    table = push_falls(pd.read_csv(tables / "pushes.csv"), pd.read_csv(tables / "robustness" / "robustness.csv"))
    table.round(4).to_csv(tables / "push_falls.csv", index=False)
    print(table.round(3).to_string(index=False))


if __name__ == "__main__":
    main(sys.argv[1])
