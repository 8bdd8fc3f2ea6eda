"""Issue 22's "where a teacher loses, and why": one row per run of the sweep, with what it spent its steps on,
how hard what it made was, and how far its final agent walked.

Columns: ``update_share`` (the share of the charged env steps that went into ARS updates, ``metrics.csv``'s
``steps_optimisation`` over ``env_steps`` at its last iteration; the rest scored levels or ran the minimal
criterion, and the tests are not charged), ``dominant_height`` (the mean over the run's archive entries of the
height parameter of each entry's dominant type, 0 for flat ground; entries, not steps), ``flat_share`` (of the
entries), the same over the entries made in the run's first and last ``STRETCH`` iterations
(``dominant_height_first``, ``dominant_height_last``: where a curriculum started and where it ended up),
``batch_spread`` (the mean, over iterations that made three entries or more, of the mean pairwise Euclidean
distance between the encodings made in that iteration: how alike the levels of one ARS iteration are; for
``plr`` and ``accel`` these are the new levels they scored, not the replayed ones they trained on), and the
final agents' mean distance, success and falls per test set (``final_test.csv``; success as
``poet compare`` counts it, ``poet.analysis.metrics.success``).

usage: python experiments/medium_sweep/why.py OUT.csv DIR [DIR ...]  (runs, sweeps or folders of runs)
"""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
from scipy.spatial.distance import pdist

from poet.analysis.archives import archive_by_type, read_archive
from poet.analysis.runs import find_runs, read_run
from terrains import ENCODING_NAMES

STRETCH = 10  # iterations at each end of a run for dominant_height_first / _last


def dominant_height(archive: pd.DataFrame) -> float:
    """The mean, over entries, of the height parameter of each entry's dominant type (flat ground: 0): from
    ``archive_by_type``, each type's mean height of its own kind weighted by its entries."""
    table = archive_by_type(archive)
    if table.empty:
        return float("nan")
    types = table[~table["dominant_type"].isin(["flat", "all"])]
    own = sum(row["envs"] * row[row["dominant_type"]] for row in types.to_dict("records"))
    return float(own) / float(table.loc[table["dominant_type"] == "all", "envs"].iloc[0])


def update_share(metrics: pd.DataFrame) -> float:
    """The share of the charged env steps at the last iteration that went into ARS updates."""
    last = metrics.iloc[-1]
    return float(last["steps_optimisation"]) / float(last["env_steps"])


def batch_spread(archive: pd.DataFrame) -> float:
    """The mean, over the iterations (``created``) that made three entries or more, of the mean pairwise
    Euclidean distance between those entries' encodings (8,)."""
    spreads = [pdist(batch[list(ENCODING_NAMES)].to_numpy(dtype=float)).mean()
               for _, batch in archive.groupby("created") if len(batch) >= 3]
    return float(np.mean(spreads)) if spreads else float("nan")


def run_row(run_dir) -> dict:
    run = read_run(run_dir, test_file="final_test.csv")  # its "success" column as poet compare counts it
    archive = read_archive(run_dir)
    final = run["test"]
    row = {"algorithm": run["algorithm"], "seed": run["seed"], "update_share": update_share(run["metrics"]),
           "dominant_height": dominant_height(archive),
           "dominant_height_first": dominant_height(archive[archive["created"] < STRETCH]),
           "dominant_height_last": dominant_height(archive[archive["created"] > archive["created"].max() - STRETCH]),
           "batch_spread": batch_spread(archive),
           "flat_share": float((archive["dominant_type"] == "flat").mean())}
    for test_set, part in final.groupby("test_set"):
        row |= {f"{test_set}_distance_m": float(part["distance_m"].mean()),
                f"{test_set}_success": float(part["success"].mean()),
                f"{test_set}_falls": float(part["fell"].mean())}
    return row


def main(argv: list[str]) -> int:
    out, *dirs = argv
    table = pd.DataFrame([run_row(run) for run in find_runs(dirs)])
    table.to_csv(out, index=False, float_format="%.4f")
    print(table.to_string(index=False, float_format="%.3f"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
