"""Issue 22's "where a teacher loses, and why": one row per run of the sweep, with what it spent its steps on,
how hard what it made was, and how far its final agent walked.

Columns: ``update_share`` (the share of the charged env steps that went into ARS updates, ``metrics.csv``'s
``steps_optimisation`` over ``env_steps`` at its last iteration; the rest scored levels or ran the minimal
criterion, and the tests are not charged), ``dominant_height`` (the mean over the run's archive entries of the
height parameter of each entry's dominant type, 0 for flat ground; entries, not steps), ``flat_share`` (of the
entries), and the final agents' mean distance, success and falls per test set (``final_test.csv``; success as
``poet compare`` counts it, ``poet.analysis.success``).

usage: python results/medium_sweep/why.py OUT.csv DIR [DIR ...]  (runs, sweeps or folders of runs)
"""

from __future__ import annotations

import sys

import pandas as pd

from poet.analysis import archive_by_type, find_runs, read_archive, read_run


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


def run_row(run_dir) -> dict:
    run = read_run(run_dir, test_file="final_test.csv")  # its "success" column as poet compare counts it
    archive = read_archive(run_dir)
    final = run["test"]
    row = {"algorithm": run["algorithm"], "seed": run["seed"], "update_share": update_share(run["metrics"]),
           "dominant_height": dominant_height(archive),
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
