"""The student's single changes in one table: per run (arm, seed) its final test's mean distance, success
(upright and at least 1 m) and falls on each of the three sets, its charged env steps and their rate over its
wall time, from the committed runs; runs not final-tested yet are left out and counted on stderr.

    python experiments/student/table.py results/hard_comparison/quick/random results/student/quick \
        > results/student/changes.csv

The first path's runs are labelled ``reference``; the others are folders of arms (each a folder of seeds).
The rate is the machine's as much as the change's (runs shared two cores with one to three others); the
compute a change costs per step is measured apart (``step_cost.py``). Every agent here is one generalist,
so its episodes are its answers.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import pandas as pd  # noqa: E402

from poet.analysis.runs import find_runs, read_run  # noqa: E402

SETS = ("handmade", "broad", "hard")
rows, waiting = [], 0
for index, path in enumerate(sys.argv[1:]):
    for found in find_runs([path]):
        if not (found.path / "final_test.csv").is_file():
            waiting += 1
            continue
        run = read_run(found.path, test_file="final_test.csv")
        last = run["metrics"].iloc[-1]
        row = {"arm": "reference" if index == 0 else found.arm or run["algorithm"], "seed": run["seed"],
               "env_steps": int(last["env_steps"]), "steps_per_s": round(last["env_steps"] / last["wall_time_s"])}
        for test_set in SETS:
            episodes = run["test"][run["test"]["test_set"] == test_set]
            row[f"distance_m_{test_set}"] = round(episodes["distance_m"].mean(), 3)
            row[f"success_{test_set}"] = round(episodes["success"].mean(), 3)
            row[f"fell_{test_set}"] = round(episodes["fell"].mean(), 3)
            row[f"episodes_{test_set}"] = len(episodes)
        rows.append(row)
pd.DataFrame(rows).sort_values(["arm", "seed"], key=lambda c: c.map(lambda v: (v != "reference", v))
                               ).to_csv(sys.stdout, index=False)
print(f"{len(rows)} runs in the table; {waiting} not final-tested yet", file=sys.stderr)
